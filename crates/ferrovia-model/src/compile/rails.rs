//! Flexible rails (`joint: { kind: modal_rail }`) and the points where
//! elements attach to them (shared/specs/ballasted-train.md, "Track").
//!
//! A rail is a body without rigid motion; its coordinates are its modes.
//! An attachment `{ body: RAIL, at: [X, dy, dz] }` becomes a point of a
//! massless *rail-point body* (one per distinct abscissa, appended after
//! the bodies of the document), so that elements read and load the rail
//! there exactly as they do a rigid body at a point.

use std::cell::RefCell;

use super::*;

/// The mode counts of a rail, evaluated once with the coordinates they create.
pub(super) type ModeCounts = HashMap<String, [usize; 3]>;

/// Rail-point bodies collected while the elements compile.
#[derive(Debug, Default)]
pub(super) struct RailPoints {
    /// (rail index, x0, speed), in creation order.
    pub(super) points: RefCell<Vec<(usize, f64, f64)>>,
}

impl RailPoints {
    /// The index of the point (rail, x0, speed), created when new.
    pub(super) fn intern(&self, rail: usize, x0: f64, speed: f64) -> usize {
        let mut p = self.points.borrow_mut();
        match p
            .iter()
            .position(|&(r, x, v)| r == rail && x.to_bits() == x0.to_bits() && v == speed)
        {
            Some(k) => k,
            None => {
                p.push((rail, x0, speed));
                p.len() - 1
            }
        }
    }
}

impl Cx<'_> {
    /// A whole number >= 1 of modes at `path`, or None (reported).
    fn mode_count(
        &mut self,
        v: &Value,
        path: &str,
        params: &BTreeMap<String, f64>,
    ) -> Option<usize> {
        let x = self.num(v, path, params);
        if !x.is_finite() {
            return None;
        }
        if x < 1.0 || x.fract() != 0.0 || x > limits::MAX_BODY_MODES as f64 {
            self.push(
                Diagnostic::error(path, format!("a rail needs a whole number of modes, found {x}"))
                    .expected(format!("a whole number from 1 to {}", limits::MAX_BODY_MODES))
                    .hint("NM_z = 4 N_b resolves the first sleeper-passing line; NM = N_b gives a continuously supported rail"),
            );
            return None;
        }
        Some(x as usize)
    }

    /// The coordinates a `modal_rail` joint creates, in their order; the
    /// counts are kept in `counts` for [`Cx::modal_rail`].
    pub(super) fn rail_coordinates(
        &mut self,
        b: &Flat<spec::BodySpec>,
        params: &BTreeMap<String, f64>,
        counts: &mut ModeCounts,
    ) -> Vec<String> {
        let spec::JointSpec::ModalRail(r) = &b.item.joint else {
            return Vec::new();
        };
        let p = format!("{}.joint", b.path);
        let nz = self.mode_count(&r.modes_z, &format!("{p}.modes_z"), params);
        let ny = self.mode_count(&r.modes_y, &format!("{p}.modes_y"), params);
        let nt = self.mode_count(&r.modes_t, &format!("{p}.modes_t"), params);
        let (Some(nz), Some(ny), Some(nt)) = (nz, ny, nt) else {
            return Vec::new();
        };
        counts.insert(b.item.name.clone(), [nz, ny, nt]);
        let name = &b.item.name;
        let mut out = Vec::with_capacity(2 * nz + 2 * ny + nt);
        for (prefix, n) in [("qz", nz), ("wz", nz), ("qy", ny), ("wy", ny), ("qt", nt)] {
            out.extend((1..=n).map(|k| format!("{name}.{prefix}{k}")));
        }
        out
    }

    /// The rail of body `index` (a `modal_rail` joint), its parameters
    /// checked; None when its mode counts failed (reported).
    pub(super) fn modal_rail(
        &mut self,
        b: &Flat<spec::BodySpec>,
        index: usize,
        mass: f64,
        params: &BTreeMap<String, f64>,
        coords: &HashMap<&str, usize>,
        counts: &ModeCounts,
    ) -> Option<ModalRail> {
        let spec::JointSpec::ModalRail(r) = &b.item.joint else {
            return None;
        };
        let [nz, ny, nt] = *counts.get(&b.item.name)?;
        let p = format!("{}.joint", b.path);
        let mut pos = |v: &Value, key: &str| {
            let path = format!("{p}.{key}");
            let x = self.num(v, &path, params);
            if x <= 0.0 {
                self.push(
                    Diagnostic::error(path, format!("must be positive, found {x}"))
                        .expected("a value > 0 (SI units)"),
                );
            }
            x
        };
        let length = pos(&r.length, "length");
        let young = pos(&r.young, "young");
        let shear = pos(&r.shear, "shear");
        let area = pos(&r.area, "area");
        let i_y = pos(&r.i_y, "i_y");
        let i_z = pos(&r.i_z, "i_z");
        let i_0 = match &r.i_0 {
            Some(v) => pos(v, "i_0"),
            None => i_y + i_z,
        };
        let kappa_z = pos(&r.kappa_z, "kappa_z");
        let kappa_y = pos(&r.kappa_y, "kappa_y");
        let torsion = pos(&r.torsion, "torsion");
        let spacing = r.spacing.as_ref().map(|v| pos(v, "spacing"));
        if let Some(l_s) = spacing.filter(|l| *l > 0.0 && length > 0.0) {
            let bays = length / l_s;
            if (bays - bays.round()).abs() > 1e-9 * bays.max(1.0) || bays.round() < 1.0 {
                self.push(
                    Diagnostic::error(
                        format!("{p}.spacing"),
                        format!("sleeper spacing {l_s} m does not divide the rail length {length} m ({bays} bays)"),
                    )
                    .expected("a spacing l_s with l_r = N_b l_s for a whole number N_b")
                    .hint("give the length as N_b * l_s, e.g. `length: N_b*l_s`"),
                );
            }
        }
        let name = &b.item.name;
        let idx = |prefix: &str, n: usize| -> Option<Vec<usize>> {
            (1..=n)
                .map(|k| coords.get(format!("{name}.{prefix}{k}").as_str()).copied())
                .collect()
        };
        Some(ModalRail {
            body: index,
            length,
            young,
            shear,
            density: mass / (area * length),
            area,
            i_y,
            i_z,
            i_0,
            kappa_z,
            kappa_y,
            torsion,
            spacing,
            qz: idx("qz", nz)?,
            wz: idx("wz", nz)?,
            qy: idx("qy", ny)?,
            wy: idx("wy", ny)?,
            qt: idx("qt", nt)?,
        })
    }

    /// A point on rail `rail` (index into `c.rails`) at X(t) = x0 + speed t
    /// with offset (0, dy, dz) from the torsion centre: the point of its
    /// rail-point body. X(0) outside [0, l_r] is refused at `path`.
    pub(super) fn rail_point(
        &mut self,
        rail: usize,
        x0: f64,
        speed: f64,
        offset: [f64; 2],
        path: &str,
        c: &ElemCx,
    ) -> Option<Point> {
        let r = &c.rails[rail];
        if !x0.is_finite() || !speed.is_finite() {
            return None;
        }
        if !(0.0..=r.length).contains(&x0) {
            let name = &c.bodies[r.body].name;
            self.push(
                Diagnostic::error(path, format!("abscissa X = {x0} m is outside rail `{name}`"))
                    .expected(format!("0 <= X <= {} m (the rail's length)", r.length))
                    .hint("the first component of a point on a rail is its distance X from the rail's left hinged end"),
            );
            return None;
        }
        let k = c.rail_points.intern(rail, x0, speed);
        Some(Point {
            body: Some(c.bodies.len() + k),
            offset: [0.0, offset[0], offset[1]],
        })
    }
}

/// The massless bodies of the rail points, appended to `bodies`, with
/// their [`RailPoint`]s; each gets its rail's document path.
pub(super) fn rail_point_bodies(
    points: &RailPoints,
    rails: &[ModalRail],
    bodies: &mut Vec<Body>,
    paths: &mut Vec<String>,
) -> Vec<RailPoint> {
    let mut out = Vec::new();
    for &(rail, x0, speed) in points.points.borrow().iter() {
        let r = &rails[rail];
        let base = &bodies[r.body];
        let name = match speed {
            0.0 => format!("{}@{x0}", base.name),
            _ => format!("{}@{x0}+{speed}t", base.name),
        };
        let cg = [base.cg[0] + x0, base.cg[1], base.cg[2]];
        let body = Body {
            name,
            mass: 0.0,
            inertia: [[0.0; 3]; 3],
            cg,
            points: BTreeMap::new(),
            joint: Joint {
                kind: JointKind::RailPoint,
                u: std::array::from_fn(|_| Expr::constant(0.0)),
            },
            tree: None,
        };
        paths.push(paths[r.body].clone());
        out.push(RailPoint {
            body: bodies.len(),
            rail,
            x0,
            speed,
        });
        bodies.push(body);
    }
    out
}

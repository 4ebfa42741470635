//! Point-to-point spring-damper along the line between two points (3D).
//!
//! With d = p(first) - p(second) (current positions: nominal + displacement,
//! m), L = |d|, L0 its nominal length and e = d/L: tension
//! T = k (L - L0) + c L' + T0 (N); force -T e on the first body, +T e on the
//! second. Unlike `spring_damper` it keeps the geometric stiffness of the
//! rotating line. Potential energy k (L - L0)^2/2 + T0 (L - L0).
//! Reports `force` = T (tension positive).

use ferrovia_expr::Scalar;
use ferrovia_model::{Model, PointToPointDef};

use super::axial::{Axial, AxialLaw};
use crate::Context;

/// The point-to-point spring-damper: the [`Axial`] shell along the line
/// over [`Tension`].
pub type PointToPoint = Axial<Tension>;

/// Linear tension with preload, T = k s + c s' + T0 at the extension s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tension {
    /// Stiffness, N/m.
    pub k: f64,
    /// Damping, N s/m.
    pub c: f64,
    /// Preload T0, N.
    pub t0: f64,
}

impl PointToPoint {
    pub fn new(name: String, d: &PointToPointDef, model: &Model) -> Self {
        let law = Tension {
            k: d.stiffness,
            c: d.damping,
            t0: d.preload,
        };
        Axial::along_line(name, d.first, d.second, model, law)
    }
}

impl AxialLaw for Tension {
    const QUANTITIES: &'static [&'static str] = &["force"];
    fn force<S: Scalar>(&self, _: &Context<'_, S>, s: S, s_dot: S, out: &mut [S]) -> S {
        let t = s * self.k + s_dot * self.c + self.t0;
        out[0] = t;
        -t
    }
    fn energy(&self, s: f64) -> f64 {
        0.5 * self.k * s * s + self.t0 * s
    }
}

/// What the kind's tests name beside the kind.
#[cfg(test)]
use {crate::ForceElement, ferrovia_model::Point};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;

    fn model_with_bodies(cgs: &[[f64; 3]]) -> Model {
        let joint = || ferrovia_model::Joint {
            kind: ferrovia_model::JointKind::Fixed,
            u: std::array::from_fn(|_| ferrovia_expr::Expr::constant(0.0)),
        };
        Model {
            name: "t".into(),
            source_name: "t".into(),
            parameters: Default::default(),
            gravity: [0.0; 3],
            coordinates: vec![],
            functions: vec![],
            bodies: cgs
                .iter()
                .enumerate()
                .map(|(i, cg)| ferrovia_model::Body {
                    name: format!("b{i}"),
                    mass: 1.0,
                    inertia: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                    cg: *cg,
                    points: Default::default(),
                    joint: joint(),
                    tree: None,
                })
                .collect(),
            elements: vec![],
            rails: vec![],
            rail_points: vec![],
        }
    }

    #[test]
    fn tension_along_the_rotated_line_and_its_energy() {
        // Body 0 at (2, 0, 0), ground anchor at the origin: L0 = 2 m.
        let model = model_with_bodies(&[[2.0, 0.0, 0.0]]);
        let (k, c, t0) = (1000.0, 50.0, 10.0);
        let e = PointToPoint::new(
            "rod".into(),
            &PointToPointDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                second: Point {
                    body: None,
                    offset: [0.0; 3],
                },
                stiffness: k,
                damping: c,
                preload: t0,
            },
            &model,
        );
        let mut st = Stage::new(1);
        // Move the body to (2, 0.5, 0) with velocity (0.1, 0.2, 0).
        st.u[0] = [0.0, 0.5, 0.0, 0.0, 0.0, 0.0];
        st.v[0] = [0.1, 0.2, 0.0, 0.0, 0.0, 0.0];
        let out = st.run(0.0, &e);
        let l = (4.0f64 + 0.25).sqrt();
        let ex = [2.0 / l, 0.5 / l, 0.0];
        let ld = ex[0] * 0.1 + ex[1] * 0.2;
        let tension = k * (l - 2.0) + c * ld + t0;
        assert!((out[0] - tension).abs() < 1e-9 * tension);
        assert!(
            (st.w[0][0] + tension * ex[0]).abs() < 1e-9 * tension,
            "pulls back along the line"
        );
        assert!((st.w[0][1] + tension * ex[1]).abs() < 1e-9 * tension);
        // Potential energy: k s^2/2 + T0 s with s = L - L0; its gradient is the static force.
        let cx = |u: [f64; 6]| {
            let (uu, vv) = (vec![u], vec![[0.0; 6]]);
            let cx = Context {
                t: 0.0,
                kin: crate::Kinematics { u: &uu, v: &vv },
                functions: &st.functions,
                signals: &[],
            };
            e.potential_energy(&cx)
        };
        let s = l - 2.0;
        assert!((cx(st.u[0]) - (0.5 * k * s * s + t0 * s)).abs() < 1e-9);
        let h = 1e-6;
        let mut up = st.u[0];
        up[1] += h;
        let mut dn = st.u[0];
        dn[1] -= h;
        let static_fy = -(k * s + t0) * ex[1];
        assert!(((cx(up) - cx(dn)) / (2.0 * h) + static_fy).abs() < 1e-5);
    }
    #[test]
    fn traced_law_is_applied_law_also_for_coincident_points() {
        use crate::elements::testing::{Rng, assert_trace_matches};
        let model = model_with_bodies(&[[0.0, 0.0, 1.0], [0.5, 0.2, 0.3]]);
        let f = crate::functions::Functions::default();
        let p = |b, o| Point {
            body: Some(b),
            offset: o,
        };
        let e = PointToPoint::new(
            "p".into(),
            &PointToPointDef {
                first: p(0, [0.1, 0.8, -0.2]),
                second: p(1, [0.0, -0.1, 0.2]),
                stiffness: 1e6,
                damping: 1e4,
                preload: 2e3,
            },
            &model,
        );
        let mut rng = Rng::new(3);
        let states: Vec<_> = (0..16).map(|_| rng.state(2, 0.05, 0.5)).collect();
        assert_trace_matches(&e, &f, &states);
        // Both points at the same nominal place: at rest l = 0 and the
        // direction is zero (the select's other branch).
        let same = PointToPoint::new(
            "q".into(),
            &PointToPointDef {
                first: p(0, [0.5, 0.2, -0.7]),
                second: p(1, [0.0; 3]),
                stiffness: 1e6,
                damping: 1e4,
                preload: 2e3,
            },
            &model,
        );
        let mut rest = rng.state(2, 0.0, 0.0);
        rest.v = vec![[0.0; 6]; 2];
        let mut states = vec![rest];
        states.extend((0..4).map(|_| rng.state(2, 0.05, 0.5)));
        let outs = assert_trace_matches(&same, &f, &states);
        assert_eq!(outs[0][0], 2e3);
    }
}

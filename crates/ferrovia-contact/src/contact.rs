//! Rigid contact search of a wheelset on its two rails.
//!
//! The rail is a prism along x, so a wheel can touch it only where the
//! wheel's surface normal has no x component: for each point of the wheel
//! profile, the point of its circle where that holds (the contact locus).
//! Projected on the track's y-z plane the locus is the wheel's effective
//! profile; the rigid contact is where its vertical distance to the rail
//! profile is smallest, and there the two are tangent. With both wheels
//! touching, the wheelset's roll follows from "equal smallest gap on both
//! sides", which is monotone in the roll, and its height from that gap.

use crate::error::ContactError;
use crate::profile::Profile;
use crate::spline::CurvePoint;

/// Where the profiles sit: track gauge, rail inclination and cant, and the
/// wheelset's flange-back geometry. Lengths in m, angles in rad.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Placement {
    /// Track gauge (1.435 m), between the rails' gauge points.
    pub gauge: f64,
    /// Depth of the gauge point below the rail top (0.014 m).
    pub gauge_height: f64,
    /// Rail inclination (rad, positive tilting the head towards the track
    /// centre; atan(1/40) for 1:40). 0 when it is inside the rail profile.
    pub inclination: f64,
    /// Track cant (rad, positive raising the left rail). The rigid geometry
    /// relative to the track plane does not depend on it; it only turns the
    /// results into the level frame (`roll_level`, `angle_level`).
    pub cant: f64,
    /// Distance between the wheels' flange backs (1.360 m).
    pub fb_dist: f64,
    /// The flange back's y in the wheel profile (-0.070 m).
    pub fb_pos: f64,
    /// Wheel radius at the wheel profile's origin (0.460 m).
    pub r_nom: f64,
}

impl Default for Placement {
    /// The Manchester benchmark's: 1435 mm at 14 mm, 1360 mm, -70 mm, 460 mm.
    fn default() -> Self {
        Self {
            gauge: 1.435,
            gauge_height: 0.014,
            inclination: 0.0,
            cant: 0.0,
            fb_dist: 1.360,
            fb_pos: -0.070,
            r_nom: 0.460,
        }
    }
}

impl Placement {
    fn check(&self) -> Result<(), ContactError> {
        let bad = |name, value, expected| {
            Err(ContactError::Placement {
                name,
                value,
                expected,
            })
        };
        if !(self.gauge.is_finite() && self.gauge > 0.1) {
            return bad("gauge", self.gauge, "a track gauge above 0.1 m");
        }
        if !(self.gauge_height.is_finite() && self.gauge_height >= 0.0) {
            return bad("gauge_height", self.gauge_height, "a depth of at least 0");
        }
        if !(self.inclination.is_finite() && self.inclination.abs() < 0.2) {
            return bad("inclination", self.inclination, "an angle below 0.2 rad");
        }
        if !(self.cant.is_finite() && self.cant.abs() < 0.2) {
            return bad("cant", self.cant, "an angle below 0.2 rad");
        }
        if !(self.fb_dist.is_finite() && self.fb_dist > 0.1) {
            return bad(
                "fb_dist",
                self.fb_dist,
                "a flange-back distance above 0.1 m",
            );
        }
        if !self.fb_pos.is_finite() {
            return bad("fb_pos", self.fb_pos, "a finite position");
        }
        if !(self.r_nom.is_finite() && self.r_nom > 0.01) {
            return bad("r_nom", self.r_nom, "a radius above 0.01 m");
        }
        Ok(())
    }
}

/// Left (+y, s = +1) or right (-y, s = -1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 left, -1 right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];
}

/// One contact point (or a secondary minimum of the gap) of one wheel.
/// Lengths in m, angles in rad, curvatures in 1/m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContactPoint {
    /// Vertical gap at this minimum (0 where the wheel touches).
    pub gap: f64,
    /// Position on the wheel profile (its own y, z: y to the field side, z down).
    pub y_wheel: f64,
    pub z_wheel: f64,
    /// Position on the rail profile (its own y, z, after any inclination).
    pub y_rail: f64,
    pub z_rail: f64,
    /// Rolling radius r_nom + z_wheel.
    pub radius: f64,
    /// Contact angle in the track plane: the angle of the contact normal from
    /// the track's vertical, positive tilting towards the track centre (the
    /// wheel's flange side); about 0.025 on a 1:40 tread, 1.2 on the flange.
    pub angle: f64,
    /// The same in the wheelset's frame (from the wheel profile's slope):
    /// `angle - s*roll` without yaw, s = +1 left, -1 right.
    pub angle_wheel: f64,
    /// The same from the level, with the track cant: `angle + s*cant`.
    pub angle_level: f64,
    /// Contact point in the track frame (x forward, y left, z up; origin on
    /// the track centre line in the plane of the rail tops).
    pub track: [f64; 3],
    /// Contact point in the wheelset frame, from the axle centre.
    pub wheelset: [f64; 3],
    /// Wheel curvatures (convex positive): rolling direction cos(angle_wheel)/r, lateral.
    pub curv_wheel: [f64; 2],
    /// Rail lateral curvature (convex positive); its rolling-direction one is 0.
    pub curv_rail: f64,
    /// Hertz's relative curvatures A (about the rolling direction) and B
    /// (about the lateral one), half the principal sums of both bodies'.
    pub rel_curv: [f64; 2],
    /// The highest gap between this minimum and the touching point along
    /// the wheel profile (m, from the coarse scan; the touching point's own
    /// gap for it): a compression above it joins the two into one patch,
    /// and it equals the gap where a secondary minimum is born or dies.
    /// Not in the JSON (its snapshots predate it).
    #[serde(skip)]
    pub barrier: f64,
}

/// The contact points of one wheel, the touching one first, then the
/// secondary minima by increasing gap.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WheelContacts {
    pub side: Side,
    pub points: Vec<ContactPoint>,
}

impl WheelContacts {
    /// The touching point (smallest gap).
    pub fn primary(&self) -> &ContactPoint {
        &self.points[0]
    }
}

/// The rigid contact of the wheelset at one lateral displacement.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Solution {
    /// Lateral displacement of the wheelset (m, positive to the left).
    pub y: f64,
    /// Yaw (rad, positive turning the left wheel backwards: about +z).
    pub yaw: f64,
    /// Height of the axle centre above the plane of the rail tops (m).
    pub z: f64,
    /// Roll (rad, about +x: positive raises the left wheel), relative to the track plane.
    pub roll: f64,
    /// Roll from the level, with the cant.
    pub roll_level: f64,
    /// r_left - r_right of the touching points (m).
    pub delta_r: f64,
    /// [left, right].
    pub wheels: [WheelContacts; 2],
}

/// Options of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchOptions {
    /// Report secondary minima up to this gap (m).
    pub max_gap: f64,
    /// Spacing of the coarse scan along the wheel profile (m).
    pub scan_step: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            max_gap: 1.0e-3,
            scan_step: 0.25e-3,
        }
    }
}

/// A wheel sample of the coarse scan.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    y: f64,
    z: f64,
    /// dz/dy of the wheel profile.
    slope: f64,
}

/// A wheelset on a track: both profiles placed, ready for contact searches.
#[derive(Debug, Clone)]
pub struct Wheelset {
    pub wheel: Profile,
    /// The rail profile with the inclination applied.
    pub rail: Profile,
    pub placement: Placement,
    pub options: SearchOptions,
    /// The rail's gauge point (its y) and top (smallest z), rail profile frame.
    pub y_gauge: f64,
    pub z_top: f64,
    samples: Vec<Sample>,
    /// The rail sampled on a uniform y grid for the coarse scan.
    rail_y0: f64,
    rail_dy: f64,
    rail_z: Vec<f64>,
}

/// A wheelset pose: lateral y, height z, roll, yaw.
#[derive(Debug, Clone, Copy)]
struct Pose {
    y: f64,
    z: f64,
    yaw: f64,
    /// sin, cos of yaw and roll.
    sy: f64,
    cy: f64,
    sr: f64,
    cr: f64,
}

impl Pose {
    fn new(y: f64, z: f64, yaw: f64, roll: f64) -> Self {
        let (sy, cy) = yaw.sin_cos();
        let (sr, cr) = roll.sin_cos();
        Self {
            y,
            z,
            yaw,
            sy,
            cy,
            sr,
            cr,
        }
    }
}

/// A candidate minimum after refinement.
#[derive(Debug, Clone, Copy)]
struct Minimum {
    t: f64,
    gap: f64,
    /// The coarse sample it was refined from.
    k: usize,
    /// See [`ContactPoint::barrier`].
    barrier: f64,
}

impl Wheelset {
    /// Places the profiles. Fails when the rail has no gauge point.
    pub fn new(
        wheel: Profile,
        rail: Profile,
        placement: Placement,
        options: SearchOptions,
    ) -> Result<Self, ContactError> {
        placement.check()?;
        let rail = rail.inclined(placement.inclination)?;
        let (y_top, z_top) = rail
            .points
            .iter()
            .copied()
            .fold((0.0, f64::INFINITY), |a, p| if p.1 < a.1 { p } else { a });
        // Highest point of the spline, not only of the data.
        let (ylo, yhi) = rail.y_range();
        let n = ((yhi - ylo) / 1e-5).ceil() as usize;
        let mut z_top_s = z_top;
        let mut y_top = y_top;
        for k in 0..=n {
            let y = ylo + (yhi - ylo) * k as f64 / n as f64;
            if let Some(p) = rail.at_y(y)
                && p.z < z_top_s
            {
                z_top_s = p.z;
                y_top = y;
            }
        }
        let z_top = z_top_s;
        // Gauge point: the first point from the gauge side (increasing y)
        // reaching the depth z_top + gauge_height, by bisection on the spline.
        let depth = z_top + placement.gauge_height;
        let mut y_gauge = None;
        let mut prev = ylo;
        let mut prev_z = rail.at_y(ylo).map_or(f64::NAN, |p| p.z);
        for k in 1..=n {
            let y = ylo + (y_top - ylo) * k as f64 / n as f64;
            let z = rail.at_y(y).map_or(f64::NAN, |p| p.z);
            if prev_z >= depth && z <= depth {
                let (mut a, mut b) = (prev, y);
                for _ in 0..80 {
                    let m = 0.5 * (a + b);
                    let zm = rail.at_y(m).map_or(f64::NAN, |p| p.z);
                    if zm >= depth {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                y_gauge = Some(0.5 * (a + b));
                break;
            }
            prev = y;
            prev_z = z;
        }
        let Some(y_gauge) = y_gauge else {
            return Err(ContactError::NoGaugePoint {
                rail: rail.name.clone(),
                depth_mm: placement.gauge_height * 1e3,
            });
        };
        // Coarse samples of the wheel, about `scan_step` apart along the curve.
        let (t0, t1) = wheel.curve().t_range();
        let m = ((t1 - t0) / options.scan_step).ceil().max(8.0) as usize;
        let samples = (0..=m)
            .map(|k| {
                let t = t0 + (t1 - t0) * k as f64 / m as f64;
                let p = wheel.curve().at(t);
                Sample {
                    t,
                    y: p.y,
                    z: p.z,
                    slope: p.slope(),
                }
            })
            .collect();
        let rail_dy = 0.02e-3;
        let nr = ((yhi - ylo) / rail_dy).floor() as usize;
        let rail_z = (0..=nr)
            .map(|k| {
                rail.at_y(ylo + k as f64 * rail_dy)
                    .map_or(f64::NAN, |p| p.z)
            })
            .collect();
        Ok(Self {
            wheel,
            rail,
            placement,
            options,
            y_gauge,
            z_top,
            samples,
            rail_y0: ylo,
            rail_dy,
            rail_z,
        })
    }

    /// The rail's z at y from the uniform table (linear; coarse scan only).
    fn rail_z_coarse(&self, y: f64) -> Option<f64> {
        let u = (y - self.rail_y0) / self.rail_dy;
        if u.is_nan() || u < 0.0 {
            return None;
        }
        let k = u as usize;
        if k + 1 >= self.rail_z.len() {
            return None;
        }
        let f = u - k as f64;
        Some(self.rail_z[k] * (1.0 - f) + self.rail_z[k + 1] * f)
    }

    /// The wheel's contact-locus point of profile point (y_p, z_p, slope) on
    /// `side` at `pose`, in the rail profile's frame: (y_q, z_q) and the
    /// wheel surface's slope dz_q/dy_q there. Also the point and the unit
    /// vectors a (axle), u (radial) in the track frame.
    fn locus(&self, side: Side, pose: &Pose, yp: f64, zp: f64, slope: f64) -> Option<Locus> {
        let pl = &self.placement;
        let s = side.sign();
        let eta = s * (0.5 * pl.fb_dist + yp - pl.fb_pos);
        let r = pl.r_nom + zp;
        // dr/deta = s dz_p/dy_p.
        let rp = s * slope;
        let (sy, cy, sr, cr) = (pose.sy, pose.cy, pose.sr, pose.cr);
        let a = [-sy * cr, cy * cr, sr];
        let e1 = [cy, sy, 0.0];
        let e2 = [sy * sr, -cy * sr, cr];
        let u = if pose.yaw == 0.0 {
            [0.0, sr, -cr]
        } else {
            // cos(th) e1_x + sin(th) e2_x = rp a_x, the lower of the two roots.
            let (aa, bb, cc) = (cy, sy * sr, rp * a[0]);
            let r0 = aa.hypot(bb);
            let q = cc / r0;
            if q.abs() > 1.0 {
                return None;
            }
            let th = bb.atan2(aa) - q.acos();
            let (st, ct) = th.sin_cos();
            [
                ct * e1[0] + st * e2[0],
                ct * e1[1] + st * e2[1],
                ct * e1[2] + st * e2[2],
            ]
        };
        let p = [
            eta * a[0] + r * u[0],
            pose.y + eta * a[1] + r * u[1],
            pose.z + eta * a[2] + r * u[2],
        ];
        // Outward wheel normal u - rp a; in the rail frame (s n_y, -n_z).
        let n = [u[0] - rp * a[0], u[1] - rp * a[1], u[2] - rp * a[2]];
        let (ny, nz) = (s * n[1], -n[2]);
        let yq = s * p[1] - 0.5 * pl.gauge + self.y_gauge;
        let zq = self.z_top - p[2];
        Some(Locus {
            yq,
            zq,
            slope: -ny / nz,
            p,
            a,
            u,
            rp,
            r,
        })
    }

    /// Coarse scan and refinement: the gap's local minima on `side` at `pose`.
    /// With `all`, every minimum up to `max_gap`; else only those that may be
    /// the smallest (coarse gap within 0.05 mm of the best).
    fn minima(
        &self,
        side: Side,
        pose: &Pose,
        out: &mut Vec<Minimum>,
        all: bool,
    ) -> Result<(), String> {
        out.clear();
        let n = self.samples.len();
        let mut gaps = vec![f64::NAN; n];
        for (k, smp) in self.samples.iter().enumerate() {
            if let Some(l) = self.locus(side, pose, smp.y, smp.z, smp.slope)
                && let Some(zr) = self.rail_z_coarse(l.yq)
            {
                gaps[k] = zr - l.zq;
            }
        }
        let Some(first) = gaps.iter().position(|g| g.is_finite()) else {
            return Err("the wheel profile does not overlap the rail profile laterally".into());
        };
        let last = n - 1 - gaps.iter().rev().position(|g| g.is_finite()).unwrap_or(0);
        let mut best = first;
        for k in first..=last {
            if gaps[k].is_finite() && gaps[k] < gaps[best] {
                best = k;
            }
        }
        if best == first || best == last {
            let which = if best == first {
                "flange-back end of the wheel or the gauge-side end of the rail"
            } else {
                "field-side end of the wheel or of the rail"
            };
            return Err(format!(
                "the smallest gap lies at the end of the profiles' overlap ({which})"
            ));
        }
        for k in (first + 1)..last {
            let (g0, g1, g2) = (gaps[k - 1], gaps[k], gaps[k + 1]);
            if !(g0.is_finite() && g1.is_finite() && g2.is_finite()) {
                continue;
            }
            let window = if all {
                self.options.max_gap + 1e-4
            } else {
                5e-5
            };
            if g1 <= g0 && g1 < g2 && g1 - gaps[best] <= window {
                out.push(self.refine(side, pose, k));
            }
        }
        out.sort_by(|a, b| a.gap.total_cmp(&b.gap));
        // Two coarse minima can refine to the same point.
        out.dedup_by(|a, b| (a.t - b.t).abs() < 1e-9);
        if out.is_empty() {
            return Err("no minimum of the gap".into());
        }
        let k0 = out[0].k;
        for m in out.iter_mut() {
            let (a, b) = (m.k.min(k0), m.k.max(k0));
            m.barrier = gaps[a..=b]
                .iter()
                .copied()
                .filter(|g| g.is_finite())
                .fold(m.gap, f64::max);
        }
        out[0].barrier = out[0].gap;
        Ok(())
    }

    /// Exact gap and slope mismatch at wheel parameter t.
    fn exact(
        &self,
        side: Side,
        pose: &Pose,
        t: f64,
    ) -> Option<(f64, f64, Locus, CurvePoint, CurvePoint)> {
        let w = self.wheel.curve().at(t);
        let l = self.locus(side, pose, w.y, w.z, w.slope())?;
        let r = self.rail.at_y(l.yq)?;
        Some((r.z - l.zq, r.slope() - l.slope, l, w, r))
    }

    /// The tangent point near sample k: the root of the slope mismatch
    /// between its neighbours (Brent), else the sample itself.
    fn refine(&self, side: Side, pose: &Pose, k: usize) -> Minimum {
        let (ta, tb) = (self.samples[k - 1].t, self.samples[k + 1].t);
        let fa = self.exact(side, pose, ta).map(|e| e.1);
        let fb = self.exact(side, pose, tb).map(|e| e.1);
        let t = match (fa, fb) {
            (Some(fa), Some(fb)) if fa * fb < 0.0 => brent(
                |t| self.exact(side, pose, t).map_or(f64::NAN, |e| e.1),
                ta,
                tb,
                fa,
                fb,
                1e-13,
            ),
            _ => self.samples[k].t,
        };
        let gap = self.exact(side, pose, t).map_or(f64::INFINITY, |e| e.0);
        Minimum {
            t,
            gap,
            k,
            barrier: f64::NAN,
        }
    }

    /// The smallest gap on `side` with the wheelset at `pose`.
    fn min_gap(&self, side: Side, pose: &Pose, buf: &mut Vec<Minimum>) -> Result<f64, String> {
        self.minima(side, pose, buf, false)?;
        Ok(buf[0].gap)
    }

    fn no_contact(&self, side: Side, y: f64, why: String) -> ContactError {
        ContactError::NoContact {
            side: side.name(),
            wheel: self.wheel.name.clone(),
            rail: self.rail.name.clone(),
            y_mm: y * 1e3,
            why,
        }
    }

    /// The rigid contact at lateral displacement `y` and `yaw`; the roll
    /// at which both wheels touch, or the given `roll` (then the height is
    /// where the first wheel touches and the other has a gap).
    pub fn solve(&self, y: f64, yaw: f64, roll: Option<f64>) -> Result<Solution, ContactError> {
        self.solve_from(y, yaw, roll, 0.0)
    }

    /// As [`Wheelset::solve`], starting the roll search at `roll_guess`.
    pub fn solve_from(
        &self,
        y: f64,
        yaw: f64,
        roll: Option<f64>,
        roll_guess: f64,
    ) -> Result<Solution, ContactError> {
        let z_ref = self.placement.r_nom;
        let mut buf = Vec::new();
        let pose = |roll| Pose::new(y, z_ref, yaw, roll);
        let mut h = |side: Side, roll: f64| -> Result<f64, ContactError> {
            self.min_gap(side, &pose(roll), &mut buf)
                .map_err(|why| self.no_contact(side, y, why))
        };
        let (roll, h_min) = match roll {
            Some(r) => {
                let hl = h(Side::Left, r)?;
                let hr = h(Side::Right, r)?;
                (r, hl.min(hr))
            }
            None => {
                // F(roll) = h_L - h_R increases with the roll: bracket, then Brent.
                let mut f = |r: f64| -> Result<(f64, f64), ContactError> {
                    let hl = h(Side::Left, r)?;
                    let hr = h(Side::Right, r)?;
                    Ok((hl - hr, hl))
                };
                let mut a = roll_guess;
                let (mut fa, _) = f(a)?;
                let mut step = 2e-5 * if fa > 0.0 { -1.0 } else { 1.0 };
                let mut b = a + step;
                let (mut fb, _) = f(b)?;
                let mut tries = 0;
                while fa * fb > 0.0 {
                    tries += 1;
                    if tries > 40 || b.abs() > 0.3 {
                        return Err(self.no_contact(
                            Side::Left,
                            y,
                            "no roll angle puts both wheels on their rails".into(),
                        ));
                    }
                    step *= 2.0;
                    a = b;
                    fa = fb;
                    b += step;
                    fb = f(b)?.0;
                }
                let mut err = None;
                let r = if fa == 0.0 {
                    a
                } else if fb == 0.0 {
                    b
                } else {
                    brent(
                        |r| match f(r) {
                            Ok(v) => v.0,
                            Err(e) => {
                                err = Some(e);
                                f64::NAN
                            }
                        },
                        a,
                        b,
                        fa,
                        fb,
                        1e-12,
                    )
                };
                if let Some(e) = err {
                    return Err(e);
                }
                let hl = h(Side::Left, r)?;
                let hr = h(Side::Right, r)?;
                (r, 0.5 * (hl + hr))
            }
        };
        let pose = Pose::new(y, z_ref - h_min, yaw, roll);
        let mut wheels = Vec::with_capacity(2);
        for side in Side::BOTH {
            self.minima(side, &pose, &mut buf, true)
                .map_err(|why| self.no_contact(side, y, why))?;
            let g0 = buf[0].gap.min(0.0);
            let mut points = Vec::new();
            for m in buf.iter() {
                if m.gap - g0 > self.options.max_gap && !points.is_empty() {
                    continue;
                }
                if let Some(p) = self.point(side, &pose, m.t, m.barrier) {
                    points.push(p);
                }
            }
            if points.is_empty() {
                return Err(self.no_contact(side, y, "the contact point left the profiles".into()));
            }
            wheels.push(WheelContacts { side, points });
        }
        let right = wheels.pop().expect("two wheels");
        let left = wheels.pop().expect("two wheels");
        let delta_r = left.primary().radius - right.primary().radius;
        Ok(Solution {
            y,
            yaw,
            z: pose.z,
            roll,
            roll_level: roll + self.placement.cant,
            delta_r,
            wheels: [left, right],
        })
    }

    /// The full description of the point at wheel parameter t.
    fn point(&self, side: Side, pose: &Pose, t: f64, barrier: f64) -> Option<ContactPoint> {
        let (gap, _, l, w, r) = self.exact(side, pose, t)?;
        let s = side.sign();
        // Tangent angle of the rail profile: contact angle, positive towards
        // the gauge side (negative y of the rail frame = the track centre).
        let angle = (-r.dz).atan2(r.dy);
        let angle_wheel = (-w.dz).atan2(w.dy);
        let cos_w = w.dy / w.dy.hypot(w.dz);
        let k_wx = cos_w / l.r;
        // The wheel profile's curvature is positive where z (down) has a
        // minimum, i.e. where the wheel is concave seen from the rail.
        let k_wy = -w.curvature();
        let k_ry = r.curvature();
        // The wheel's circumferential direction u x a against the rail's x.
        let c = [
            l.u[1] * l.a[2] - l.u[2] * l.a[1],
            l.u[2] * l.a[0] - l.u[0] * l.a[2],
            l.u[0] * l.a[1] - l.u[1] * l.a[0],
        ];
        let cw = c[0].clamp(-1.0, 1.0);
        let sw = (1.0 - cw * cw).max(0.0).sqrt();
        // K = R diag(k_wx, k_wy) R^T + diag(0, k_ry) in (x, lateral).
        let kxx = cw * cw * k_wx + sw * sw * k_wy;
        let kyy = sw * sw * k_wx + cw * cw * k_wy + k_ry;
        let kxy = cw * sw * (k_wx - k_wy);
        let mean = 0.5 * (kxx + kyy);
        let dev = (0.25 * (kxx - kyy).powi(2) + kxy * kxy).sqrt();
        let (ka, kb) = if kxx <= kyy {
            (mean - dev, mean + dev)
        } else {
            (mean + dev, mean - dev)
        };
        // Back into the wheelset frame: R^T (p - centre), R = Rz(yaw) Rx(roll).
        let d = [l.p[0], l.p[1] - pose.y, l.p[2] - pose.z];
        let (sy, cy, sr, cr) = (pose.sy, pose.cy, pose.sr, pose.cr);
        let q = [cy * d[0] + sy * d[1], -sy * d[0] + cy * d[1], d[2]];
        let wheelset = [q[0], cr * q[1] + sr * q[2], -sr * q[1] + cr * q[2]];
        Some(ContactPoint {
            gap,
            y_wheel: w.y,
            z_wheel: w.z,
            y_rail: r.y,
            z_rail: r.z,
            radius: l.r,
            angle,
            angle_wheel,
            angle_level: angle + s * self.placement.cant,
            track: l.p,
            wheelset,
            curv_wheel: [k_wx, k_wy],
            curv_rail: k_ry,
            rel_curv: [0.5 * ka, 0.5 * kb],
            barrier,
        })
    }
}

#[derive(Debug, Clone, Copy)]
struct Locus {
    yq: f64,
    zq: f64,
    slope: f64,
    p: [f64; 3],
    a: [f64; 3],
    u: [f64; 3],
    #[allow(dead_code)]
    rp: f64,
    r: f64,
}

/// Brent's root finder on a bracket [a, b] with f(a) f(b) < 0.
/// Stops when the bracket is narrower than `xtol`.
pub(crate) fn brent(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut mflag = true;
    for _ in 0..200 {
        if fb == 0.0 || (b - a).abs() <= xtol.max(4.0 * f64::EPSILON * b.abs()) {
            return b;
        }
        let mut s = if fa != fc && fb != fc {
            a * fb * fc / ((fa - fb) * (fa - fc))
                + b * fa * fc / ((fb - fa) * (fb - fc))
                + c * fa * fb / ((fc - fa) * (fc - fb))
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        let lo = (3.0 * a + b) / 4.0;
        let between = if lo < b {
            s > lo && s < b
        } else {
            s > b && s < lo
        };
        let tol = 2.0 * f64::EPSILON * b.abs();
        if !between
            || (mflag && (s - b).abs() >= (b - c).abs() / 2.0)
            || (!mflag && (s - b).abs() >= (c - d).abs() / 2.0)
            || (mflag && (b - c).abs() < tol)
            || (!mflag && (c - d).abs() < tol)
        {
            s = 0.5 * (a + b);
            mflag = true;
        } else {
            mflag = false;
        }
        let mut fs = f(s);
        if !fs.is_finite() {
            s = 0.5 * (a + b);
            fs = f(s);
            if !fs.is_finite() {
                return b;
            }
        }
        d = c;
        c = b;
        fc = fb;
        if fa * fs < 0.0 {
            b = s;
            fb = fs;
        } else {
            a = s;
            fa = fs;
        }
        if fa.abs() < fb.abs() {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut fa, &mut fb);
        }
    }
    b
}

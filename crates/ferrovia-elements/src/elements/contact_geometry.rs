//! Rigid wheel-rail contact geometry for [`WheelRail`](super::wheel_rail::WheelRail):
//! what the contact looks like when the wheelset is displaced laterally
//! against its rail.
//!
//! Every quantity is seen from one wheel and is a function of its
//! *outward* displacement `y_out = side dy` (m; dy = w.y - y_r, side +1 left,
//! -1 right), so one geometry serves both wheels of a symmetric set. A
//! geometry supplies, as a [`ContactPoint`]:
//! - `approach`: how much closer wheel and rail come at the contact than
//!   in the centred position, at zero heave and roll of the wheelset (m;
//!   it adds to the normal compression);
//! - `delta_r`: the rolling radius change r - R0 (m), which changes the
//!   longitudinal creepage (for the cone the approach too);
//! - `gamma`: the contact angle (rad), the normal tilted towards the track
//!   centre;
//! - `spin`: the slope in the spin creepage `xi_sp = psi'/V - side spin/R0`
//!   (gamma in the small-angle form of the cone, sin(gamma) R0/r for a
//!   profile);
//! - `shift`: how far the contact point moved outward on the wheel (m);
//! - the Hertz ellipse factors a/N^(1/3), b/N^(1/3) and Kalker's C11, C22,
//!   C23, C33 there.
//!
//! [`ContactGeometry::Cone`] is the trailer car's conical tread of
//! equivalent conicity lam: constant angle, radius linear in y, one
//! ellipse. [`ContactGeometry::Profiles`] reads the same fields from the
//! rigid contact table of a wheel profile on a rail profile
//! ([`ferrovia_contact::ContactTable`], O(1), no allocation; see
//! [`ProfileTable`]); the element does not change. Its Hertz ellipse comes
//! from the profiles' own curvature sums A, B at the contact point: the
//! ellipse factors and Kalker's coefficients depend on B/A alone (and scale
//! with (A + B)^(-1/3)), so they are solved once ([`HertzEllipse::new`], a
//! bisection, and [`KalkerCoefficients::nu_025`]) on a fine grid of ln(B/A)
//! and interpolated. A table is numeric: an element on it is not traced.
//!
//! A wheel on profiles may touch its rail in two places: besides the
//! touching point of the rigid search, the table keeps per wheel its
//! secondary minimum of the gap (the next tread or flange point, gap g),
//! and [`ContactGeometry::points`] gives it as a second [`ContactPoint`]
//! whose `approach` is less by g. The element compresses each point by its
//! own approach and sums their forces, so a wheel carries load on two
//! points where the gap between them is below the Hertz compression (on
//! S1002/UIC60 centred: a second tread point 8 um above a compression of
//! about 70 um), and the load moves continuously from one to the other
//! across a jump of the rigid contact point. Only two points per wheel: a
//! third minimum is left out, and a secondary point that appears or ends
//! between two grid nodes is absent over that cell (see
//! [`ferrovia_contact::TableLookup::second`]).

use std::sync::Arc;

use ferrovia_contact::ContactTable;
use ferrovia_expr::Scalar;

use crate::laws::ParamError;
use crate::laws::hertz_ellipse::HertzEllipse;
use crate::laws::kalker::KalkerCoefficients;

/// The contact of one wheel at an outward displacement (see the module).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint<S> {
    /// Approach added to the normal compression (m).
    pub approach: S,
    /// r - R0 (m).
    pub delta_r: S,
    /// Contact angle gamma (rad).
    pub gamma: S,
    /// Spin slope (rad).
    pub spin: S,
    /// Outward shift of the contact point on the wheel (m).
    pub shift: S,
    /// (a/N^(1/3), b/N^(1/3)) (m/N^(1/3)).
    pub ellipse: [S; 2],
    /// (C11, C22, C23, C33).
    pub kalker: [S; 4],
    /// The depth of the dip of the gap the point sits in (m): with two
    /// points, the barrier between them less the point's gap; +inf alone.
    /// Of two points the less compressed one takes at most this
    /// compression ([`capped`]): deeper, the two dips are one patch, whose
    /// load the more compressed point carries.
    pub cap: S,
}

/// Kalker's coefficients are tabulated at nu = 0.25 only: other values are
/// refused.
fn kalker_nu(nu: f64) -> Result<(), ParamError> {
    if nu == 0.25 {
        return Ok(());
    }
    Err(ParamError::OutOfRange {
        name: "nu",
        value: nu,
        min: 0.25,
        max: 0.25,
    })
}

/// A conical tread of equivalent conicity lam on a rail head of transverse
/// radius R_rh: `approach = delta_r = lam y_out`, `gamma = spin = lam`,
/// `shift = 0`,
/// the Hertz ellipse of the cone R0 on the head and Kalker's coefficients
/// at its b/a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Equivalent conicity lam (rad), >= 0.
    pub lam: f64,
    pub ellipse: HertzEllipse,
    pub kalker: KalkerCoefficients,
}

impl Cone {
    /// The cone of conicity `lam` and rolling radius `r0` (m) on a rail head
    /// of radius `r_rh` (m), steel of modulus `e` (Pa) and Poisson's ratio
    /// `nu` (Kalker's table is tabulated at nu = 0.25 only: other values are
    /// refused).
    pub fn new(lam: f64, r0: f64, r_rh: f64, e: f64, nu: f64) -> Result<Self, ParamError> {
        let lam = crate::laws::non_negative("lam", lam)?;
        kalker_nu(nu)?;
        let ellipse = HertzEllipse::cone_on_rail_head(r0, r_rh, e, nu)?;
        let kalker = KalkerCoefficients::nu_025(ellipse.ratio())?;
        Ok(Cone {
            lam,
            ellipse,
            kalker,
        })
    }
}

impl Cone {
    /// The contact at outward displacement `y_out` (m).
    #[inline]
    fn at<S: Scalar>(&self, y_out: S) -> ContactPoint<S> {
        ContactPoint {
            approach: y_out * self.lam,
            delta_r: y_out * self.lam,
            gamma: S::c(self.lam),
            spin: S::c(self.lam),
            shift: S::c(0.0),
            ellipse: [S::c(self.ellipse.a_n), S::c(self.ellipse.b_n)],
            kalker: [
                S::c(self.kalker.c11),
                S::c(self.kalker.c22),
                S::c(self.kalker.c23),
                S::c(self.kalker.c33),
            ],
            cap: S::c(f64::INFINITY),
        }
    }
}

/// The rigid contact of a wheel profile on a rail profile, from the
/// contact table over the wheelset's lateral displacement y relative to the
/// track (both wheels and rails the same profiles, mirrored, so the left
/// wheel at y = y_out serves both sides). From the table's left wheel at y:
/// - `approach = z(y) - z(0) + b(y) roll(y)`: the rigid wheelset's rise of
///   the contact point above its centred one (z the axle height, roll the
///   rigid roll, b the contact point's lateral arm on the axle): how much
///   the wheel would overlap its rail at zero heave and roll;
/// - `delta_r = r(y) - R0`, `gamma` the contact angle in the wheelset frame
///   (the element adds the wheelset's roll), `spin = sin(gamma) R0/r`,
///   `shift = b(y) - b0`;
/// - the Hertz ellipse and Kalker's coefficients at the curvature sums
///   A, B of the profiles at the contact point.
///
/// Outside the table's y range every field is NaN: the wheelset has left
/// the tabulated contact, and the evaluation must not go on silently
/// ([`ProfileTable::contains`] names it).
#[derive(Debug, Clone)]
pub struct ProfileTable {
    table: Arc<ContactTable>,
    /// Nominal rolling radius R0 (m).
    r0: f64,
    /// Nominal lateral arm b0 of the contact point (m).
    b0: f64,
    /// Rigid axle height at y = 0 (m).
    z0: f64,
    /// The table's y range (m).
    range: (f64, f64),
    shape: Shape,
}

/// Equal when built from the same table (not a copy of it) with the same
/// radius and arm (the rest follows from those).
impl PartialEq for ProfileTable {
    fn eq(&self, o: &Self) -> bool {
        Arc::ptr_eq(&self.table, &o.table) && self.r0 == o.r0 && self.b0 == o.b0
    }
}

/// Hertz ellipse factors times (A + B)^(1/3) and Kalker's C11, C22, C23,
/// C33 on a uniform grid of t = ln(B/A), interpolated linearly. Kalker's
/// linear theory is tabulated for 0.1 <= b/a <= 10 only: beyond, the
/// coefficients of the nearest row (a stated extrapolation, as the
/// benchmark profiles reach b/a of about 0.03 in flange contact).
#[derive(Debug, Clone)]
struct Shape {
    t0: f64,
    inv_dt: f64,
    rows: Vec<[f64; 6]>,
}

impl Shape {
    /// Grid points of t over Kalker's range of b/a.
    const N: usize = 4001;

    /// |ln(B/A)| covered: curvature ratios up to e^12 (1.6e5), b/a from
    /// about 4e-4 to 2500.
    const T_MAX: f64 = 12.0;

    fn new(e_star: f64) -> Result<Self, ParamError> {
        let t_max = Self::T_MAX;
        let dt = 2.0 * t_max / (Self::N - 1) as f64;
        let rows = (0..Self::N)
            .map(|i| {
                let t = (-t_max + i as f64 * dt).clamp(-t_max, t_max);
                let (a, b) = (1.0 / (1.0 + t.exp()), 1.0 / (1.0 + (-t).exp()));
                let e = HertzEllipse::new(a, b, e_star)?;
                // Beyond Kalker's table (b/a outside [0.1, 10]: the narrow
                // patch of a flange root or a gauge corner) its last row.
                let k = KalkerCoefficients::nu_025(e.ratio().clamp(0.1, 10.0))?;
                Ok([e.a_n, e.b_n, k.c11, k.c22, k.c23, k.c33])
            })
            .collect::<Result<Vec<_>, ParamError>>()?;
        Ok(Shape {
            t0: -t_max,
            inv_dt: 1.0 / dt,
            rows,
        })
    }

    /// The range of t = ln(B/A) the grid covers.
    fn t_range(&self) -> (f64, f64) {
        (self.t0, -self.t0)
    }

    /// Ellipse factors (m/N^(1/3)) and Kalker's coefficients at the
    /// curvature sums `a`, `b` (1/m); NaN outside the grid.
    #[inline]
    fn at(&self, a: f64, b: f64) -> ([f64; 2], [f64; 4]) {
        let u = ((b / a).ln() - self.t0) * self.inv_dt;
        let n = self.rows.len() - 1;
        if !(0.0..=n as f64).contains(&u) {
            return ([f64::NAN; 2], [f64::NAN; 4]);
        }
        let k = (u as usize).min(n - 1);
        let f = u - k as f64;
        let (lo, hi) = (&self.rows[k], &self.rows[k + 1]);
        let v = |j: usize| lo[j] + f * (hi[j] - lo[j]);
        let s = 1.0 / (a + b).cbrt();
        ([v(0) * s, v(1) * s], [v(2), v(3), v(4), v(5)])
    }
}

impl ProfileTable {
    /// The geometry of `table` for an element of nominal radius `r0` and
    /// contact arm `b0` (m), steel of modulus `e` (Pa) and Poisson's ratio
    /// `nu` (0.25: Kalker's table). Refuses a table whose contact has no
    /// Hertz ellipse at some node (a curvature sum B <= 0: conformal
    /// contact) or one outside Kalker's range of b/a.
    pub fn new(
        table: Arc<ContactTable>,
        r0: f64,
        b0: f64,
        e: f64,
        nu: f64,
    ) -> Result<Self, ParamError> {
        let e = super::rail::positive("E", e)?;
        kalker_nu(nu)?;
        let shape = Shape::new(e / (2.0 * (1.0 - nu * nu)))?;
        let (tlo, thi) = shape.t_range();
        // Every touching point and every secondary one the lookup can give.
        let nodes = table
            .solutions
            .iter()
            .flat_map(|s| s.wheels[0].points.iter().take(2).copied());
        let limits = table.jumps.iter().flat_map(|j| [j.before, j.after]);
        for c in nodes.chain(limits) {
            let [a, b] = c.rel_curv;
            // B <= 0: the wheel is more curved across than the rail, a
            // conformal contact without a Hertz ellipse.
            super::rail::positive("A", a)?;
            super::rail::positive("B", b)?;
            let t = (b / a).ln();
            if !(tlo..=thi).contains(&t) {
                return Err(ParamError::OutOfRange {
                    name: "ln(B/A)",
                    value: t,
                    min: tlo,
                    max: thi,
                });
            }
        }
        let range = table.y_range();
        let z0 = table.lookup(0.0).z;
        Ok(ProfileTable {
            table,
            r0: super::rail::positive("R0", r0)?,
            b0,
            z0,
            range,
            shape,
        })
    }

    /// The table.
    pub fn table(&self) -> &ContactTable {
        &self.table
    }

    /// Whether y (m) is inside the table.
    pub fn contains(&self, y: f64) -> bool {
        (self.range.0..=self.range.1).contains(&y)
    }

    /// The touching point of the left wheel at `y` (m); NaN outside the table.
    #[inline]
    pub fn at(&self, y: f64) -> ContactPoint<f64> {
        self.points(y).0[0]
    }

    /// The left wheel's touching point and, when the table has one at
    /// `y`, its secondary point (count 2), whose approach is less by its
    /// gap; NaN outside the table.
    #[inline]
    pub fn points(&self, y: f64) -> ([ContactPoint<f64>; 2], usize) {
        const NAN: ContactPoint<f64> = ContactPoint {
            approach: f64::NAN,
            delta_r: f64::NAN,
            gamma: f64::NAN,
            spin: f64::NAN,
            shift: f64::NAN,
            ellipse: [f64::NAN; 2],
            kalker: [f64::NAN; 4],
            cap: f64::NAN,
        };
        if !self.contains(y) {
            return ([NAN; 2], 1);
        }
        let l = self.table.lookup(y);
        let point = |w: &ferrovia_contact::WheelLookup, gap: f64, cap: f64| {
            let b = w.offset[1];
            let [a_sum, b_sum] = w.rel_curv;
            let (ellipse, kalker) = self.shape.at(a_sum, b_sum);
            ContactPoint {
                approach: l.z - self.z0 + b * l.roll - gap,
                delta_r: w.radius - self.r0,
                gamma: w.angle_wheel,
                spin: w.angle_wheel.sin() * self.r0 / w.radius,
                shift: b - self.b0,
                ellipse,
                kalker,
                cap,
            }
        };
        let (gap, barrier) = (l.second_gap[0], l.second_barrier[0]);
        if gap.is_finite() {
            let first = point(&l.wheels[0], 0.0, barrier.max(0.0));
            (
                [first, point(&l.second[0], gap, (barrier - gap).max(0.0))],
                2,
            )
        } else {
            ([point(&l.wheels[0], 0.0, f64::INFINITY), NAN], 1)
        }
    }
}

/// The compressions the points take (m) from their `deltas`: of two
/// points the less compressed one at most its [`ContactPoint::cap`], so
/// that a point fades in and out with its dip of the gap and the two
/// trade places at a jump of the rigid contact continuously; one point as
/// it is.
#[inline]
pub fn capped<S: Scalar>(points: &[ContactPoint<S>; 2], deltas: [S; 2], count: usize) -> [S; 2] {
    if count < 2 {
        return deltas;
    }
    let [d0, d1] = deltas;
    // Numbers only (a table): which point is less compressed.
    if d1.value() > d0.value() {
        [d0.min(points[0].cap), d1]
    } else {
        [d0, d1.min(points[1].cap)]
    }
}

/// The geometries a [`WheelRail`](super::wheel_rail::WheelRail) can run on.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactGeometry {
    Cone(Cone),
    Profiles(ProfileTable),
}

impl ContactGeometry {
    /// The touching point at outward displacement `y_out` (m).
    #[inline]
    pub fn at<S: Scalar>(&self, y_out: S) -> ContactPoint<S> {
        let (p, _) = self.points(y_out);
        let [first, _] = p;
        first
    }

    /// The contact points at outward displacement `y_out` (m): the
    /// touching one, then (count 2) a table's secondary point; the cone
    /// has one.
    #[inline]
    pub fn points<S: Scalar>(&self, y_out: S) -> ([ContactPoint<S>; 2], usize) {
        match self {
            ContactGeometry::Cone(c) => {
                let c = c.at(y_out);
                ([c, c], 1)
            }
            // Numbers only: an element on a table is not traced.
            ContactGeometry::Profiles(t) => {
                let (p, n) = t.points(y_out.value().unwrap_or(f64::NAN));
                (
                    p.map(|c| ContactPoint {
                        approach: S::c(c.approach),
                        delta_r: S::c(c.delta_r),
                        gamma: S::c(c.gamma),
                        spin: S::c(c.spin),
                        shift: S::c(c.shift),
                        ellipse: c.ellipse.map(S::c),
                        kalker: c.kalker.map(S::c),
                        cap: S::c(c.cap),
                    }),
                    n,
                )
            }
        }
    }

    /// Whether the geometry can be recorded for code generation.
    pub fn traceable(&self) -> bool {
        matches!(self, ContactGeometry::Cone(_))
    }

    /// The contact angle at y = 0 (rad): the static wheel load Q0 needs the
    /// normal force N0 = Q0/cos(gamma0).
    pub fn nominal_angle(&self) -> f64 {
        self.at(0.0).gamma
    }

    /// The static compression delta0 (m) at which the wheel centred and at
    /// rest carries `q0` (N) vertically, with Hertz constant `g`
    /// (m/N^(2/3)): G (Q0/cos gamma0)^(2/3) on one point; with a second
    /// point at y = 0, the root of sum_k ((delta0 + approach_k)/G)^1.5
    /// cos(gamma_k) = Q0 (bisection; the second point compressed by
    /// delta0 less its gap, at most its cap).
    pub fn static_compression(&self, q0: f64, g: f64) -> f64 {
        let (p, n) = self.points(0.0);
        let single = g * (q0 / p[0].gamma.cos()).powf(2.0 / 3.0);
        if n < 2 || single + p[1].approach <= 0.0 {
            return single;
        }
        let load = |d: f64| -> f64 {
            let deltas = capped(&p, [d + p[0].approach, d + p[1].approach], n);
            p[..n]
                .iter()
                .zip(deltas)
                .map(|(c, delta)| (delta.max(0.0) / g).powf(1.5) * c.gamma.cos())
                .sum()
        };
        // The load grows with delta0; the second point only adds to it.
        let (mut lo, mut hi) = (0.0, single);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if load(mid) < q0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ferrovia_contact::{Grid, Kind, Placement, Profile, SearchOptions, Wheelset};

    const E: f64 = 2.06e11;
    const R0: f64 = 0.46;

    /// A cone of conicity `lam` in the wheel profile's frame (y to the field
    /// side, z down, origin on the nominal circle): r = R0 - lam y.
    fn cone_wheel(lam: f64, y0: f64) -> Profile {
        let pts = (0..=400)
            .map(|k| {
                let y = -0.08 + 0.15 * k as f64 / 400.0;
                (y, -lam * (y - y0))
            })
            .collect();
        Profile::from_points("cone", Kind::Wheel, pts, &[]).expect("wheel")
    }

    /// A rail head that is a circle of radius `r`, top at the origin.
    fn crown_rail(r: f64) -> Profile {
        let pts = (0..=800)
            .map(|k| {
                let y = -0.04 + 0.08 * k as f64 / 800.0;
                (y, r - (r * r - y * y).sqrt())
            })
            .collect();
        Profile::from_points("crown", Kind::Rail, pts, &[]).expect("rail")
    }

    fn table(wheel: Profile, rail: Profile, y_max: f64, step: f64) -> Arc<ContactTable> {
        let ws = Wheelset::new(wheel, rail, Placement::default(), SearchOptions::default())
            .expect("placement");
        let grid = Grid {
            from: -y_max,
            step,
            to: y_max,
        };
        Arc::new(ContactTable::build(&ws, grid, 0.0, None).expect("table"))
    }

    /// The cone's profile shifted so that the centred contact is at the
    /// profile origin (r = R0 there): first where the contact lands, then
    /// the cone through it.
    fn centred_cone_table(lam: f64, r_rail: f64) -> Arc<ContactTable> {
        let y0 = table(cone_wheel(lam, 0.0), crown_rail(r_rail), 1e-4, 1e-4)
            .lookup(0.0)
            .wheels[0]
            .y_wheel;
        table(cone_wheel(lam, y0), crown_rail(r_rail), 0.004, 1e-4)
    }

    /// A cone (conicity lam) on crowned rails (radius R), rigid contact in
    /// small-angle closed form, solved here: the rigid roll phi turns the
    /// wheelset frame, so the contact point moves inwards on the wheel by
    /// y + (R + R0) phi (the rail point by R phi, the frame by R0 phi), and
    /// the left rail point sinks by lam R phi on its crown. Both axle ends
    /// rest on their contacts: b phi = Delta r_l - lam R phi with
    /// Delta r_l = lam (y + (R + R0) phi), so phi = lam y/(b - lam R0).
    /// Returns (phi, Delta r_l, the approach b phi). The `Cone` geometry
    /// drops the phi terms (approach = Delta r = lam y).
    fn cone_on_crown(lam: f64, r_rail: f64, b: f64, y: f64) -> (f64, f64, f64) {
        let phi = lam * y / (b - lam * R0);
        (phi, lam * (y + (r_rail + R0) * phi), b * phi)
    }

    #[test]
    fn a_cone_on_a_crowned_rail_matches_its_closed_form() {
        let (lam, r_rail) = (0.025, 0.05);
        let t = centred_cone_table(lam, r_rail);
        let b0 = t.lookup(0.0).wheels[0].offset[1];
        let g = ProfileTable::new(t.clone(), R0, b0, E, 0.25).expect("geometry");
        let c0 = g.at(0.0);
        assert!(c0.delta_r.abs() < 1e-9 && c0.approach.abs() < 1e-9 && c0.shift == 0.0);
        for y in [-3e-3, -1e-3, -2.5e-4, 1e-4, 5e-4, 2e-3, 3.5e-3] {
            let c = g.at(y);
            let (phi, dr, approach) = cone_on_crown(lam, r_rail, b0, y);
            // Linear in y up to terms of order y^2/R (1e-8 m at 3 mm).
            let tol = 1e-3 * lam * y.abs() + 2e-9;
            assert!(
                (c.delta_r - dr).abs() < tol,
                "y {y}: dr {} vs {dr}",
                c.delta_r
            );
            assert!(
                (c.approach - approach).abs() < tol,
                "y {y}: approach {} vs {approach}",
                c.approach
            );
            assert!((t.lookup(y).roll - phi).abs() < 1e-3 * phi.abs() + 1e-9);
            // On the wheel the point moves inwards by y + (R + R0) phi.
            let shift = -(y + (r_rail + R0) * phi);
            assert!(
                (c.shift - shift).abs() < 1e-3 * y.abs() + 1e-8,
                "y {y}: shift {} vs {shift}",
                c.shift
            );
            // The cone's angle in the wheelset frame, atan(lam), at every y.
            assert!((c.gamma - lam.atan()).abs() < 1e-9, "{}", c.gamma);
            let r = R0 + c.delta_r;
            assert!((c.spin - lam.atan().sin() * R0 / r).abs() < 1e-9);
            // The ellipse of the cone on the crown: A = cos(gamma)/(2 r), B = 1/(2 R).
            let e =
                HertzEllipse::same_material(lam.atan().cos() / (2.0 * r), 0.5 / r_rail, E, 0.25)
                    .expect("ellipse");
            let k = KalkerCoefficients::nu_025(e.ratio()).expect("kalker");
            let close = |a: f64, b: f64| (a - b).abs() < 2e-5 * b.abs();
            assert!(
                close(c.ellipse[0], e.a_n) && close(c.ellipse[1], e.b_n),
                "{:?} {e:?}",
                c.ellipse
            );
            for (got, want) in c.kalker.iter().zip([k.c11, k.c22, k.c23, k.c33]) {
                assert!(close(*got, want), "{got} {want}");
            }
        }
        // Outside the table: NaN, never a clamped contact.
        assert!(g.at(0.0041).approach.is_nan() && !g.contains(-0.0041) && g.contains(0.004));
    }

    /// The element on the cone's profiles gives the forces of the element
    /// on the `Cone` geometry, where the two describe the same contact: at
    /// small lateral displacements (the cone drops the rigid roll's terms,
    /// about lam (R + R0)/b = 1.7 % of lam y) and any heave, roll, yaw and
    /// velocities; both wheels.
    #[test]
    fn the_element_on_cone_profiles_gives_the_cone_forces() {
        use crate::elements::rail::Side;
        use crate::elements::testing::{Rng, Stage};
        let (lam, r_rail) = (0.025, 0.05);
        let t = centred_cone_table(lam, r_rail);
        let b0 = t.lookup(0.0).wheels[0].offset[1];
        let table = ProfileTable::new(t, R0, b0, E, 0.25).expect("geometry");
        let cone = Cone::new(lam, R0, r_rail, E, 0.25).expect("cone");
        let mut rng = Rng::new(16);
        let (on_table, on_cone) = (
            [Side::Left, Side::Right]
                .map(|s| element_on(ContactGeometry::Profiles(table.clone()), b0, s)),
            [Side::Left, Side::Right].map(|s| element_on(ContactGeometry::Cone(cone), b0, s)),
        );
        // Worst |difference|/N of N, Q, Y, T_x, T_y, M_z and the force, at
        // y = 0 and at |y| <= 0.2 mm.
        let mut worst = [[0.0f64; 9]; 2];
        for (case, y_max) in [(0, 0.0), (1, 2e-4), (0, 0.0), (1, 2e-4)] {
            let side = (rng.unit() > 0.5) as usize;
            let (on_table, on_cone) = (&on_table[side], &on_cone[side]);
            for _ in 0..40 {
                let mut st = Stage::new(1);
                // y within +-0.2 mm, heave within the static compression.
                st.u[0] = [
                    0.0,
                    rng.sym(y_max),
                    rng.sym(3e-5),
                    rng.sym(2e-5),
                    0.0,
                    rng.sym(1e-3),
                ];
                st.v[0] = [
                    30.0 + rng.sym(0.01),
                    rng.sym(0.01),
                    rng.sym(0.01),
                    rng.sym(0.01),
                    -30.0 / R0 + rng.sym(0.02),
                    0.0,
                ];
                let a = st.run(0.0, on_table);
                let wa = st.w[0];
                let b = st.run(0.0, on_cone);
                let wb = st.w[0];
                assert!(b[0] > 0.0, "in contact: {b:?}");
                // N, Q, Y, T_x, T_y, M_z against the load; the force wrench.
                // The compression differs by the cone's dropped roll terms,
                // 1.55 % of lam y; N = (delta/G)^1.5 by 1.5 times that over delta.
                let dn = 1.5 * b[0] * (0.017 * lam * st.u[0][1].abs() + 1e-9) / b[6];
                assert!((a[0] - b[0]).abs() < dn, "N {} vs {}: {dn}", a[0], b[0]);
                let w = &mut worst[case];
                for k in 0..6 {
                    w[k] = w[k].max((a[k] - b[k]).abs() / b[0]);
                }
                for k in 0..3 {
                    w[6 + k] = w[6 + k].max((wa[k] - wb[k]).abs() / b[0]);
                }
            }
        }
        // Centred: only atan(lam) against lam and the ellipse's
        // cos(gamma)/r against 1/R0 differ.
        assert!(worst[0].iter().all(|w| *w < 2e-4), "{:?}", worst[0]);
        // Displaced: those terms, within 1 % of N for every force.
        assert!(worst[1].iter().all(|w| *w < 1e-2), "{:?}", worst[1]);
    }

    /// The Manchester benchmark's S1002 wheel on UIC60 at 1:40 (inside the
    /// rail profile): centred, the wheel rolls on its nominal circle and the
    /// contact angle is the wheel profile's own slope there; over +-10 mm
    /// (flange contact included) every node has a Hertz ellipse in Kalker's
    /// range, and the geometry is symmetric.
    #[test]
    fn s1002_on_uic60_centred_rolls_on_the_nominal_circle_at_the_profile_slope() {
        let data =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../ferrovia-contact/data");
        let wheel = Profile::load(&data.join("MBench_S1002_v3.prw"), Kind::Wheel).expect("S1002");
        let rail = Profile::load(&data.join("MBench_UIC60_v3.prr"), Kind::Rail).expect("UIC60");
        let t = table(wheel.clone(), rail, 0.010, 2e-4);
        let w0 = t.lookup(0.0).wheels[0];
        let g = ProfileTable::new(t.clone(), R0, w0.offset[1], E, 0.25).expect("geometry");
        let c = g.at(0.0);
        assert!(c.delta_r.abs() < 1e-4, "r(0) - 0.46 = {}", c.delta_r);
        let p = wheel.at_y(w0.y_wheel).expect("on the profile");
        assert!(
            (R0 + p.z - (R0 + c.delta_r)).abs() < 1e-9,
            "r = r_nom + z_wheel"
        );
        // The slope dz/dy of the wheel (z down, y to the field side): the
        // angle tilts towards the flange, atan(-dz/dy).
        let slope_angle = (-p.slope()).atan();
        assert!(
            (c.gamma - slope_angle).abs() < 1e-6,
            "{} vs {slope_angle}",
            c.gamma
        );
        assert!(c.gamma > 0.0 && c.gamma < 0.1, "a tread angle: {}", c.gamma);
        for y in [1e-3, 4e-3, 7.5e-3, 9.9e-3] {
            let (l, r) = (g.at(y), g.at(-y));
            assert!(l.ellipse.iter().chain(&l.kalker).all(|v| v.is_finite()));
            // delta_r(y) = r_l - r_r = -(delta_r(-y)) and Delta r = 2 delta_r - ...
            let d = t.lookup(y).delta_r;
            assert!(
                (d + t.lookup(-y).delta_r).abs() < 1e-6 * d.abs().max(1e-6),
                "symmetric at {y}"
            );
            assert!(
                l.delta_r > r.delta_r,
                "the wheel that moves out rolls on more: {y}"
            );
        }
    }

    /// A wheel with two equal rings at c +- d of its profile, circles of
    /// radius `rho` (z = -(rho - sqrt(rho^2 - u^2)), u = |y - c| - d), c the
    /// wheel position over the crown's top.
    fn two_ring_wheel(c: f64, d: f64, rho: f64) -> Profile {
        let pts = (0..=600)
            .map(|k| {
                let y = -0.08 + 0.15 * k as f64 / 600.0;
                let u = (y - c).abs() - d;
                (y, -(rho - (rho * rho - u * u).sqrt()))
            })
            .collect();
        Profile::from_points("two rings", Kind::Wheel, pts, &[]).expect("wheel")
    }

    fn element_on(
        geometry: ContactGeometry,
        b0: f64,
        side: crate::elements::rail::Side,
    ) -> super::super::wheel_rail::WheelRail {
        use crate::elements::rail::Rail;
        use crate::elements::wheel_rail::{WheelRail, WheelRailParams};
        let p = WheelRailParams {
            wheelset: 0,
            side,
            b0,
            r0: R0,
            rail: Rail {
                speed: 30.0,
                offset: 0.0,
                vertical: None,
                alignment: None,
                cross_level: None,
                b_c: 0.75,
            },
            geometry,
            g: crate::laws::g_worn_tread(R0),
            static_load: 60e3,
            e: E,
            nu: 0.25,
            mu: 0.3,
        };
        WheelRail::new("w".into(), &p).expect("element")
    }

    /// Two equal rings on one crowned rail, centred: both touch at once
    /// (the table's touching point and its secondary one at gap 0), at the
    /// contact angles +-alpha, alpha = asin(d/(R + rho)) where the line of
    /// the circles' centres crosses them. The element carries Q0 on the
    /// two together: each N_k = Q0/(2 cos alpha), delta0 = G N_k^(2/3); the
    /// lateral normal forces and the spin creep of the two points cancel
    /// (Y = 0, M_z = 0), the longitudinal creep adds up (T_x twice one
    /// patch's with A = cos(alpha)/(2 r), B = (1/rho + 1/R)/2).
    #[test]
    fn two_equal_rings_share_the_load_in_closed_form() {
        use crate::elements::rail::Side;
        use crate::elements::testing::Stage;
        use crate::laws::shen_hedrick_elkins::she_factor;
        let (r_rail, rho, d) = (0.05, 0.1, 0.01);
        // Where the crown's top lands on the wheel: a cylinder touches it there.
        let c = table(cone_wheel(0.0, 0.0), crown_rail(r_rail), 1e-4, 1e-4)
            .lookup(0.0)
            .wheels[0]
            .y_wheel;
        let t = table(two_ring_wheel(c, d, rho), crown_rail(r_rail), 1e-3, 1e-4);
        let l = t.lookup(0.0);
        let alpha = (d / (r_rail + rho)).asin();
        assert!(l.second_gap[0].abs() < 1e-9, "gap {}", l.second_gap[0]);
        let mut angles = [l.wheels[0].angle, l.second[0].angle];
        angles.sort_by(f64::total_cmp);
        assert!(
            (angles[0] + alpha).abs() < 1e-6 && (angles[1] - alpha).abs() < 1e-6,
            "{angles:?} vs {alpha}"
        );
        // The contact point on each ring: alpha from its crest.
        let r = R0 - rho * (1.0 - alpha.cos());
        for w in [l.wheels[0], l.second[0]] {
            assert!((w.radius - r).abs() < 1e-7, "r {} vs {r}", w.radius);
        }
        let b0 = l.wheels[0].offset[1];
        let g = ProfileTable::new(t, R0, b0, E, 0.25).expect("geometry");
        let (points, n) = g.points(0.0);
        assert_eq!(n, 2);
        assert!(points.iter().all(|p| p.approach.abs() < 1e-9));
        let q0 = 60e3;
        let g_h = crate::laws::g_worn_tread(R0);
        let n_k = q0 / (2.0 * alpha.cos());
        // The patch of each point, from the circles' curvatures.
        let e = HertzEllipse::same_material(
            alpha.cos() / (2.0 * r),
            0.5 * (1.0 / rho + 1.0 / r_rail),
            E,
            0.25,
        )
        .expect("ellipse");
        let k = KalkerCoefficients::nu_025(e.ratio()).expect("kalker");
        let g_s = E / 2.5;
        let ab = e.a_n * e.b_n * n_k.powf(2.0 / 3.0);
        let (f11, f23) = (g_s * ab * k.c11, g_s * ab.powf(1.5) * k.c23);
        let xi_x = -(r - R0) / R0;
        for (side, sg) in [(Side::Left, 1.0), (Side::Right, -1.0)] {
            let el = element_on(ContactGeometry::Profiles(g.clone()), b0, side);
            let delta0 = g_h * n_k.powf(2.0 / 3.0);
            assert!(
                (el.delta0() - delta0).abs() < 1e-9 * delta0,
                "{} vs {delta0}",
                el.delta0()
            );
            let o = Stage::new(1).run(0.0, &el);
            let close = |what: &str, got: f64, want: f64, tol: f64| {
                assert!((got - want).abs() <= tol, "{what}: {got} vs {want}")
            };
            close("N", o[0], 2.0 * n_k, 1e-6 * n_k);
            close("Q", o[1], q0, 1e-6 * q0);
            close("Y", o[2], 0.0, 1e-6 * q0);
            close("M_z", o[5], 0.0, 1e-6 * q0);
            // Each patch: T_x = -f11 xi_x, T_y = -f23 xi_sp (xi_sp = -side
            // sin(gamma_k)/r), saturated at mu N_k.
            let xi_sp = -sg * alpha.sin() / r;
            let (tx, ty) = (-f11 * xi_x, -f23 * xi_sp);
            let scale = she_factor(tx.hypot(ty) / (0.3 * n_k));
            close("T_x", o[3], 2.0 * tx * scale, 1e-4 * (tx * scale).abs());
            // One point alone would carry all of Q0 at a higher compression.
            let one = g_h * (q0 / alpha.cos()).powf(2.0 / 3.0);
            assert!(el.delta0() < 0.7 * one);
        }
    }

    /// On S1002/UIC60 the rigid contact point jumps on the tread at
    /// y = 0.209 mm (the contact angle from 0.024 to 0.063 rad) and at the
    /// flange root at 4.848 mm (0.13 to 0.29 rad): the touching point alone
    /// would make the lateral force jump with it; with its secondary point
    /// the wheel's forces are continuous across both. (At the flange jump,
    /// 6.252 mm, the flange's minimum of the gap appears within the grid
    /// cell before it, so the table has no secondary point there and the
    /// forces jump: a limit of the two-point table.)
    #[test]
    fn s1002_forces_are_continuous_across_a_jump_of_the_contact_point() {
        use crate::elements::rail::Side;
        use crate::elements::testing::Stage;
        let data =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../ferrovia-contact/data");
        let wheel = Profile::load(&data.join("MBench_S1002_v3.prw"), Kind::Wheel).expect("S1002");
        let rail = Profile::load(&data.join("MBench_UIC60_v3.prr"), Kind::Rail).expect("UIC60");
        let t = table(wheel, rail, 0.008, 1e-4);
        let b0 = t.lookup(0.0).wheels[0].offset[1];
        let jumps: Vec<f64> = t
            .jumps
            .iter()
            .filter(|j| j.side == ferrovia_contact::Side::Left)
            .map(|j| j.y)
            .collect();
        assert!(
            jumps.len() >= 2 && (jumps[0] - 2.091e-4).abs() < 1e-6,
            "{jumps:?}"
        );
        let g = ProfileTable::new(t, R0, b0, E, 0.25).expect("geometry");
        let el = element_on(ContactGeometry::Profiles(g.clone()), b0, Side::Left);
        for y_j in jumps.into_iter().filter(|y| *y < 6e-3) {
            let eps = 1e-8;
            let (a, b) = (g.at(y_j - eps), g.at(y_j + eps));
            assert!(
                (a.gamma - b.gamma).abs() > 0.02,
                "the touching point jumps at {y_j}"
            );
            let mut st = Stage::new(1);
            st.u[0][1] = y_j - eps;
            let before = st.run(0.0, &el);
            st.u[0][1] = y_j + eps;
            let after = st.run(0.0, &el);
            for (k, name) in ["N", "Q", "Y", "T_x", "T_y", "M_z"].iter().enumerate() {
                assert!(
                    (before[k] - after[k]).abs() < 1e-4 * before[0],
                    "{name} at {y_j}: {} vs {}",
                    before[k],
                    after[k]
                );
            }
        }
    }
}

//! Wheel on a rigid rail: Hertz normal force, Kalker creep with
//! Shen-Hedrick-Elkins saturation (trailer-car `contact_w{i}{s}`; seed 001
//! eq. 13 and sec. 2.4).
//!
//! Notation: w is the wheelset (x, y, z, phi = rx, beta = ry, psi = rz from
//! its nominal pose; beta is the spin perturbation, the spin angle is
//! Omega0 t + beta), side = +1 for the left wheel and -1 for the right (the
//! spec's upper and lower signs), V the travelling speed. The rail under the
//! wheel is [`Rail`] at s = V t - offset: z_r, y_r; dy = w.y - y_r (centre
//! of gravity). The [`ContactGeometry`] at y_out = side dy gives approach,
//! delta_r, gamma, spin, shift; the contact point is P = (0, side b, -R0)
//! from the centre with b = b0 + shift (nominal arms: linear kinematics).
//! For the cone of conicity lam (approach = delta_r = lam y_out,
//! gamma = spin = lam, shift = 0) every formula below is the spec's.
//!
//! - Normal compression (m, the vertical gap used as it):
//!   `delta = delta0 + z_r - w.z - side b phi + approach`,
//!   `delta0 = G N0^(2/3)`, N0 = Q0/cos(gamma(0)), Q0 the static wheel load.
//! - Hertz (eq. 13): `N = (delta/G)^1.5` for delta > 0, else 0 (lift-off),
//!   G in m/N^(2/3). The normal on the wheel is `(0, -side N sin th, N cos th)`,
//!   th = gamma + side phi.
//! - Creepages (dimensionless; spin in 1/m):
//!   `xi_x = (w.x' - R0 beta' - side b psi')/V - delta_r/R0`,
//!   `xi_y = (w.y' + R0 phi')/V - psi`,
//!   `xi_sp = psi'/V - side spin/R0`.
//! - Kalker (forces on the wheel, x rolling, z = x × y):
//!   `T_x = -f11 xi_x`, `T_y = -f22 xi_y - f23 xi_sp`, `M_z = f23 xi_y - f33 xi_sp`,
//!   f11, f22 = G_s a b (C11, C22), f23 = G_s (ab)^1.5 C23, f33 = G_s (ab)^2 C33,
//!   G_s = E/(2 (1 + nu)), a and b the Hertz semi-axes at N (both
//!   proportional to N^(1/3) = sqrt(delta/G)).
//! - Shen-Hedrick-Elkins: T_x, T_y, M_z times F'/F at x = hypot(T_x, T_y)/(mu N)
//!   ([`she_factor`]); all 0 when N = 0.
//!
//! T_x, T_y act along the track's x, y at P, M_z about z; the normal at P.
//! Reports (N, N m, m, -): `N`; `Q = N cos th` and `Y = T_y - side N sin th`,
//! the vertical and lateral force of the rail on the wheel; `T_x`, `T_y`,
//! `M_z`; `delta`; `xi_x`, `xi_y`, `xi_sp`; and for assessment `Y_Q` = Y/Q
//! (0 when the wheel lifts off; the derailment quotient, with the sign of Y
//! in track axes; a flange force of a separate [`Flange`](super::flange::Flange)
//! is not in it) and `dQ_Q0` = (Q0 - Q)/Q0, the wheel unloading (positive
//! when unloaded, 1 at lift-off).
//!
//! On profiles the geometry may give a second contact point (the table's
//! secondary minimum of the gap, its approach less by the gap): each point k
//! is compressed by `delta_k` (the formula above with its own approach and
//! arm b_k; the less compressed of two at most by its cap, the depth of the
//! dip of the gap it sits in, so that a point fades in and out with its dip,
//! a shallow dip next to the touching point adds little, and the two trade
//! places continuously at a jump: [`capped`]) and has its own
//! Hertz force, creepages (delta_r_k, spin_k),
//! ellipse, Kalker forces and saturation at mu N_k; the wheel's wrench is
//! their sum. `N`, `Q`, `Y`, `T_x`, `T_y`, `M_z` report the sums (so Y_Q,
//! dQ_Q0 are the wheel's), `delta` and the creepages the touching point's.
//! delta0 is then the compression at which the centred wheel carries Q0 on
//! both points together ([`ContactGeometry::static_compression`]).

use ferrovia_expr::Scalar;
use ferrovia_model::{ContactGeometryDef, Model, Point, WheelRailDef};

use super::BuildElement;
use super::contact_geometry::{Cone, ContactGeometry, ContactPoint, ProfileTable, capped};
use super::rail::{Rail, Side, positive};
use crate::laws::shen_hedrick_elkins::she_factor;
use crate::laws::{ParamError, non_negative};
use crate::{Context, ForceElement, Wrenches, cross};

/// Parameters of a [`WheelRail`] contact.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelRailParams {
    /// The wheelset body (six coordinates).
    pub wheelset: usize,
    pub side: Side,
    /// Lateral distance b0 of the nominal contact point from the wheelset
    /// centre (m), > 0.
    pub b0: f64,
    /// Nominal rolling radius R0 (m), > 0.
    pub r0: f64,
    /// The rail under the wheel; its speed V is also the creepages' V.
    pub rail: Rail,
    /// Contact geometry (the cone of [`Cone`](super::contact_geometry::Cone)).
    pub geometry: ContactGeometry,
    /// Hertz contact constant G (m/N^(2/3)), > 0.
    pub g: f64,
    /// Static vertical wheel load Q0 (N), >= 0: gives delta0 and dQ/Q0.
    pub static_load: f64,
    /// Young's modulus E (Pa), > 0.
    pub e: f64,
    /// Poisson's ratio nu.
    pub nu: f64,
    /// Wheel-rail friction coefficient mu (saturation limit mu N), >= 0.
    pub mu: f64,
}

#[derive(Debug, Clone)]
pub struct WheelRail {
    name: String,
    p: WheelRailParams,
    /// Static compression delta0 = G N0^(2/3) (m).
    delta0: f64,
    /// Shear modulus G_s (Pa).
    g_s: f64,
}

impl WheelRail {
    pub fn new(name: String, p: &WheelRailParams) -> Result<Self, ParamError> {
        p.rail.validate()?;
        positive("b0", p.b0)?;
        positive("R0", p.r0)?;
        positive("G", p.g)?;
        non_negative("Q0", p.static_load)?;
        positive("E", p.e)?;
        non_negative("mu_wr", p.mu)?;
        if !(0.0..0.5).contains(&p.nu) {
            return Err(ParamError::OutOfRange {
                name: "nu",
                value: p.nu,
                min: 0.0,
                max: 0.5,
            });
        }
        let delta0 = match &p.geometry {
            // The spec's delta0 = G (Q0/cos lam)^(2/3), bit for bit.
            ContactGeometry::Cone(_) => {
                let n0 = p.static_load / p.geometry.nominal_angle().cos();
                p.g * n0.powf(2.0 / 3.0)
            }
            ContactGeometry::Profiles(_) => p.geometry.static_compression(p.static_load, p.g),
        };
        Ok(WheelRail {
            name,
            p: p.clone(),
            delta0,
            g_s: p.e / (2.0 * (1.0 + p.nu)),
        })
    }

    /// The static normal compression delta0 (m).
    pub fn delta0(&self) -> f64 {
        self.delta0
    }

    /// The contact points at the wheelset's rail-relative displacement
    /// with their normal compressions delta (m), and how many there are
    /// (the touching point first).
    #[inline]
    fn compressions<S: Scalar>(&self, cx: &Context<'_, S>) -> ([(ContactPoint<S>, S); 2], usize) {
        let p = &self.p;
        let side = p.side.sign();
        let u = &cx.kin.u[p.wheelset];
        let s = p.rail.position(cx.t);
        let dy = u[1] - p.rail.lateral(cx.functions, s);
        let z_r = p.rail.vertical(cx.functions, s, p.side);
        let ([c0, c1], n) = p.geometry.points(dy * side);
        let delta = |c: &ContactPoint<S>| {
            z_r - u[2] - u[3] * (c.shift + p.b0) * side + c.approach + self.delta0
        };
        let d0 = delta(&c0);
        // One point (the cone, traced): no second expression.
        let d1 = if n == 2 { delta(&c1) } else { d0 };
        ([(c0, d0), (c1, d1)], n)
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let ([(c0, d0), (c1, d1)], count) = self.compressions(cx);
        let points = [c0, c1];
        let taken = capped(&points, [d0, d1], count);
        // The touching point alone is the cone's expression, unchanged.
        let mut sum = self.point_forces(cx, w, &c0, taken[0]);
        out[6..10].copy_from_slice(&[d0, sum[6], sum[7], sum[8]]);
        if count == 2 {
            let o = self.point_forces(cx, w, &c1, taken[1]);
            for (s, o) in sum.iter_mut().zip(o).take(6) {
                *s += o;
            }
        }
        let p = &self.p;
        out[..6].copy_from_slice(&sum[..6]);
        let (big_q, big_y) = (sum[1], sum[2]);
        out[10] = S::select(-big_q, || S::c(0.0), || big_y / big_q);
        out[11] = if p.static_load > 0.0 {
            (S::c(p.static_load) - big_q) / p.static_load
        } else {
            S::c(0.0)
        };
    }

    /// One contact point's forces at compression `delta`, added to the
    /// wheelset's wrench: returns N, Q, Y, T_x, T_y, M_z and xi_x, xi_y,
    /// xi_sp.
    #[inline]
    fn point_forces<S: Scalar>(
        &self,
        cx: &Context<'_, S>,
        w: &mut Wrenches<'_, S>,
        c: &ContactPoint<S>,
        delta: S,
    ) -> [S; 9] {
        let p = &self.p;
        let side = p.side.sign();
        let (u, v) = (&cx.kin.u[p.wheelset], &cx.kin.v[p.wheelset]);
        let b = c.shift + p.b0;

        // Normal: Hertz, tilt.
        let q = delta.max(S::c(0.0)) / p.g; // N^(2/3)
        let n = q * q.sqrt();
        let th = c.gamma + u[3] * side;
        let (sin, cos) = th.sin_cos();

        // Creepages.
        let inv_v = 1.0 / p.rail.speed;
        let xi_x = (v[0] - v[4] * p.r0 - v[5] * b * side) * inv_v - c.delta_r / p.r0;
        let xi_y = (v[1] + v[3] * p.r0) * inv_v - u[5];
        let xi_sp = v[5] * inv_v - c.spin * (side / p.r0);

        // Kalker's linear forces from the patch at N, then saturation.
        let ab = c.ellipse[0] * c.ellipse[1] * q;
        let f11 = ab * c.kalker[0] * self.g_s;
        let f22 = ab * c.kalker[1] * self.g_s;
        let f23 = ab * ab.sqrt() * c.kalker[2] * self.g_s;
        let f33 = ab * ab * c.kalker[3] * self.g_s;
        let t_x = -(f11 * xi_x);
        let t_y = -(f22 * xi_y) - f23 * xi_sp;
        let m_z = f23 * xi_y - f33 * xi_sp;
        let scale = if p.mu == 0.0 {
            S::c(0.0)
        } else {
            let mu_n = n * p.mu;
            S::select(-n, || S::c(0.0), || she_factor(t_x.hypot(t_y) / mu_n))
        };
        let (t_x, t_y, m_z) = (t_x * scale, t_y * scale, m_z * scale);

        // On the wheel at P: creep forces and the normal; the spin moment.
        let big_q = n * cos;
        let big_y = t_y - n * sin * side;
        let f = [t_x, big_y, big_q];
        let arm = [S::c(0.0), b * side, S::c(-p.r0)];
        let m = cross(arm, f);
        w.force_at(
            &Point {
                body: Some(p.wheelset),
                offset: [0.0; 3],
            },
            f,
        );
        w.torque(Some(p.wheelset), [m[0], m[1], m[2] + m_z]);
        [n, big_q, big_y, t_x, t_y, m_z, xi_x, xi_y, xi_sp]
    }
}

impl BuildElement for WheelRailDef {
    fn build(&self, name: String, _: &Model) -> Result<Option<Box<dyn ForceElement>>, ParamError> {
        let geometry =
            match &self.geometry {
                &ContactGeometryDef::Cone {
                    conicity,
                    rail_head_radius,
                } => ContactGeometry::Cone(Cone::new(
                    conicity,
                    self.r0,
                    rail_head_radius,
                    self.young,
                    self.poisson,
                )?),
                ContactGeometryDef::Profiles(table) => ContactGeometry::Profiles(
                    ProfileTable::new(table.clone(), self.r0, self.b0, self.young, self.poisson)?,
                ),
            };
        let p = WheelRailParams {
            wheelset: self.wheelset,
            side: self.side.into(),
            b0: self.b0,
            r0: self.r0,
            rail: self.rail.into(),
            geometry,
            g: self.g,
            static_load: self.static_load,
            e: self.young,
            nu: self.poisson,
            mu: self.friction,
        };
        Ok(Some(Box::new(WheelRail::new(name, &p)?)))
    }
}

impl ForceElement for WheelRail {
    fn name(&self) -> &str {
        &self.name
    }

    fn quantities(&self) -> &[&'static str] {
        &[
            "N", "Q", "Y", "T_x", "T_y", "M_z", "delta", "xi_x", "xi_y", "xi_sp", "Y_Q", "dQ_Q0",
        ]
    }

    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.p.wheelset)]
    }

    fn couples_bodies(&self) -> bool {
        false
    }

    fn apply(&self, cx: &Context<'_>, w: &mut Wrenches<'_>, out: &mut [f64]) {
        self.apply_s(cx, w, out)
    }

    /// The cone's geometry is recorded; a profile table is numeric and
    /// refused (the run interprets the model).
    fn trace(
        &self,
        cx: &Context<'_, ferrovia_expr::Sym>,
        w: &mut Wrenches<'_, ferrovia_expr::Sym>,
        out: &mut [ferrovia_expr::Sym],
    ) -> Result<(), crate::Untraceable> {
        if !self.p.geometry.traceable() {
            return Err(crate::Untraceable {
                element: self.name.clone(),
                kind: "wheel_rail on profile tables",
            });
        }
        self.apply_s(cx, w, out);
        Ok(())
    }

    /// A wheelset outside its profile table.
    fn diagnose(&self, cx: &Context<'_>) -> Option<String> {
        let ContactGeometry::Profiles(t) = &self.p.geometry else {
            return None;
        };
        let p = &self.p;
        let s = p.rail.position(cx.t);
        let dy = cx.kin.u[p.wheelset][1] - p.rail.lateral(cx.functions, s);
        let (lo, hi) = t.table().y_range();
        (!t.contains(dy * p.side.sign())).then(|| {
            format!(
                "the wheelset's lateral displacement relative to the rail, {:.3} mm, is outside the \
                 contact table ({:.3} to {:.3} mm); widen the geometry's y_max",
                dy * 1e3,
                lo * 1e3,
                hi * 1e3
            )
        })
    }

    /// The Hertz springs' energy, the integral of N over delta:
    /// (2/5) N delta for delta > 0, summed over the contact points (beyond
    /// a secondary point's cap its N stays, and so does the slope).
    fn potential_energy(&self, cx: &Context<'_>) -> f64 {
        let ([(c0, d0), (c1, d1)], n) = self.compressions(cx);
        let taken = capped(&[c0, c1], [d0, d1], n);
        [d0, d1]
            .iter()
            .zip(taken)
            .take(n)
            .map(|(delta, d)| {
                let d = d.max(0.0);
                let n_d = (d / self.p.g).powf(1.5);
                0.4 * d * n_d + n_d * (delta.max(0.0) - d)
            })
            .sum()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::Functions;
    use crate::elements::contact_geometry::Cone;
    use crate::elements::testing::{Rng, Stage, State, assert_trace_matches, functions};
    use ferrovia_model::FunctionKind;
    use std::f64::consts::FRAC_PI_2;

    pub(crate) const V: f64 = 300.0 / 3.6;
    /// P0 = g (m_c + 2 m_b + 4 m_w + 8 m_cal)/8 (N).
    const P0: f64 = 9.81 * (43_862.5 + 2.0 * 2400.0 + 4.0 * 1850.0 + 8.0 * 40.0) / 8.0;

    /// The S1 irregularities as model functions 0, 1, 2: z_v = 2e-5 cos,
    /// y_a = 1e-4 sin, theta_c = 2e-5 cos of 2 pi s/25.
    pub(crate) fn s1_functions() -> Functions {
        let h = |amplitude: f64, phase: f64| FunctionKind::Harmonic {
            amplitude,
            wavelength: 25.0,
            phase,
        };
        functions(vec![
            ("z_v", h(2e-5, 0.0)),
            ("y_a", h(1e-4, -FRAC_PI_2)),
            ("theta_c", h(2e-5, 0.0)),
        ])
    }

    /// The rail under wheelset `i` (1..=4): offset X_1 - X_i.
    pub(crate) fn s1_rail(i: usize) -> Rail {
        Rail {
            speed: V,
            offset: [0.0, 2.5, 17.5, 20.0][i - 1],
            vertical: Some(0),
            alignment: Some(1),
            cross_level: Some(2),
            b_c: 0.75,
        }
    }

    fn params(side: Side, i: usize) -> WheelRailParams {
        WheelRailParams {
            wheelset: 0,
            side,
            b0: 0.7465,
            r0: 0.46,
            rail: s1_rail(i),
            geometry: ContactGeometry::Cone(Cone::new(0.1, 0.46, 0.30, 2.06e11, 0.25).unwrap()),
            g: crate::laws::g_worn_tread(0.46),
            static_load: P0,
            e: 2.06e11,
            nu: 0.25,
            mu: 0.30,
        }
    }

    fn contact(side: Side, i: usize) -> WheelRail {
        WheelRail::new(format!("contact_w{i}"), &params(side, i)).unwrap()
    }

    #[track_caller]
    fn close(what: &str, got: f64, want: f64, rel: f64) {
        assert!(
            (got - want).abs() <= rel * want.abs(),
            "{what}: {got} != {want}"
        );
    }

    /// Body states of S1 for wheelset i (1..=4).
    fn s1_state(i: usize) -> ([f64; 6], [f64; 6]) {
        match i {
            1 => (
                [0.0, 2e-4, 0.0, 3e-5, 0.0, -1e-3],
                [0.0, 0.05, 0.0, 0.0, -0.2, 0.0],
            ),
            2 => (
                [0.0, 0.01, 0.0, 1.3396e-3, 0.0, 0.0],
                [0.02, 0.0, -0.02, 0.02, 0.0, 0.01],
            ),
            3 => ([0.0; 6], [0.0, 0.0, 0.0, 0.0, -3.0, 0.0]),
            _ => ([0.0, 0.0, 1e-4, 0.0, 0.0, 0.0], [0.0; 6]),
        }
    }

    /// The spec's S0: at rest on even track N = N0, Q = P0, T_y = ±5263.48 N
    /// (outward), M_z = ±16.015 N m, Y = ∓1673.57 N; the derived values
    /// delta0, and the creep coefficients through T_y and M_z.
    #[test]
    fn trailer_car_s0() {
        let mut st = Stage::new(1);
        for (side, sg) in [(Side::Left, 1.0), (Side::Right, -1.0)] {
            let mut p = params(side, 1);
            p.rail.vertical = None;
            p.rail.alignment = None;
            p.rail.cross_level = None;
            let e = WheelRail::new("contact_w1".into(), &p).unwrap();
            close("delta0", e.delta0(), 7.1335e-5, 1e-5);
            let o = st.run(0.0, &e);
            close("N", o[0], 69_486.18, 1e-7);
            close("Q", o[1], 69_139.04, 1e-7);
            close("Q = P0", o[1], P0, 1e-13);
            close("Y", o[2], -sg * 1673.57, 3e-6);
            assert_eq!(o[3], 0.0);
            close("T_y", o[4], sg * 5263.48, 1e-6);
            close("M_z", o[5], sg * 16.015, 3e-5);
            close("xi_sp", o[9], -sg * 0.1 / 0.46, 1e-15);
            assert_eq!((o[7], o[8]), (0.0, 0.0));
            close("Y/Q", o[10], o[2] / o[1], 1e-15);
            assert!(o[11].abs() < 1e-13);
            // The reference script's 12 digits (mpmath, reference/trailer_car.py).
            close("N", o[0], 69_486.182_106_263_89, 1e-12);
            close("T_y", o[4], sg * 5_263.476_803_216_222, 1e-10);
            close("M_z", o[5], sg * 16.015_210_603_315_12, 1e-10);
            // The wrench: (0, Y, Q) at (0, ±b0, -R0) plus M_z.
            assert_eq!(&st.w[0][..3], &[0.0, o[2], o[1]]);
            close("m_x", st.w[0][3], sg * 0.7465 * o[1] + 0.46 * o[2], 1e-12);
            close("m_z", st.w[0][5], o[5], 1e-12);
        }
    }

    /// The spec's S1 numbers that the wheelset states alone give:
    /// N(w1L) = 32270.19 N, T_x(w2L) = 13800.67 N; lift-off on w4; and
    /// every output of the eight contacts against the reference script's
    /// 12 digits.
    #[test]
    fn trailer_car_s1() {
        // (i, side, N, Q, Y, T_x, T_y, M_z, delta) from reference/trailer_car.py.
        #[rustfmt::skip]
        let want: [(usize, Side, [f64; 7]); 8] = [
            (1, Side::Left, [32270.1914562, 32108.8782495, -8296.26792189, -5056.88362872, -5073.66118518, 17.7897678089, 4.27797112335e-05]),
            (1, Side::Right, [82354.0930958, 81942.9122719, -8635.58110169, -9474.80743368, -16854.8133066, 18.5604174979, 7.98902193092e-05]),
            (2, Side::Left, [60490.0497674, 60179.707726, -3500.60309924, 13800.6741752, 2618.94744538, 11.33238103, 6.50368425321e-05]),
            (2, Side::Right, [85346.9513511, 84931.9099206, 3126.21629766, -20400.1903264, -5280.49424665, -12.2271749541, 8.18142265414e-05]),
            (3, Side::Left, [47488.0177089, 47250.7754212, -4358.25278196, -14241.2658245, 382.638275707, 1.02551861647, 5.53468423036e-05]),
            (3, Side::Right, [54350.1305057, 54078.6062365, 4968.78433601, -16298.6285577, -457.174887568, -1.2816704004, 6.05578639848e-05]),
            (4, Side::Left, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -6.08210838461e-05]),
            (4, Side::Right, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -3.56348896405e-05]),
        ];
        let mut st = Stage::new(1);
        st.functions = s1_functions();
        for (i, side, w) in want {
            (st.u[0], st.v[0]) = s1_state(i);
            let o = st.run(1.0, &contact(side, i));
            for (k, &x) in w.iter().enumerate() {
                let what = format!("w{i}{side:?} {}", contact(side, i).quantities()[k]);
                if x == 0.0 {
                    assert_eq!(o[k], 0.0, "{what}");
                } else {
                    close(&what, o[k], x, 1e-10);
                }
            }
        }
        (st.u[0], st.v[0]) = s1_state(1);
        // To half a unit of the spec's last digit.
        let n = st.run(1.0, &contact(Side::Left, 1))[0];
        assert!((n - 32_270.19).abs() <= 0.005, "N(w1L) = {n}");
        (st.u[0], st.v[0]) = s1_state(2);
        let t_x = st.run(1.0, &contact(Side::Left, 2))[3];
        assert!((t_x - 13_800.67).abs() <= 0.005, "T_x(w2L) = {t_x}");
        // w3: beta' = -3 rad/s saturates (x = 10.3 > 3): |T| = mu N.
        (st.u[0], st.v[0]) = s1_state(3);
        let o = st.run(1.0, &contact(Side::Left, 3));
        close("|T| = mu N", o[3].hypot(o[4]), 0.3 * o[0], 1e-12);
        // w4 lifts off: no force at all, fully unloaded.
        (st.u[0], st.v[0]) = s1_state(4);
        let o = st.run(1.0, &contact(Side::Right, 4));
        assert_eq!(st.w[0], [0.0; 6]);
        assert_eq!((o[10], o[11]), (0.0, 1.0));
    }

    /// Closed forms of the creepages: each velocity term alone.
    #[test]
    fn creepages_term_by_term() {
        let mut st = Stage::new(1);
        let e = |side| {
            let mut p = params(side, 1);
            p.rail.vertical = None;
            p.rail.alignment = None;
            p.rail.cross_level = None;
            WheelRail::new("c".into(), &p).unwrap()
        };
        let (b0, r0) = (0.7465, 0.46);
        for (side, sg) in [(Side::Left, 1.0), (Side::Right, -1.0)] {
            st.v[0] = [0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
            close("x'", st.run(0.0, &e(side))[7], 0.1 / V, 1e-14);
            st.v[0] = [0.0, 0.0, 0.0, 0.0, 2.0, 0.0];
            close("beta'", st.run(0.0, &e(side))[7], -r0 * 2.0 / V, 1e-14);
            st.v[0] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.05];
            let o = st.run(0.0, &e(side));
            close("psi' long", o[7], -sg * b0 * 0.05 / V, 1e-14);
            close("psi' spin", o[9], 0.05 / V - sg * 0.1 / r0, 1e-14);
            st.v[0] = [0.0, 0.2, 0.0, 0.1, 0.0, 0.0];
            close(
                "y', phi'",
                st.run(0.0, &e(side))[8],
                (0.2 + r0 * 0.1) / V,
                1e-14,
            );
            st.v[0] = [0.0; 6];
            st.u[0] = [0.0, 2e-3, 0.0, 0.0, 0.0, 4e-3];
            let o = st.run(0.0, &e(side));
            close("dy", o[7], -sg * 0.1 * 2e-3 / r0, 1e-14);
            close("psi", o[8], -4e-3, 1e-14);
            st.u[0] = [0.0; 6];
        }
    }

    /// Normal compression: each displacement alone, and lift-off.
    #[test]
    fn compression_term_by_term() {
        let mut st = Stage::new(1);
        let mut p = params(Side::Left, 1);
        p.rail.vertical = None;
        p.rail.alignment = None;
        p.rail.cross_level = None;
        let e = WheelRail::new("c".into(), &p).unwrap();
        let d0 = e.delta0();
        st.u[0] = [0.0, 0.0, 1e-5, 0.0, 0.0, 0.0];
        close("z", st.run(0.0, &e)[6], d0 - 1e-5, 1e-14);
        st.u[0] = [0.0, 0.0, 0.0, 1e-5, 0.0, 0.0];
        close("phi", st.run(0.0, &e)[6], d0 - 0.7465e-5, 1e-13);
        st.u[0] = [0.0, 1e-4, 0.0, 0.0, 0.0, 0.0];
        close("dy", st.run(0.0, &e)[6], d0 + 1e-5, 1e-13);
        // N = ((d0 + 1e-5)/G)^1.5.
        close(
            "Hertz",
            st.run(0.0, &e)[0],
            ((d0 + 1e-5) / p.g).powf(1.5),
            1e-13,
        );
        st.u[0] = [0.0, 0.0, 2.0 * d0, 0.0, 0.0, 0.0];
        let o = st.run(0.0, &e);
        assert_eq!((o[0], o[3], o[4], o[5]), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn traced_is_applied_through_contact_saturation_and_lift_off() {
        let f = s1_functions();
        let mut rng = Rng::new(31);
        let mut states: Vec<State> = (0..40)
            .map(|_| {
                let mut s = rng.state(1, 1e-4, 0.1);
                s.t = 1.0 + rng.unit();
                s.v[0][4] = rng.sym(4.0);
                s
            })
            .collect();
        for i in 1..=4 {
            let (u, v) = s1_state(i);
            states.push(State {
                t: 1.0,
                u: vec![u],
                v: vec![v],
                normal: 0.0,
            });
        }
        for side in [Side::Left, Side::Right] {
            let outs = assert_trace_matches(&contact(side, 2), &f, &states);
            assert!(outs.iter().any(|o| o[0] == 0.0), "a lift-off");
            assert!(outs.iter().any(|o| o[0] > 0.0), "a contact");
            let saturated = |o: &Vec<f64>| (o[3].hypot(o[4]) - 0.3 * o[0]).abs() <= 1e-9 * o[0];
            assert!(outs.iter().any(|o| o[0] > 0.0 && saturated(o)), "x > 3");
            assert!(outs.iter().any(|o| o[0] > 0.0 && !saturated(o)), "x < 3");
        }
    }

    #[test]
    fn invalid_parameters() {
        let bad = |edit: &dyn Fn(&mut WheelRailParams)| {
            let mut p = params(Side::Left, 1);
            edit(&mut p);
            WheelRail::new("c".into(), &p).unwrap_err()
        };
        assert!(matches!(
            bad(&|p| p.g = 0.0),
            ParamError::NotPositive { name: "G", .. }
        ));
        assert!(matches!(
            bad(&|p| p.rail.speed = 0.0),
            ParamError::NotPositive { name: "V", .. }
        ));
        assert!(matches!(
            bad(&|p| p.mu = -0.1),
            ParamError::Negative { name: "mu_wr", .. }
        ));
        assert!(matches!(
            bad(&|p| p.nu = 0.5),
            ParamError::OutOfRange { name: "nu", .. }
        ));
        assert!(matches!(
            bad(&|p| p.b0 = f64::NAN),
            ParamError::NotFinite { name: "b0", .. }
        ));
        assert!(matches!(
            Cone::new(-0.1, 0.46, 0.3, 2.06e11, 0.25),
            Err(ParamError::Negative { name: "lam", .. })
        ));
        assert!(matches!(
            Cone::new(0.1, 0.46, 0.3, 2.06e11, 0.3),
            Err(ParamError::OutOfRange { name: "nu", .. })
        ));
        // A rail head so flat that b/a < 0.1 is beyond Kalker's table.
        assert!(matches!(
            Cone::new(0.1, 0.46, 1e3, 2.06e11, 0.25),
            Err(ParamError::OutOfRange { name: "b/a", .. })
        ));
    }

    #[test]
    fn apply_allocates_nothing() {
        for side in [Side::Left, Side::Right] {
            let e = contact(side, 2);
            crate::elements::rail::assert_apply_allocates_nothing(&e, &s1_functions(), 1, 1.0);
        }
    }

    /// The normal stiffness at S0 is the spec's 1.5 N0/delta0 = 1.4611e9 N/m
    /// (a central difference of N over the wheelset's heave).
    #[test]
    fn normal_stiffness_at_s0() {
        let mut p = params(Side::Left, 1);
        p.rail.vertical = None;
        p.rail.alignment = None;
        p.rail.cross_level = None;
        let e = WheelRail::new("c".into(), &p).unwrap();
        let mut st = Stage::new(1);
        let h = 1e-9;
        st.u[0][2] = -h;
        let up = st.run(0.0, &e)[0];
        st.u[0][2] = h;
        let down = st.run(0.0, &e)[0];
        let k = (up - down) / (2.0 * h);
        assert!((k - 1.4611e9).abs() < 0.00005e9, "{k}");
        close("k", k, 1.5 * 69_486.182_106_263_89 / e.delta0(), 1e-6);
    }

    /// The irregularities reach the trace as opaque calls of the three
    /// functions at one argument, s = V t - offset.
    #[test]
    fn irregularities_are_opaque_calls_in_the_trace() {
        use crate::elements::testing::{opaque_calls, trace_element};
        let f = s1_functions();
        let t = trace_element(&contact(Side::Left, 2), 1, &f);
        let roots: Vec<_> = t.wrenches.iter().flatten().chain(&t.out).copied().collect();
        let mut ids: Vec<usize> = opaque_calls(&t.graph, &roots)
            .into_iter()
            .map(|(id, order, arity)| {
                assert_eq!((order, arity), (0, 1));
                id
            })
            .collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids, [0, 1, 2]);
    }

    /// S0 for a whole wheelset: its two contacts carry 2 P0 with no net
    /// lateral force, no moment about x or z (the outward T_y and the spin
    /// moments cancel), so the wheelset is in equilibrium with its load.
    #[test]
    fn s0_wheelset_is_balanced() {
        let mut st = Stage::new(1);
        let mut total = [0.0; 6];
        for side in [Side::Left, Side::Right] {
            let mut p = params(side, 1);
            p.rail.vertical = None;
            p.rail.alignment = None;
            p.rail.cross_level = None;
            st.run(0.0, &WheelRail::new("c".into(), &p).unwrap());
            for (t, w) in total.iter_mut().zip(st.w[0]) {
                *t += w;
            }
        }
        close("2 P0", total[2], 2.0 * P0, 1e-13);
        for k in [0, 1, 3, 4, 5] {
            assert!(total[k].abs() < 1e-9, "wrench {k}: {}", total[k]);
        }
    }

    /// The Hertz energy (2/5) N delta is the integral of N over delta
    /// (Simpson's rule from 0 to delta0 + 1e-5).
    #[test]
    fn potential_energy_is_the_integral_of_n() {
        let mut p = params(Side::Left, 1);
        p.rail.vertical = None;
        p.rail.alignment = None;
        p.rail.cross_level = None;
        let e = WheelRail::new("c".into(), &p).unwrap();
        let mut st = Stage::new(1);
        st.u[0][1] = 1e-4; // delta = delta0 + 1e-5
        let cx = crate::Context {
            t: 0.0,
            kin: crate::Kinematics { u: &st.u, v: &st.v },
            functions: &st.functions,
            signals: &[],
        };
        let d = e.delta0() + 1e-5;
        let n = |x: f64| (x / p.g).powf(1.5);
        let k = 2000;
        let h = d / k as f64;
        let simpson: f64 = (0..k)
            .map(|i| {
                let a = i as f64 * h;
                h / 6.0 * (n(a) + 4.0 * n(a + 0.5 * h) + n(a + h))
            })
            .sum();
        close("energy", e.potential_energy(&cx), simpson, 1e-7);
    }

    /// Without friction the contact is the Hertz spring alone.
    #[test]
    fn frictionless() {
        let mut p = params(Side::Left, 1);
        p.mu = 0.0;
        let mut st = Stage::new(1);
        st.functions = s1_functions();
        (st.u[0], st.v[0]) = s1_state(2);
        let o = st.run(1.0, &WheelRail::new("c".into(), &p).unwrap());
        assert_eq!((o[3], o[4], o[5]), (0.0, 0.0, 0.0));
        assert!(o[0] > 0.0);
    }
}

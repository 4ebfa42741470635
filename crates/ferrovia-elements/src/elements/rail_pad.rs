//! Three-component rail pad between a point of a flexible rail and a
//! sleeper's seat (shared/specs/ballasted-train.md, `pad{i}{r}`).
//!
//! With dz = u_z(rail) - u_z(seat), dy = u_y(rail) - u_y(seat) at the two
//! points (m) and dphi = rx(rail) - rx(seat) the relative roll (rad), the
//! force on the rail is F_z = -k_z dz - c_z dz', F_y = -k_y dy - c_y dy'
//! (N) at the rail's point, plus the moment M_t = -k_t dphi - c_t dphi'
//! (N m) about x; the seat takes -F_z, -F_y at its point and -M_t. With the
//! rail's point at its foot (0, 0, -h_f) from the torsion centre, the rail
//! reads dy = y_r + h_f phi_r - sl.y and takes M_x = M_t + h_f F_y, and the
//! seat at (0, ±b_r, 0) reads dz = z_r - (sl.z ± b_r sl.phi): the spec's
//! law follows from the points, not from special cases here.
//! Potential energy: (k_z dz^2 + k_y dy^2 + k_t dphi^2)/2.
//!
//! Reports `fz`, `fy` (N) and `mt` (N m), on the rail.

use ferrovia_expr::Scalar;
use ferrovia_model::{Model, Point, RailPadDef};

use super::BuildElement;
use crate::laws::ParamError;
use crate::{Context, ForceElement, Wrenches, sub};

#[derive(Debug, Clone)]
pub struct RailPad {
    name: String,
    rail: Point,
    seat: Point,
    /// k_z, k_y (N/m), k_t (N m/rad).
    k: [f64; 3],
    /// c_z, c_y (N s/m), c_t (N m s/rad).
    c: [f64; 3],
}

impl RailPad {
    pub fn new(name: String, d: &RailPadDef) -> Self {
        RailPad {
            name,
            rail: d.rail,
            seat: d.seat,
            k: d.stiffness,
            c: d.damping,
        }
    }

    /// (dz, dy, dphi) and their rates.
    fn deltas<S: Scalar>(&self, cx: &Context<'_, S>) -> ([S; 3], [S; 3]) {
        let d = sub(
            cx.kin.displacement(&self.rail),
            cx.kin.displacement(&self.seat),
        );
        let dv = sub(cx.kin.velocity(&self.rail), cx.kin.velocity(&self.seat));
        let roll = |b: Option<usize>, u: &[[S; 6]]| b.map_or(S::c(0.0), |b| u[b][3]);
        let dphi = roll(self.rail.body, cx.kin.u) - roll(self.seat.body, cx.kin.u);
        let dphi_v = roll(self.rail.body, cx.kin.v) - roll(self.seat.body, cx.kin.v);
        ([d[2], d[1], dphi], [dv[2], dv[1], dphi_v])
    }

    /// (F_z, F_y, M_t) on the rail.
    pub fn law<S: Scalar>(&self, cx: &Context<'_, S>) -> [S; 3] {
        let (d, dv) = self.deltas(cx);
        std::array::from_fn(|i| d[i] * -self.k[i] - dv[i] * self.c[i])
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let [fz, fy, mt] = self.law(cx);
        let zero = S::c(0.0);
        w.force_at(&self.rail, [zero, fy, fz]);
        w.torque(self.rail.body, [mt, zero, zero]);
        w.force_at(&self.seat, [zero, -fy, -fz]);
        w.torque(self.seat.body, [-mt, zero, zero]);
        out.copy_from_slice(&[fz, fy, mt]);
    }
}

impl BuildElement for RailPadDef {
    fn build(&self, name: String, _: &Model) -> Result<Option<Box<dyn ForceElement>>, ParamError> {
        Ok(Some(Box::new(RailPad::new(name, self))))
    }
}

impl ForceElement for RailPad {
    fn name(&self) -> &str {
        &self.name
    }

    fn quantities(&self) -> &[&'static str] {
        &["fz", "fy", "mt"]
    }

    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.rail.body, self.seat.body]
    }

    generic_apply!();

    fn potential_energy(&self, cx: &Context<'_>) -> f64 {
        let (d, _) = self.deltas(cx);
        (0..3).map(|i| 0.5 * self.k[i] * d[i] * d[i]).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;

    const H_F: f64 = 0.082;
    const B_R: f64 = 0.75;

    /// The spec's pad at the left rail: rail point (body 0) at its foot,
    /// the sleeper (body 1) seat at +b_r.
    fn pad() -> RailPad {
        RailPad::new(
            "pad5L".into(),
            &RailPadDef {
                rail: Point {
                    body: Some(0),
                    offset: [0.0, 0.0, -H_F],
                },
                seat: Point {
                    body: Some(1),
                    offset: [0.0, B_R, 0.0],
                },
                stiffness: [6.5e7, 3.0e7, 3.656e5],
                damping: [7.5e4, 5.0e4, 421.9],
            },
        )
    }

    #[test]
    fn the_spec_law_at_a_state() {
        let e = pad();
        let mut st = Stage::new(2);
        // Rail point: z_r, y_r, phi_r and rates; sleeper: z, y, phi.
        let (zr, yr, pr) = (-4e-4, 2e-4, 1e-3);
        let (zrv, yrv, prv) = (0.01, -0.02, 0.05);
        let (zs, ys, ps) = (-2e-4, 5e-5, 1e-4);
        let (zsv, ysv, psv) = (0.01, 0.0, -0.03);
        st.u[0] = [0.0, yr, zr, pr, 0.0, 0.0];
        st.v[0] = [0.0, yrv, zrv, prv, 0.0, 0.0];
        st.u[1] = [0.0, ys, zs, ps, 0.0, 0.0];
        st.v[1] = [0.0, ysv, zsv, psv, 0.0, 0.0];
        let out = st.run(0.0, &e);
        // The spec's table, written out.
        let dz = zr - (zs + B_R * ps);
        let dzv = zrv - (zsv + B_R * psv);
        let dy = yr + H_F * pr - ys;
        let dyv = yrv + H_F * prv - ysv;
        let fz = -6.5e7 * dz - 7.5e4 * dzv;
        let fy = -3.0e7 * dy - 5.0e4 * dyv;
        let mt = -3.656e5 * (pr - ps) - 421.9 * (prv - psv);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert!(close(out[0], fz) && close(out[1], fy) && close(out[2], mt));
        // On the rail: F at the foot, M_x = M_t + h_f F_y.
        assert!(close(st.w[0][2], fz) && close(st.w[0][1], fy));
        assert!(close(st.w[0][3], mt + H_F * fy));
        // On the sleeper: -F_z, -F_y at the seat and -M_t: M_x = -b_r F_z - M_t.
        assert!(close(st.w[1][2], -fz) && close(st.w[1][1], -fy));
        assert!(close(st.w[1][3], -B_R * fz - mt));
    }

    #[test]
    fn potential_energy_is_the_work_of_the_force() {
        let e = pad();
        let mut st = Stage::new(2);
        st.u[0] = [0.0, 2e-4, -4e-4, 1e-3, 0.0, 0.0];
        st.u[1] = [0.0, 5e-5, -2e-4, 1e-4, 0.0, 0.0];
        st.run(0.0, &e);
        let energy = |u: &[[f64; 6]]| {
            let v = vec![[0.0; 6]; 2];
            let cx = Context {
                t: 0.0,
                kin: crate::Kinematics { u, v: &v },
                functions: &st.functions,
                signals: &[],
            };
            e.potential_energy(&cx)
        };
        let h = 1e-9;
        for (b, k) in [(0, 1), (0, 2), (0, 3), (1, 1), (1, 2), (1, 3)] {
            let mut up = st.u.clone();
            up[b][k] += h;
            let mut dn = st.u.clone();
            dn[b][k] -= h;
            let de = (energy(&up) - energy(&dn)) / (2.0 * h);
            let w = st.w[b][k];
            assert!(
                (de + w).abs() < 1e-5 * w.abs().max(1.0),
                "body {b} dof {k}: {de} vs {w}"
            );
        }
    }

    #[test]
    fn traced_law_is_applied_law() {
        use crate::elements::testing::{Rng, assert_trace_matches};
        let mut rng = Rng::new(7);
        let states: Vec<_> = (0..16).map(|_| rng.state(2, 0.01, 0.5)).collect();
        let f = crate::functions::Functions::default();
        assert_trace_matches(&pad(), &f, &states);
    }
}

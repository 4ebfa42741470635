//! Rigid wheel-on-support contact with creep force (seed 000 eqs. 8-9).
//!
//! The support (a track mass) is kinematically slaved to the wheel, so the
//! normal force N is a constraint reaction: the builder recovers it from the
//! support's Newton equation, N = n . (f_support - m_support a_support), which
//! is affine in q''. N > 0 pushes the wheel up (+n) and the support down;
//! N < 0 means lift-off and is reported as such.
//!
//! Creep: w = v - r omega_y(wheel) (m/s), v the x speed of the centre of
//! gravity of `travel_speed_of` (seed: the vehicle's speed x'). The creep
//! force F = mu_s N, mu_s = mu_s(v, |w|) sign(w), acts on the wheel at the
//! contact point against x when positive (braking: w > 0).
//!
//! Per unit N the element applies +n and -mu_s e_x at the wheel's contact
//! point and -n at the support's centre of gravity; the builder scales them
//! by N and moves the q''-dependent part into M, which is then non-symmetric.
//! Reports `N` (N), `F` (N), `mu` (-), and for a run's records the creep
//! ratio `slip` = w / v (-).

use ferrovia_expr::Scalar;
use ferrovia_model::{Model, Point, RigidContactDef};

use super::{BuildElement, sign_of};
use crate::laws::ParamError;
use crate::laws::sign::SignRegularisation;
use crate::{Context, ForceElement, Reaction, Wrenches};

#[derive(Debug, Clone)]
pub struct RigidContact {
    name: String,
    wheel: Point,
    support: usize,
    radius: f64,
    creep_law: usize,
    travel_speed_of: usize,
    sign: SignRegularisation,
}

impl RigidContact {
    pub fn new(name: String, d: &RigidContactDef) -> Self {
        let RigidContactDef {
            wheel,
            support,
            radius,
            creep_law,
            travel_speed_of,
            regularisation,
        } = *d;
        let sign = sign_of(regularisation);
        RigidContact {
            name,
            wheel,
            support,
            radius,
            creep_law,
            travel_speed_of,
            sign,
        }
    }

    /// (travelling speed v, creep speed w = v - r omega_y): the creep of
    /// the seed, written once (the force and the reported slip use it).
    pub fn creep_speeds<S: Scalar>(&self, cx: &Context<'_, S>) -> (S, S) {
        let v = cx.kin.cg_velocity(Some(self.travel_speed_of))[0];
        let w = v - cx.kin.omega(self.wheel.body)[1] * self.radius;
        (v, w)
    }

    /// (travelling speed v, creep speed w, signed coefficient mu_s).
    pub fn creep<S: Scalar>(&self, cx: &Context<'_, S>) -> (S, S, S) {
        let (v, w) = self.creep_speeds(cx);
        let mu = cx
            .functions
            .friction_signed(self.creep_law, v, w, self.sign);
        (v, w, mu)
    }

    /// The creep ratio w / v (-), 0 below 1e-9 m/s of travel.
    pub fn slip(&self, cx: &Context<'_>) -> f64 {
        let (v, w) = self.creep_speeds(cx);
        if v.abs() > 1e-9 { w / v } else { 0.0 }
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let (_, _, mu) = self.creep(cx);
        w.force_at(&self.wheel, [-mu, S::c(0.0), S::c(1.0)]);
        w.force_at(
            &Point {
                body: Some(self.support),
                offset: [0.0; 3],
            },
            [S::c(0.0), S::c(0.0), S::c(-1.0)],
        );
        out[2] = mu;
    }

    fn finish_s<S: Scalar>(&self, normal: S, out: &mut [S]) {
        out[0] = normal;
        out[1] = out[2] * normal;
    }
}

impl BuildElement for RigidContactDef {
    fn build(&self, name: String, _: &Model) -> Result<Option<Box<dyn ForceElement>>, ParamError> {
        Ok(Some(Box::new(RigidContact::new(name, self))))
    }
}

impl ForceElement for RigidContact {
    fn name(&self) -> &str {
        &self.name
    }

    fn quantities(&self) -> &[&'static str] {
        &["N", "F", "mu"]
    }

    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.wheel.body, Some(self.support)]
    }

    generic_apply!(finish);

    /// The slip w / v, for a wheel that is a body.
    fn derived_quantities(&self) -> &[&'static str] {
        match self.wheel.body {
            Some(_) => &["slip"],
            None => &[],
        }
    }

    fn derive(&self, cx: &Context<'_>, out: &mut [f64]) {
        if let Some(o) = out.first_mut() {
            *o = self.slip(cx);
        }
    }

    fn reaction(&self) -> Option<Reaction> {
        Some(Reaction {
            support: self.support,
            normal: [0.0, 0.0, 1.0],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;
    use crate::elements::testing::model_sign;
    use crate::laws::friction::CurtiusKniffler;

    #[test]
    fn braking_slip_gives_a_force_against_x_per_unit_normal() {
        let model_fn = ferrovia_model::Function {
            name: "mu_s".into(),
            kind: ferrovia_model::FunctionKind::CurtiusKniffler,
        };
        let model = ferrovia_model::Model {
            name: "t".into(),
            source_name: "t".into(),
            parameters: Default::default(),
            gravity: [0.0, 0.0, -9.81],
            coordinates: vec![],
            functions: vec![model_fn],
            bodies: vec![],
            elements: vec![],
            rails: vec![],
            rail_points: vec![],
        };
        let mut st = Stage::new(3);
        st.functions = crate::functions::Functions::from_model(&model).expect("functions");
        let r = 0.46;
        let e = RigidContact::new(
            "contact1".into(),
            &RigidContactDef {
                wheel: Point {
                    body: Some(1),
                    offset: [0.0, 0.0, -r],
                },
                support: 2,
                radius: r,
                creep_law: 0,
                travel_speed_of: 0,
                regularisation: model_sign(SignRegularisation::Exact),
            },
        );
        st.v[0][0] = 27.78;
        st.v[1][4] = 27.70 / r;
        let out = st.run(0.0, &e);
        let w = 27.78 - 27.70;
        let mu = CurtiusKniffler.eval(27.78, w);
        assert!((out[2] - mu).abs() < 1e-15);
        assert!(mu > 0.0);
        // Per unit N: +1 up on the wheel, -mu along x, and the moment r*mu about y (spins the wheel up).
        assert_eq!(st.w[1][2], 1.0);
        assert_eq!(st.w[1][0], -mu);
        assert!((st.w[1][4] - r * mu).abs() < 1e-15);
        assert_eq!(st.w[2][2], -1.0);
        let mut o = out.clone();
        e.finish(50_000.0, &mut o);
        assert_eq!(o[0], 50_000.0);
        assert!((o[1] - mu * 50_000.0).abs() < 1e-9);
    }
    /// A run's slip: (x' - r phi') / x' of the seed, and 0 at standstill.
    #[test]
    fn reports_the_creep_ratio_for_a_run() {
        let st_functions = crate::elements::testing::functions(vec![(
            "mu_s",
            ferrovia_model::FunctionKind::CurtiusKniffler,
        )]);
        let r = 0.46;
        let e = RigidContact::new(
            "contact1".into(),
            &RigidContactDef {
                wheel: Point {
                    body: Some(1),
                    offset: [0.0, 0.0, -r],
                },
                support: 2,
                radius: r,
                creep_law: 0,
                travel_speed_of: 0,
                regularisation: model_sign(SignRegularisation::Exact),
            },
        );
        assert_eq!(e.derived_quantities(), ["slip"]);
        let mut st = Stage::new(3);
        st.functions = st_functions;
        let mut slip = |x_dot: f64, phi_dot: f64| {
            st.v[0][0] = x_dot;
            st.v[1][4] = phi_dot;
            let cx = crate::Context {
                t: 0.0,
                kin: crate::Kinematics { u: &st.u, v: &st.v },
                functions: &st.functions,
                signals: &[],
            };
            let mut out = [f64::NAN];
            e.derive(&cx, &mut out);
            out[0]
        };
        let s = slip(27.78, 27.70 / r);
        assert!((s - 0.08 / 27.78).abs() < 1e-12, "{s}");
        assert!(slip(20.0, 0.0) == 1.0, "locked wheel");
        assert_eq!(slip(0.0, 3.0), 0.0, "standstill");
    }

    #[test]
    fn traced_creep_is_applied_creep_through_zero_creep() {
        use crate::elements::testing::{Rng, State, assert_trace_matches, functions};
        let f = functions(vec![(
            "mu_s",
            ferrovia_model::FunctionKind::CurtiusKniffler,
        )]);
        // A radius exact in binary, so that zero creep is exactly 0.
        let r = 0.5;
        let mut rng = Rng::new(8);
        // Creep w over ±0.6 m/s around 27.78 m/s (|w/w_p| on both sides of 1),
        // and exactly zero creep.
        let mut states: Vec<State> = (0..48)
            .map(|_| {
                let mut s = rng.state(3, 0.01, 0.1);
                s.v[0][0] = 27.78;
                s.v[1][4] = (27.78 - rng.sym(0.6)) / r;
                s
            })
            .collect();
        let mut zero = rng.state(3, 0.01, 0.1);
        zero.v[0][0] = 20.0;
        zero.v[1][4] = 20.0 / r;
        states.push(zero);
        for sign in [
            SignRegularisation::Exact,
            SignRegularisation::tanh(1e-3).expect("valid"),
        ] {
            let e = RigidContact::new(
                "contact1".into(),
                &RigidContactDef {
                    wheel: Point {
                        body: Some(1),
                        offset: [0.0, 0.0, -r],
                    },
                    support: 2,
                    radius: r,
                    creep_law: 0,
                    travel_speed_of: 0,
                    regularisation: model_sign(sign),
                },
            );
            let outs = assert_trace_matches(&e, &f, &states);
            assert!(outs.iter().any(|o| o[2] > 0.0) && outs.iter().any(|o| o[2] < 0.0));
        }
    }
}

//! Brake block on a wheel with brake-suspension transmission (seed 000 eqs. 4-7).
//!
//! The block bears on the front (`side` = +1) or rear (-1) of the wheel, at
//! r_c = (side*r, 0, 0) from its centre, and hangs from the carrier at the
//! attachment point. Sliding speed (m/s), positive downward at the front and
//! upward at the rear (the wheel surface's direction when rolling forward):
//! v = t . (v_wheel + omega_wheel x r_c - v_hanger), t = (0, 0, -side);
//! for the wagon this is v_i1 = r phik' + z_i1' - zk' and v_i2 = r phik' - z_i2' + zk'.
//!
//! Friction force S = mu_t(F_t, |v|) sign(v) F_t (N), F_t(t) the block force.
//! It brakes the wheel with the moment r_c x (-S t) (= -r S about y). The
//! suspension transmits V = r/(r + delta) S: -V t on the wheel centre, +V t
//! on the carrier at the hanger (seed: +V_i1, -V_i2 on the wheelset).
//! Reports `S` and `V` (N), and for a run's records `F_t` (N).

use ferrovia_expr::{Expr, Scalar, Tape, UserFunctions};
use ferrovia_model::{BrakeBlockDef, Model, Point};

use super::{BuildElement, sign_of};
use crate::laws::ParamError;
use crate::laws::sign::SignRegularisation;
use crate::{Context, ForceElement, Wrenches, add, cross, dot, konst, sub};

/// Largest block-force tape evaluated in a stack buffer.
const FORCE_TAPE: usize = 32;

/// A block force is a function of t only: no user functions.
struct NoFunctions;

impl UserFunctions for NoFunctions {
    fn call(&self, _: usize, _: u8, _: &[f64]) -> f64 {
        f64::NAN
    }
}

#[derive(Debug, Clone)]
pub struct BrakeBlock {
    name: String,
    wheel: usize,
    carrier: Point,
    side: f64,
    radius: f64,
    delta: f64,
    force: Expr,
    /// `force` as a tape when it is small enough for a stack buffer
    /// ([`FORCE_TAPE`] slots): evaluated without walking the tree.
    force_tape: Option<Tape>,
    /// Where the builder puts F_t(t) in `Context::signals`, once bound.
    signal: Option<usize>,
    friction: usize,
    sign: SignRegularisation,
}

impl BrakeBlock {
    #[allow(clippy::too_many_arguments)]
    pub fn new(name: String, d: &BrakeBlockDef) -> Self {
        let BrakeBlockDef {
            wheel,
            carrier,
            side,
            radius,
            delta,
            ref force,
            friction,
            regularisation,
        } = *d;
        let force = force.clone();
        let sign = sign_of(regularisation);
        let tape = Tape::new(&[&force]);
        let force_tape = (tape.len() <= FORCE_TAPE).then_some(tape);
        BrakeBlock {
            name,
            wheel,
            carrier,
            side,
            radius,
            delta,
            force,
            force_tape,
            signal: None,
            friction,
            sign,
        }
    }

    fn tangent(&self) -> [f64; 3] {
        [0.0, 0.0, -self.side]
    }

    /// Block force F_t(t) (N), never negative: the builder's evaluated
    /// signal once bound, else numerically through the small tape when t is
    /// a number, else recorded as its formula.
    pub fn block_force<S: Scalar>(&self, cx: &Context<'_, S>) -> S {
        if let Some(f) = self.signal.and_then(|k| cx.signals.get(k)) {
            return match f.value() {
                Some(f) => S::c(f.max(0.0)),
                None => f.max(S::c(0.0)),
            };
        }
        let t = cx.t;
        match t.value() {
            Some(t) => S::c(self.block_force_at(t)),
            None => S::expr(&self.force, &[t]).max(S::c(0.0)),
        }
    }

    fn block_force_at(&self, t: f64) -> f64 {
        let f = match &self.force_tape {
            Some(tape) => {
                let mut buf = [0.0; FORCE_TAPE];
                tape.init(&mut buf);
                tape.eval(&[t], &NoFunctions, &mut buf);
                buf[tape.root(0)]
            }
            None => self.force.eval(&[t], &|_, _, _| f64::NAN),
        };
        f.max(0.0)
    }

    /// Sliding speed v (m/s).
    pub fn sliding_speed<S: Scalar>(&self, cx: &Context<'_, S>) -> S {
        let rc = konst([self.side * self.radius, 0.0, 0.0]);
        let surface = add(
            cx.kin.cg_velocity(Some(self.wheel)),
            cross(cx.kin.omega(Some(self.wheel)), rc),
        );
        dot(
            konst(self.tangent()),
            sub(surface, cx.kin.velocity(&self.carrier)),
        )
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let f_t = self.block_force(cx);
        let v = self.sliding_speed(cx);
        let s = cx.functions.friction(self.friction, f_t, v.abs()) * self.sign.sign(v) * f_t;
        let big_v = s * (self.radius / (self.radius + self.delta));
        let t = self.tangent();
        let rc = [self.side * self.radius, 0.0, 0.0];
        w.torque(
            Some(self.wheel),
            cross(konst(rc), [s * -t[0], s * -t[1], s * -t[2]]),
        );
        w.force_at(
            &Point {
                body: Some(self.wheel),
                offset: [0.0; 3],
            },
            [big_v * -t[0], big_v * -t[1], big_v * -t[2]],
        );
        w.force_at(&self.carrier, [big_v * t[0], big_v * t[1], big_v * t[2]]);
        out[0] = s;
        out[1] = big_v;
    }
}

impl BuildElement for BrakeBlockDef {
    fn build(&self, name: String, _: &Model) -> Result<Option<Box<dyn ForceElement>>, ParamError> {
        Ok(Some(Box::new(BrakeBlock::new(name, self))))
    }
}

impl ForceElement for BrakeBlock {
    fn name(&self) -> &str {
        &self.name
    }

    fn quantities(&self) -> &[&'static str] {
        &["S", "V"]
    }

    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.wheel), self.carrier.body]
    }

    generic_apply!();

    fn signals(&self) -> Vec<Expr> {
        vec![self.force.clone()]
    }

    fn derived_quantities(&self) -> &[&'static str] {
        &["F_t"]
    }

    /// F_t(t) (N), never negative, from the command's formula (the
    /// builder's shared signal evaluates the same formula).
    fn derive(&self, cx: &Context<'_>, out: &mut [f64]) {
        out[0] = self.force.eval(&[cx.t], &|_, _, _| f64::NAN).max(0.0);
    }

    fn bind_signals(&mut self, at: &[usize]) {
        self.signal = at.first().copied();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;
    use crate::elements::testing::model_sign;
    use crate::laws::friction::KarwatzkiP10;

    fn stage() -> Stage {
        let model = ferrovia_model::Model {
            name: "t".into(),
            source_name: "t".into(),
            parameters: Default::default(),
            gravity: [0.0, 0.0, -9.81],
            coordinates: vec![],
            functions: vec![ferrovia_model::Function {
                name: "mu_t".into(),
                kind: ferrovia_model::FunctionKind::Karwatzki,
            }],
            bodies: vec![],
            elements: vec![],
            rails: vec![],
            rail_points: vec![],
        };
        let mut st = Stage::new(2);
        st.functions = crate::functions::Functions::from_model(&model).expect("functions");
        st
    }

    fn block(side: f64) -> BrakeBlock {
        let ast = ferrovia_expr::parse("40000").expect("parses");
        let force = Expr::compile(&ast, &|_: &str| None, &|_: &str| None).expect("compiles");
        BrakeBlock::new(
            "b".into(),
            &BrakeBlockDef {
                wheel: 1,
                carrier: Point {
                    body: Some(0),
                    offset: [4.8 * side, 0.0, 0.0],
                },
                side,
                radius: 0.46,
                delta: 0.08,
                force,
                friction: 0,
                regularisation: model_sign(SignRegularisation::Exact),
            },
        )
    }

    #[test]
    fn front_and_rear_sliding_speeds_are_the_seeds_eq_5() {
        let mut st = stage();
        let (r, phid, z1d, zkd, thetad) = (0.46, 60.0, 0.01, 0.012, 0.002);
        // Carrier S: z' = z1d at its CG, nose-up pitch rate thetad = -omega_y.
        st.v[0] = [27.78, 0.0, z1d, 0.0, -thetad, 0.0];
        st.v[1] = [27.78, 0.0, zkd, 0.0, phid, 0.0];
        let front = block(1.0);
        let cx = crate::Context {
            t: 0.0,
            kin: crate::Kinematics { u: &st.u, v: &st.v },
            functions: &st.functions,
            signals: &[],
        };
        let z_hanger_front = z1d + 4.8 * thetad;
        assert!((front.sliding_speed(&cx) - (r * phid + z_hanger_front - zkd)).abs() < 1e-12);
        let rear = block(-1.0);
        let z_hanger_rear = z1d - 4.8 * thetad;
        assert!((rear.sliding_speed(&cx) - (r * phid - z_hanger_rear + zkd)).abs() < 1e-12);
    }

    /// Once bound, the block force is the builder's signal (clamped at 0),
    /// not the block's own expression (here a constant 40 kN).
    #[test]
    fn a_bound_block_reads_its_force_from_the_signals() {
        let st = stage();
        let mut b = block(1.0);
        assert_eq!(b.signals().len(), 1);
        let at = |signals: &'static [f64]| crate::Context {
            t: 0.0,
            kin: crate::Kinematics { u: &st.u, v: &st.v },
            functions: &st.functions,
            signals,
        };
        assert_eq!(b.block_force(&at(&[])), 40_000.0);
        b.bind_signals(&[2]);
        assert_eq!(b.block_force(&at(&[1.0, 2.0, 25_000.0])), 25_000.0);
        assert_eq!(b.block_force(&at(&[1.0, 2.0, -5.0])), 0.0);
    }

    /// A run's F_t: the command 40 kN - 5 kN/s t, clamped at zero once released.
    #[test]
    fn reports_the_block_force_command_for_a_run() {
        let st = stage();
        let ast = ferrovia_expr::parse("40000 - 5000*t").expect("parses");
        let force = Expr::compile(
            &ast,
            &|n: &str| (n == "t").then_some(ferrovia_expr::Symbol::Var(0)),
            &|_: &str| None,
        )
        .expect("compiles");
        let mut b = block(1.0);
        b.force = force;
        assert_eq!(b.derived_quantities(), ["F_t"]);
        for (t, expected) in [(0.0, 40_000.0), (2.0, 30_000.0), (8.0, 0.0), (10.0, 0.0)] {
            let cx = crate::Context {
                t,
                kin: crate::Kinematics { u: &st.u, v: &st.v },
                functions: &st.functions,
                signals: &[],
            };
            let mut out = [f64::NAN];
            b.derive(&cx, &mut out);
            assert_eq!(out[0], expected, "t = {t}");
        }
    }

    #[test]
    fn forces_follow_the_spec_signs() {
        let mut st = stage();
        st.v[1][4] = 60.0;
        let out = st.run(0.0, &block(1.0));
        let s = KarwatzkiP10::new(SignRegularisation::Exact)
            .expect("law")
            .mu(40_000.0, 0.46 * 60.0)
            * 40_000.0;
        assert!((out[0] - s).abs() < 1e-9);
        let v = 0.46 / (0.46 + 0.08) * s;
        assert!((out[1] - v).abs() < 1e-9);
        assert!((st.w[1][4] + 0.46 * s).abs() < 1e-9, "brakes the wheel");
        assert!((st.w[1][2] - v).abs() < 1e-9, "+V_i1 on the wheelset");
        assert!((st.w[0][2] + v).abs() < 1e-9, "-V_i1 on S");
        let out = st.run(0.0, &block(-1.0));
        assert!((st.w[1][2] + out[1]).abs() < 1e-9, "-V_i2 on the wheelset");
        assert!((st.w[0][2] - out[1]).abs() < 1e-9, "+V_i2 on S");
    }
    #[test]
    fn traced_block_is_applied_block_through_zero_sliding_and_released() {
        use crate::elements::testing::{Rng, State, assert_trace_matches};
        let st = stage();
        // The block force falls from 40 kN and is released (clamped to 0) after t = 8 s.
        let ast = ferrovia_expr::parse("40000 - 5000*t").expect("parses");
        let force = Expr::compile(
            &ast,
            &|n: &str| (n == "t").then_some(ferrovia_expr::Symbol::Var(0)),
            &|_: &str| None,
        )
        .expect("compiles");
        let mut rng = Rng::new(10);
        let mut states: Vec<State> = (0..32)
            .map(|_| {
                let mut s = rng.state(2, 0.01, 0.05);
                s.v[1][4] = rng.sym(0.2);
                s
            })
            .collect();
        let mut still = rng.state(2, 0.0, 0.0);
        still.t = 1.0;
        states.push(still);
        for (side, sign) in [
            (1.0, SignRegularisation::Exact),
            (-1.0, SignRegularisation::tanh(1e-2).expect("valid")),
        ] {
            let e = BrakeBlock::new(
                "b".into(),
                &BrakeBlockDef {
                    wheel: 1,
                    carrier: Point {
                        body: Some(0),
                        offset: [4.8 * side, 0.0, 0.0],
                    },
                    side,
                    radius: 0.46,
                    delta: 0.08,
                    force: force.clone(),
                    friction: 0,
                    regularisation: model_sign(sign),
                },
            );
            let outs = assert_trace_matches(&e, &st.functions, &states);
            assert!(outs.iter().any(|o| o[0] > 0.0) && outs.iter().any(|o| o[0] < 0.0));
            assert_eq!(outs.last().expect("a state")[0], 0.0);
            let released = states
                .iter()
                .zip(&outs)
                .filter(|(s, o)| s.t > 8.0 && o[0] == 0.0);
            assert!(released.count() > 0);
        }
    }
}

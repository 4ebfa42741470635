//! Friction between two points along a track axis with a given normal force:
//! v = v(first) - v(second) along `axis` (m/s); force on the first body
//! -mu(|v|) sign_reg(v) N (N), reaction on the second. mu comes from a
//! one-variable law (Coulomb, Stribeck, table of |v|); sign_reg is the stated
//! regularisation (tanh(v/v_eps) by default). Reports `force` and `mu`.

use ferrovia_expr::Scalar;
use ferrovia_model::FrictionDef;

use super::axial::{Axial, AxialLaw};
use super::sign_of;
use crate::Context;
use crate::laws::sign::SignRegularisation;

/// Friction: the [`Axial`] shell over [`SlidingFriction`].
pub type Friction = Axial<SlidingFriction>;

/// The friction law of the element: a model friction function mu(|v|) (by
/// its index in `Functions`), a regularised sign and a fixed normal force.
#[derive(Debug, Clone)]
pub struct SlidingFriction {
    /// Index of the friction law among the model's functions.
    pub law: usize,
    /// Normal force N (N).
    pub normal: f64,
    pub sign: SignRegularisation,
}

impl Friction {
    pub fn new(name: String, d: &FrictionDef) -> Self {
        let law = SlidingFriction {
            law: d.friction,
            normal: d.normal_force,
            sign: sign_of(d.regularisation),
        };
        Axial::along_axis(name, d.first, d.second, d.axis, 0.0, law)
    }
}

impl AxialLaw for SlidingFriction {
    const QUANTITIES: &'static [&'static str] = &["force", "mu"];
    fn force<S: Scalar>(&self, cx: &Context<'_, S>, _: S, v: S, out: &mut [S]) -> S {
        let mu = cx.functions.friction(self.law, S::c(0.0), v.abs());
        let f = -mu * self.sign.sign(v) * self.normal;
        out[0] = f;
        out[1] = mu;
        f
    }
}

/// What the kind's tests name beside the kind.
#[cfg(test)]
use ferrovia_model::Point;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;
    use crate::elements::testing::model_sign;

    #[test]
    fn stribeck_friction_opposes_sliding() {
        let model = ferrovia_model::Model {
            name: "t".into(),
            source_name: "t".into(),
            parameters: Default::default(),
            gravity: [0.0; 3],
            coordinates: vec![],
            functions: vec![ferrovia_model::Function {
                name: "mu".into(),
                kind: ferrovia_model::FunctionKind::Stribeck {
                    mu_s: 0.5,
                    mu_k: 0.3,
                    alpha: 2.0,
                },
            }],
            bodies: vec![],
            elements: vec![],
            rails: vec![],
            rail_points: vec![],
        };
        let mut st = Stage::new(1);
        st.functions = crate::functions::Functions::from_model(&model).expect("functions");
        let e = Friction::new(
            "f".into(),
            &FrictionDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                second: Point {
                    body: None,
                    offset: [0.0; 3],
                },
                axis: 0,
                friction: 0,
                normal_force: 1000.0,
                regularisation: model_sign(SignRegularisation::Exact),
            },
        );
        st.v[0][0] = 0.5;
        let out = st.run(0.0, &e);
        let mu = 0.3 + 0.2 * (-1.0f64).exp();
        assert!((out[1] - mu).abs() < 1e-12);
        assert!((st.w[0][0] + mu * 1000.0).abs() < 1e-9);
    }
    #[test]
    fn traced_friction_is_applied_friction_through_zero_speed() {
        use crate::elements::testing::{Rng, State, assert_trace_matches, functions};
        use ferrovia_model::FunctionKind;
        let f = functions(vec![
            ("coulomb", FunctionKind::Coulomb { mu: 0.3 }),
            (
                "stribeck",
                FunctionKind::Stribeck {
                    mu_s: 0.5,
                    mu_k: 0.3,
                    alpha: 2.0,
                },
            ),
            ("karwatzki", FunctionKind::Karwatzki),
            (
                "table",
                FunctionKind::Table1d {
                    x: vec![0.0, 0.5, 2.0],
                    y: vec![0.4, 0.35, 0.2],
                },
            ),
        ]);
        let mut rng = Rng::new(9);
        let mut states: Vec<State> = (0..24).map(|_| rng.state(2, 0.01, 0.01)).collect();
        states.push(rng.state(2, 0.01, 0.0)); // sliding speed exactly 0
        for law in 0..4 {
            for sign in [
                SignRegularisation::Exact,
                SignRegularisation::tanh(2e-3).expect("valid"),
                SignRegularisation::linear(2e-3).expect("valid"),
            ] {
                let e = Friction::new(
                    "f".into(),
                    &FrictionDef {
                        first: Point {
                            body: Some(0),
                            offset: [0.1, 0.0, -0.2],
                        },
                        second: Point {
                            body: Some(1),
                            offset: [0.0; 3],
                        },
                        axis: 0,
                        friction: law,
                        normal_force: 1e4,
                        regularisation: model_sign(sign),
                    },
                );
                let outs = assert_trace_matches(&e, &f, &states);
                assert_eq!(outs.last().expect("a state")[0], 0.0);
                assert!(outs.iter().any(|o| o[0] > 0.0) && outs.iter().any(|o| o[0] < 0.0));
            }
        }
    }

    #[test]
    fn a_table_law_is_recorded_as_an_opaque_call_served_by_functions() {
        use crate::elements::testing::{functions, trace_element};
        use crate::functions::FRICTION_ORDER;
        use ferrovia_expr::GraphNode;
        let f = functions(vec![(
            "table",
            ferrovia_model::FunctionKind::Table1d {
                x: vec![0.0, 0.5, 2.0],
                y: vec![0.4, 0.35, 0.2],
            },
        )]);
        let e = Friction::new(
            "f".into(),
            &FrictionDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                second: Point {
                    body: None,
                    offset: [0.0; 3],
                },
                axis: 0,
                friction: 0,
                normal_force: 1e4,
                regularisation: model_sign(SignRegularisation::Exact),
            },
        );
        let traced = trace_element(&e, 1, &f);
        let mu = traced.out[1];
        let GraphNode::User {
            id,
            order,
            arity,
            args,
        } = traced.graph.node(mu)
        else {
            panic!("mu is not an opaque call: {:?}", traced.graph.node(mu));
        };
        assert_eq!((id, order, arity), (0, FRICTION_ORDER, 2));
        assert_eq!(traced.graph.node(args[0]), GraphNode::Const(0.0));
        assert!(matches!(
            traced.graph.node(args[1]),
            GraphNode::Call1("abs", _)
        ));
        // The tape evaluates it through `Functions::call`: 0.35 at |v| = 0.5,
        // and a linear interpolation between samples.
        let tape = traced.graph.tape(&[mu]);
        let mut buf = tape.buffer::<f64>();
        let mut vars = vec![0.0; 14];
        for (v, expected) in [(-0.5, 0.35), (1.25, 0.275), (0.25, 0.375)] {
            vars[7] = v; // v_x of body 0
            tape.eval(&vars, &f, &mut buf);
            assert!((buf[tape.root(0)] - expected).abs() < 1e-15, "{v}");
            assert_eq!(buf[tape.root(0)], f.call(0, FRICTION_ORDER, &[0.0, v]));
        }
    }
}

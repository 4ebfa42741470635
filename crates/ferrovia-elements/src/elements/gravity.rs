//! Gravity: m g at every body's centre of gravity (N), g the model's gravity
//! vector (m/s^2, default (0, 0, -9.81)). Potential energy -sum m g . u_cg.
//! Reports `force`: the total weight along z.

use ferrovia_expr::Scalar;
use ferrovia_model::Model;

use crate::{Context, ForceElement, Wrenches, dot};

#[derive(Debug, Clone)]
pub struct Gravity {
    masses: Vec<f64>,
    g: [f64; 3],
}

impl Gravity {
    pub fn new(model: &Model) -> Self {
        Gravity {
            masses: model.bodies.iter().map(|b| b.mass).collect(),
            g: model.gravity,
        }
    }
}

impl Gravity {
    fn apply_s<S: Scalar>(&self, _cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let mut total = S::c(0.0);
        for (b, &m) in self.masses.iter().enumerate() {
            let f = &mut w.w[b];
            f[0] += S::c(m * self.g[0]);
            f[1] += S::c(m * self.g[1]);
            f[2] += S::c(m * self.g[2]);
            total += S::c(m * self.g[2]);
        }
        out[0] = total;
    }
}

impl ForceElement for Gravity {
    fn name(&self) -> &str {
        "gravity"
    }

    fn quantities(&self) -> &[&'static str] {
        &["force"]
    }

    fn bodies(&self) -> Vec<Option<usize>> {
        (0..self.masses.len()).map(Some).collect()
    }

    fn couples_bodies(&self) -> bool {
        false
    }

    generic_apply!();

    fn potential_energy(&self, cx: &Context<'_>) -> f64 {
        self.masses
            .iter()
            .enumerate()
            .map(|(b, &m)| -m * dot(self.g, [cx.kin.u[b][0], cx.kin.u[b][1], cx.kin.u[b][2]]))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;

    /// A model of two fixed bodies (22 t and 1.2 t) under `gravity`.
    fn two_bodies(gravity: [f64; 3]) -> ferrovia_model::Model {
        let mut model = ferrovia_model::Model {
            name: "t".into(),
            source_name: "t".into(),
            parameters: Default::default(),
            gravity,
            coordinates: vec![],
            functions: vec![],
            bodies: vec![],
            elements: vec![],
            rails: vec![],
            rail_points: vec![],
        };
        for (i, m) in [22000.0, 1200.0].into_iter().enumerate() {
            model.bodies.push(ferrovia_model::Body {
                name: format!("b{i}"),
                mass: m,
                inertia: [[0.0; 3]; 3],
                cg: [0.0; 3],
                points: Default::default(),
                joint: ferrovia_model::Joint {
                    kind: ferrovia_model::JointKind::Fixed,
                    u: std::array::from_fn(|_| ferrovia_expr::Expr::constant(0.0)),
                },
                tree: None,
            });
        }
        model
    }

    #[test]
    fn weight_at_every_centre_of_gravity_and_its_potential() {
        let g = Gravity::new(&two_bodies([0.0, 0.0, -9.81]));
        let mut st = Stage::new(2);
        st.u[0][2] = 0.01;
        st.u[1][2] = -0.002;
        let out = st.run(0.0, &g);
        assert_eq!(st.w[0][2], -22000.0 * 9.81);
        assert_eq!(st.w[1][2], -1200.0 * 9.81);
        assert_eq!(out[0], -(22000.0 + 1200.0) * 9.81);
        let cx = Context {
            t: 0.0,
            kin: crate::Kinematics { u: &st.u, v: &st.v },
            functions: &st.functions,
            signals: &[],
        };
        let v = 22000.0 * 9.81 * 0.01 - 1200.0 * 9.81 * 0.002;
        assert!((g.potential_energy(&cx) - v).abs() < 1e-9);
    }
    #[test]
    fn traced_weight_is_applied_weight() {
        use crate::elements::testing::{Rng, assert_trace_matches};
        let model = two_bodies([0.3, -0.1, -9.81]);
        let mut rng = Rng::new(1);
        let states: Vec<_> = (0..8).map(|_| rng.state(2, 0.1, 1.0)).collect();
        let f = crate::functions::Functions::default();
        let outs = assert_trace_matches(&Gravity::new(&model), &f, &states);
        assert_eq!(outs[0][0], -23200.0 * 9.81);
    }
}

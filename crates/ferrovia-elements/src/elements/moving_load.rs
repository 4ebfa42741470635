//! A constant load moving along a flexible rail (shared/specs/ballasted-train.md,
//! check 5): the force (0, F_y, F_z) (N) and the moment (M_x, 0, 0) (N m)
//! on the rail at its torsion centre at X(t) = x0 + V t, +z up, +y left.
//! Its point is a moving rail point: the builder projects the wrench onto
//! the modes with the shapes at X(t) (sum_p F_p Z_k(X_p)).
//!
//! Reports `x` (X(t), m), `z` and `y` (the rail's deflection under the
//! load, m) and `fz` (N). Work: the load is not conservative on a moving
//! point; no potential energy.

use ferrovia_expr::Scalar;
use ferrovia_model::{Model, MovingLoadDef, Point};

use super::BuildElement;
use crate::laws::ParamError;
use crate::{Context, ForceElement, Wrenches};

#[derive(Debug, Clone)]
pub struct MovingLoad {
    name: String,
    point: Point,
    x0: f64,
    speed: f64,
    /// (F_y, F_z) N, M_x N m.
    fy: f64,
    fz: f64,
    mx: f64,
}

impl MovingLoad {
    pub fn new(name: String, d: &MovingLoadDef) -> Self {
        MovingLoad {
            name,
            point: d.point,
            x0: d.x0,
            speed: d.speed,
            fy: d.lateral,
            fz: d.vertical,
            mx: d.roll,
        }
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let zero = S::c(0.0);
        w.force_at(&self.point, [zero, S::c(self.fy), S::c(self.fz)]);
        w.torque(self.point.body, [S::c(self.mx), zero, zero]);
        let u = cx.kin.displacement(&self.point);
        out[0] = cx.t * self.speed + self.x0;
        out[1] = u[2];
        out[2] = u[1];
        out[3] = S::c(self.fz);
    }
}

impl BuildElement for MovingLoadDef {
    fn build(&self, name: String, _: &Model) -> Result<Option<Box<dyn ForceElement>>, ParamError> {
        Ok(Some(Box::new(MovingLoad::new(name, self))))
    }
}

impl ForceElement for MovingLoad {
    fn name(&self) -> &str {
        &self.name
    }

    fn quantities(&self) -> &[&'static str] {
        &["x", "z", "y", "fz"]
    }

    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.point.body]
    }

    /// Its wrench does not depend on any state: it couples nothing.
    fn couples_bodies(&self) -> bool {
        false
    }

    generic_apply!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;

    #[test]
    fn applies_its_wrench_and_reports_where_it_is() {
        let e = MovingLoad::new(
            "load_L".into(),
            &MovingLoadDef {
                point: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                x0: 30.0,
                speed: 83.3,
                lateral: 500.0,
                vertical: -68750.0,
                roll: 12.0,
            },
        );
        let mut st = Stage::new(1);
        st.u[0] = [0.0, 1e-5, -8e-4, 0.0, 0.0, 0.0];
        let out = st.run(0.1, &e);
        assert_eq!(st.w[0], [0.0, 500.0, -68750.0, 12.0, 0.0, 0.0]);
        assert!((out[0] - 38.33).abs() < 1e-12);
        assert_eq!(&out[1..], &[-8e-4, 1e-5, -68750.0]);
    }
}

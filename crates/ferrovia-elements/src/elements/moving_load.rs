//! A constant load moving along a flexible rail (shared/specs/ballasted-train.md,
//! check 5): the force (0, F_y, F_z) (N) and the moment (M_x, 0, 0) (N m)
//! on the rail at its torsion centre at X(t) = x0 + V t, +z up, +y left.
//! Its point is a moving rail point: the builder projects the wrench onto
//! the modes with the shapes at X(t) (sum_p F_p Z_k(X_p)).
//!
//! Reports `x` (X(t), m), `z` and `y` (the rail's deflection under the
//! load, m) and `fz` (N). Work: the load is not conservative on a moving
//! point; no potential energy. A load that has left its rail (X outside
//! [0, l_r]) makes F infinite, and [`ForceElement::diagnose`] says when and
//! where: a run stops there with that message.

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
    /// l_r of the rail, m.
    length: f64,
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
            length: d.rail_length,
            fy: d.lateral,
            fz: d.vertical,
            mx: d.roll,
        }
    }

    /// X(t), m.
    fn position<S: Scalar>(&self, t: S) -> S {
        t * self.speed + self.x0
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        let zero = S::c(0.0);
        let x = self.position(cx.t);
        // 1 on the rail, infinite once the load has left it.
        let on = S::c(1.0) / ((S::c(self.length) - x).step() * x.step());
        let fz = on * self.fz;
        w.force_at(&self.point, [zero, on * self.fy, fz]);
        w.torque(self.point.body, [on * self.mx, zero, zero]);
        let u = cx.kin.displacement(&self.point);
        out[0] = x;
        out[1] = u[2];
        out[2] = u[1];
        out[3] = fz;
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

    fn diagnose(&self, cx: &Context<'_>) -> Option<String> {
        let x = self.position(cx.t);
        (!(0.0..=self.length).contains(&x)).then(|| {
            format!(
                "moving load `{}` has left its rail at t = {} s: X = {x} m is outside [0, {}] m",
                self.name, cx.t, self.length
            )
        })
    }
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
                rail_length: 120.0,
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
        let cx = |t| Context {
            t,
            kin: crate::Kinematics { u: &st.u, v: &st.v },
            functions: &st.functions,
            signals: &[],
        };
        assert_eq!(e.diagnose(&cx(0.1)), None);
        // At t = 1.1 s it is at X = 121.63 m, beyond the 120 m rail.
        let msg = e.diagnose(&cx(1.1)).expect("off the rail");
        assert!(
            msg.contains("`load_L` has left its rail at t = 1.1 s"),
            "{msg}"
        );
        let mut st2 = Stage::new(1);
        st2.run(1.1, &e);
        assert!(!st2.w[0][2].is_finite());
    }
}

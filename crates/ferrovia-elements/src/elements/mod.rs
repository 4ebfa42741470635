//! The force-element library: one file per element, each implementing
//! [`ForceElement`](crate::ForceElement). [`build`] turns a model's element
//! definitions into trait objects.
//!
//! Every element writes its law once, as a generic `apply_s` over
//! [`ferrovia_expr::Scalar`]; the `generic_apply!` macro turns it into both
//! [`ForceElement::apply`] (numbers) and [`ForceElement::trace`] (recorded
//! for code generation), so the two can never disagree.

/// The two trait methods of an element with a generic
/// `fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S])`
/// (and, with `finish`, of a reaction element with a generic
/// `fn finish_s<S: Scalar>(&self, normal: S, out: &mut [S])`).
macro_rules! generic_apply {
    () => {
        #[inline]
        fn apply(&self, cx: &$crate::Context<'_>, w: &mut $crate::Wrenches<'_>, out: &mut [f64]) {
            self.apply_s(cx, w, out)
        }

        fn trace(
            &self,
            cx: &$crate::Context<'_, ferrovia_expr::Sym>,
            w: &mut $crate::Wrenches<'_, ferrovia_expr::Sym>,
            out: &mut [ferrovia_expr::Sym],
        ) -> Result<(), $crate::Untraceable> {
            self.apply_s(cx, w, out);
            Ok(())
        }
    };
    (finish) => {
        generic_apply!();

        fn finish(&self, normal: f64, out: &mut [f64]) {
            self.finish_s(normal, out)
        }

        fn trace_finish(
            &self,
            normal: ferrovia_expr::Sym,
            out: &mut [ferrovia_expr::Sym],
        ) -> Result<(), $crate::Untraceable> {
            self.finish_s(normal, out);
            Ok(())
        }
    };
}

mod air_drag;
mod axial;
mod bearing;
mod bilinear_damper;
mod brake_block;
mod coupler;
mod friction;
mod gravity;
mod hertz;
mod moving_load;
mod point_to_point;
mod rail_pad;
mod rigid_contact;
mod spring_damper;
mod unilateral;

pub mod clamp;
pub mod contact_geometry;
pub mod disc_pad;
pub mod flange;
pub mod gyro;
pub mod rail;
pub mod signal;
pub mod wheel_rail;

pub use air_drag::AirDrag;
pub use axial::{Along, Axial, AxialLaw};
pub use bearing::Bearing;
pub use bilinear_damper::BilinearDamper;
pub use brake_block::BrakeBlock;
pub use coupler::Coupler;
pub use friction::{Friction, SlidingFriction};
pub use gravity::Gravity;
pub use hertz::HertzContact;
pub use moving_load::MovingLoad;
pub use point_to_point::{PointToPoint, Tension};
pub use rail_pad::RailPad;
pub use rigid_contact::RigidContact;
pub use spring_damper::SpringDamper;
pub use unilateral::Unilateral;

use ferrovia_model::{ElementDef, JointDampingDef, Model, Regularisation};

use crate::ForceElement;
use crate::laws::sign::SignRegularisation;

/// Maps the model's regularisation onto the law library's.
pub(crate) fn sign_of(r: Regularisation) -> SignRegularisation {
    match r {
        Regularisation::Exact => SignRegularisation::Exact,
        Regularisation::Tanh { v_eps } => SignRegularisation::Tanh { v_eps },
        Regularisation::Linear { v_eps } => SignRegularisation::Linear { v_eps },
    }
}

/// An element whose parameters a law refused.
#[derive(Debug, thiserror::Error)]
#[error("element `{element}`: {source}")]
pub struct BuildError {
    pub element: String,
    #[source]
    pub source: crate::laws::ParamError,
}

/// How a compiled element kind becomes a [`ForceElement`]: each element file
/// implements it for its kind's def (`ferrovia_model::XxxDef`).
pub trait BuildElement {
    /// The element named `name`, or None for a kind that is not a body
    /// element (`joint_damping`: the tree path applies it to its coordinate).
    fn build(
        &self,
        name: String,
        model: &Model,
    ) -> Result<Option<Box<dyn ForceElement>>, crate::laws::ParamError>;
}

/// A joint-space force of tree models: the tree path of the builder applies
/// it to its coordinate (bodies never see it).
impl BuildElement for JointDampingDef {
    fn build(
        &self,
        _: String,
        _: &Model,
    ) -> Result<Option<Box<dyn ForceElement>>, crate::laws::ParamError> {
        Ok(None)
    }
}

macro_rules! build_dispatch {
    ($($V:ident $name:literal $Spec:ty, $Def:ty;)*) => {
        /// One compiled element as a force element (None: not a body element).
        fn build_one(
            def: &ElementDef,
            name: String,
            model: &Model,
        ) -> Result<Option<Box<dyn ForceElement>>, crate::laws::ParamError> {
            match def {
                $(ElementDef::$V(d) => d.build(name, model),)*
            }
        }
    };
}
ferrovia_model::for_each_element_kind!(build_dispatch);

/// Gravity first, then the model's elements in file order.
pub fn build(model: &Model) -> Result<Vec<Box<dyn ForceElement>>, BuildError> {
    let mut out: Vec<Box<dyn ForceElement>> = vec![Box::new(Gravity::new(model))];
    for e in &model.elements {
        let el = build_one(&e.def, e.name.clone(), model).map_err(|source| BuildError {
            element: e.name.clone(),
            source,
        })?;
        out.extend(el);
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod testing;

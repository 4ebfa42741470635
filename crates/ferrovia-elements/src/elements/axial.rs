//! One shell for every element whose force acts along one direction between
//! two points: a track axis (Hertz contact, unilateral stop, bilinear
//! damper, friction) or the line between the points (point-to-point). As
//! Chrono's `ChLinkTSDA` over a `ForceFunctor`, the shell measures, applies
//! and reports; the kind's [`AxialLaw`] only maps the measure onto a force.
//!
//! The measure x (m) and its rate x' (m/s):
//! - along track axis `axis`: x = offset + (u(first) - u(second))[axis],
//!   x' = (v(first) - v(second))[axis];
//! - along the line: x = L - L0 and x' = L' with d = p(first) - p(second)
//!   (current positions: nominal + displacement), L = |d|, L0 its nominal
//!   length, e = d/L (zero for coincident points); the line keeps the
//!   geometric stiffness of its rotation.
//!
//! The law's force f acts on `first` along the direction (+axis or e), -f on
//! `second`: a law that resists x returns a negative f for x > 0.

use ferrovia_expr::Scalar;
use ferrovia_model::{Model, Point};

use crate::{
    Context, ForceElement, Hinge, Piecewise, V3, Wrenches, add, apply_axial, axial, dot, konst,
    scale, sub,
};

/// The law of an axial element (Chrono's `ForceFunctor`): the force on its
/// first point from the measure, written once over [`Scalar`].
pub trait AxialLaw: std::fmt::Debug + Clone + Send + Sync + 'static {
    /// Names of the quantities [`AxialLaw::force`] reports, in order.
    const QUANTITIES: &'static [&'static str];

    /// The force on `first` along the direction (N; -f on `second`) at the
    /// measure `x` (m) and its rate `x_dot` (m/s); writes the reported
    /// quantities into `out`.
    fn force<S: Scalar>(&self, cx: &Context<'_, S>, x: S, x_dot: S, out: &mut [S]) -> S;

    /// Potential energy stored at the measure `x` (J); 0 for a law that
    /// stores none.
    fn energy(&self, _x: f64) -> f64 {
        0.0
    }

    /// The hinges of the static law when it is piecewise linear in x (see
    /// [`Piecewise`]); None for a smooth or purely dissipative law.
    fn hinges(&self) -> Option<Vec<Hinge>> {
        None
    }
}

/// The direction an axial element acts along, and what it measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Along {
    /// Track axis `axis` (0 = x, 1 = y, 2 = z); `offset` (m) is added to the
    /// relative displacement (an initial penetration).
    Axis { axis: usize, offset: f64 },
    /// The line between the points: `p1`, `p2` their nominal positions in
    /// the track frame (m), `l0` = |p1 - p2|.
    Line { p1: V3, p2: V3, l0: f64 },
}

/// An axial element: two points, a direction and a law.
#[derive(Debug, Clone)]
pub struct Axial<L> {
    name: String,
    first: Point,
    second: Point,
    along: Along,
    law: L,
}

impl<L: AxialLaw> Axial<L> {
    /// An element along track axis `axis`, its measure shifted by `offset`.
    pub fn along_axis(
        name: String,
        first: Point,
        second: Point,
        axis: usize,
        offset: f64,
        law: L,
    ) -> Self {
        Axial {
            name,
            first,
            second,
            along: Along::Axis { axis, offset },
            law,
        }
    }

    /// An element along the line between the points, at their nominal
    /// positions in `model`.
    pub fn along_line(name: String, first: Point, second: Point, model: &Model, law: L) -> Self {
        let nominal = |p: &Point| {
            p.body
                .map_or(p.offset, |b| add(model.bodies[b].cg, p.offset))
        };
        let (p1, p2) = (nominal(&first), nominal(&second));
        let d = sub(p1, p2);
        Axial {
            name,
            first,
            second,
            along: Along::Line {
                p1,
                p2,
                l0: dot(d, d).sqrt(),
            },
            law,
        }
    }

    /// Unit vector e, length L and its rate L' of the line from the nominal
    /// points `p1`, `p2`.
    fn line<S: Scalar>(&self, cx: &Context<'_, S>, p1: V3, p2: V3) -> ([S; 3], S, S) {
        let d = sub(
            add(konst(p1), cx.kin.displacement(&self.first)),
            add(konst(p2), cx.kin.displacement(&self.second)),
        );
        let l = dot(d, d).sqrt();
        // The unit vector, zero for coincident points (-l >= 0).
        let inv = S::select(-l, || S::c(0.0), || S::c(1.0) / l);
        let e = scale(d, inv);
        let ld = dot(
            e,
            sub(cx.kin.velocity(&self.first), cx.kin.velocity(&self.second)),
        );
        (e, l, ld)
    }

    fn apply_s<S: Scalar>(&self, cx: &Context<'_, S>, w: &mut Wrenches<'_, S>, out: &mut [S]) {
        match self.along {
            Along::Axis { axis, offset } => {
                let (d, dv) = axial(cx, &self.first, &self.second, axis);
                let f = self.law.force(cx, d + offset, dv, out);
                apply_axial(w, &self.first, &self.second, axis, f);
            }
            Along::Line { p1, p2, l0 } => {
                let (e, l, ld) = self.line(cx, p1, p2);
                let f = self.law.force(cx, l - l0, ld, out);
                w.force_at(&self.first, scale(e, f));
                w.force_at(&self.second, scale(e, -f));
            }
        }
    }
}

impl<L: AxialLaw> ForceElement for Axial<L> {
    fn name(&self) -> &str {
        &self.name
    }
    fn quantities(&self) -> &[&'static str] {
        L::QUANTITIES
    }
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.first.body, self.second.body]
    }
    generic_apply!();
    fn potential_energy(&self, cx: &Context<'_>) -> f64 {
        let x = match self.along {
            Along::Axis { axis, offset } => axial(cx, &self.first, &self.second, axis).0 + offset,
            Along::Line { p1, p2, l0 } => self.line(cx, p1, p2).1 - l0,
        };
        self.law.energy(x)
    }
    fn piecewise(&self) -> Option<Piecewise> {
        match self.along {
            Along::Axis { axis, offset } => Some(Piecewise {
                first: self.first,
                second: self.second,
                axis,
                offset,
                hinges: self.law.hinges()?,
            }),
            // A hinge on the length is not linear in the displacements.
            Along::Line { .. } => None,
        }
    }
}

/// The axial kinds: one line each, `Def(def, name, model) => element`, its
/// element from its compiled def (the kind's constructor, in its file).
macro_rules! axial_kinds {
    ($($Def:ident($d:ident, $name:ident, $model:pat) => $make:expr;)*) => {
        $(impl super::BuildElement for ferrovia_model::$Def {
            fn build(
                &self,
                $name: String,
                $model: &Model,
            ) -> Result<Option<Box<dyn ForceElement>>, crate::laws::ParamError> {
                let $d = self;
                Ok(Some(Box::new($make)))
            }
        })*
    };
}

axial_kinds! {
    HertzDef(d, name, _) => super::HertzContact::new(name, d)?;
    UnilateralDef(d, name, _) => super::Unilateral::new(name, d)?;
    BilinearDamperDef(d, name, _) => super::BilinearDamper::new(name, d)?;
    FrictionDef(d, name, _) => super::Friction::new(name, d);
    PointToPointDef(d, name, model) => super::PointToPoint::new(name, d, model);
}

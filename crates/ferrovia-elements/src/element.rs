//! The one interface every force element implements, and what it sees.
//!
//! Notation (written once, used everywhere): every body b has a
//! small-displacement state in the track frame, u_b = (x, y, z, rx, ry, rz)
//! from its nominal pose, and a twist v_b = (v_cg, omega). A point P at offset
//! r_P from the centre of gravity moves by u_lin + u_rot x r_P and has velocity
//! v_cg + omega x r_P (nominal arms: linear kinematics). Elements write
//! wrenches (force at the centre of gravity, moment about it) per body; the
//! builder projects them with the body Jacobians, so elements never see
//! generalized coordinates.

use ferrovia_expr::{Expr, Scalar, Sym};
use ferrovia_model::Point;

pub type V3 = [f64; 3];

#[inline]
pub fn cross<S: Scalar>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub fn dot<S: Scalar>(a: [S; 3], b: [S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn add<S: Scalar>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn sub<S: Scalar>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn scale<S: Scalar>(a: [S; 3], s: S) -> [S; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// A constant vector in the scalar type of the evaluation.
#[inline]
pub fn konst<S: Scalar>(a: V3) -> [S; 3] {
    [S::c(a[0]), S::c(a[1]), S::c(a[2])]
}

/// Body states of one evaluation (index = body index of the model), in
/// numbers (`f64`) or, while tracing, in recorded values ([`Sym`]).
#[derive(Debug, Clone, Copy)]
pub struct Kinematics<'a, S = f64> {
    /// Displacement u_b = (x, y, z, rx, ry, rz), nbody entries.
    pub u: &'a [[S; 6]],
    /// Twist v_b = (v_cg, omega), nbody entries.
    pub v: &'a [[S; 6]],
}

impl<S: Scalar> Kinematics<'_, S> {
    /// Displacement of a point (zero on the ground).
    #[inline]
    pub fn displacement(&self, p: &Point) -> [S; 3] {
        match p.body {
            None => [S::c(0.0); 3],
            Some(b) => {
                let u = &self.u[b];
                add(
                    [u[0], u[1], u[2]],
                    cross([u[3], u[4], u[5]], konst(p.offset)),
                )
            }
        }
    }

    /// Velocity of a point (zero on the ground).
    #[inline]
    pub fn velocity(&self, p: &Point) -> [S; 3] {
        match p.body {
            None => [S::c(0.0); 3],
            Some(b) => {
                let v = &self.v[b];
                add(
                    [v[0], v[1], v[2]],
                    cross([v[3], v[4], v[5]], konst(p.offset)),
                )
            }
        }
    }

    /// Angular velocity of a body.
    #[inline]
    pub fn omega(&self, b: Option<usize>) -> [S; 3] {
        b.map_or([S::c(0.0); 3], |b| {
            [self.v[b][3], self.v[b][4], self.v[b][5]]
        })
    }

    /// Velocity of a body's centre of gravity.
    #[inline]
    pub fn cg_velocity(&self, b: Option<usize>) -> [S; 3] {
        b.map_or([S::c(0.0); 3], |b| {
            [self.v[b][0], self.v[b][1], self.v[b][2]]
        })
    }
}

/// Per-body wrench accumulator: (force, moment about the centre of gravity).
pub struct Wrenches<'a, S = f64> {
    pub w: &'a mut [[S; 6]],
}

impl<S: Scalar> Wrenches<'_, S> {
    /// Applies force `f` at point `p` (nothing happens on the ground).
    #[inline]
    pub fn force_at(&mut self, p: &Point, f: [S; 3]) {
        if let Some(b) = p.body {
            let m = cross(konst(p.offset), f);
            let w = &mut self.w[b];
            w[0] += f[0];
            w[1] += f[1];
            w[2] += f[2];
            w[3] += m[0];
            w[4] += m[1];
            w[5] += m[2];
        }
    }

    /// Applies a pure moment to a body.
    #[inline]
    pub fn torque(&mut self, b: Option<usize>, m: [S; 3]) {
        if let Some(b) = b {
            let w = &mut self.w[b];
            w[3] += m[0];
            w[4] += m[1];
            w[5] += m[2];
        }
    }
}

/// Everything an element may read during one evaluation.
#[derive(Clone, Copy)]
pub struct Context<'a, S = f64> {
    pub t: S,
    pub kin: Kinematics<'a, S>,
    pub functions: &'a crate::functions::Functions,
    /// The builder's evaluated time signals: an element bound by
    /// [`ForceElement::bind_signals`] reads its [`ForceElement::signals`]
    /// here; empty (`&[]`) for elements used on their own.
    pub signals: &'a [S],
}

/// An element kind that cannot be recorded for code generation yet.
#[derive(Debug, Clone, thiserror::Error)]
#[error("element `{element}` ({kind}) cannot be traced for code generation yet")]
pub struct Untraceable {
    pub element: String,
    pub kind: &'static str,
}

/// An element whose forces are proportional to a constraint reaction: the
/// normal force N of a rigid contact, recovered from the Newton equation of
/// the `support` body along `normal` (N > 0 pushes the wheel along `normal`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    pub support: usize,
    pub normal: V3,
}

/// One term 0.5 k max(0, d - c)^2 of a [`Piecewise`] energy (plus the mirror
/// term 0.5 k max(0, -d - c)^2 when `two_sided`), k in N/m, c in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hinge {
    pub k: f64,
    pub c: f64,
    pub two_sided: bool,
}

/// The static law of an element whose force is piecewise linear in one
/// relative displacement d = `offset` + (u(first) - u(second))[axis]: its
/// energy is the sum of the `hinges` and its force on `first` is -dE/dd
/// along `axis` (+dE/dd on `second`). Static equilibrium uses this to solve a
/// convex QP with the exact kinks instead of Newton on a non-smooth F
/// (`ferrovia_eom::equilibrium`). The energy is convex when every k >= 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    pub first: Point,
    pub second: Point,
    pub axis: usize,
    pub offset: f64,
    pub hinges: Vec<Hinge>,
}

impl Piecewise {
    /// The relative displacement d at the body states `kin`.
    pub fn measure(&self, kin: &Kinematics<'_>) -> f64 {
        self.offset + kin.displacement(&self.first)[self.axis]
            - kin.displacement(&self.second)[self.axis]
    }

    /// dE/dd at d (N): the force that pushes d back.
    pub fn force(&self, d: f64) -> f64 {
        self.hinges
            .iter()
            .map(|h| {
                let up = h.k * (d - h.c).max(0.0);
                let down = if h.two_sided {
                    h.k * (-d - h.c).max(0.0)
                } else {
                    0.0
                };
                up - down
            })
            .sum()
    }
}

/// A force element: one law, its sign convention and units in its doc comment.
pub trait ForceElement: Send + Sync + std::fmt::Debug {
    /// The element's name: the key of its outputs.
    fn name(&self) -> &str;

    /// Names of the quantities `apply` reports, in order.
    fn quantities(&self) -> &[&'static str];

    /// Bodies the element may load (None = ground), for the sparsity pattern.
    fn bodies(&self) -> Vec<Option<usize>>;

    /// False if the wrench on each of its bodies depends only on that body's
    /// own state (gravity): then it couples no coordinates in sparsity patterns.
    fn couples_bodies(&self) -> bool {
        true
    }

    /// Adds the element's wrenches and writes its reported quantities.
    /// For a reaction element (see [`ForceElement::reaction`]) the wrenches are
    /// those per unit normal reaction; [`ForceElement::finish`] completes `out`.
    fn apply(&self, cx: &Context<'_>, w: &mut Wrenches<'_>, out: &mut [f64]);

    /// [`ForceElement::apply`] over recorded values, inside
    /// `ferrovia_expr::trace` (code generation). Elements implement both
    /// with one generic body; the default refuses.
    fn trace(
        &self,
        _cx: &Context<'_, Sym>,
        _w: &mut Wrenches<'_, Sym>,
        _out: &mut [Sym],
    ) -> Result<(), Untraceable> {
        Err(Untraceable {
            element: self.name().to_string(),
            kind: std::any::type_name::<Self>(),
        })
    }

    /// [`ForceElement::finish`] over recorded values. The default is right
    /// for elements without a reaction and refuses for the others.
    fn trace_finish(&self, _normal: Sym, _out: &mut [Sym]) -> Result<(), Untraceable> {
        match self.reaction() {
            None => Ok(()),
            Some(_) => Err(Untraceable {
                element: self.name().to_string(),
                kind: std::any::type_name::<Self>(),
            }),
        }
    }

    /// Expressions of t alone (slot 0 is t) the element needs at every
    /// evaluation, such as a brake force command F_t(t). A builder may
    /// evaluate them once per evaluation for all elements, sharing equal
    /// ones (the four blocks of a wagon share one command), and bind where
    /// their values are with [`ForceElement::bind_signals`]. An unbound
    /// element evaluates them itself.
    fn signals(&self) -> Vec<Expr> {
        Vec::new()
    }

    /// From now on, signal k of [`ForceElement::signals`] is read from
    /// `Context::signals[at[k]]`.
    fn bind_signals(&mut self, _at: &[usize]) {}

    /// Why the element cannot be evaluated at `cx`, when it knows (a
    /// wheelset outside its contact table): asked only after an evaluation
    /// gave a non-finite F, to name the cause. Never on the hot path.
    fn diagnose(&self, _cx: &Context<'_>) -> Option<String> {
        None
    }

    /// Potential energy stored in the element (J), for energy balances.
    fn potential_energy(&self, _cx: &Context<'_>) -> f64 {
        0.0
    }

    /// Some(..) if the forces scale with a constraint reaction.
    fn reaction(&self) -> Option<Reaction> {
        None
    }

    /// Completes the reported quantities once the reaction `normal` is known.
    fn finish(&self, _normal: f64, _out: &mut [f64]) {}

    /// Quantities a run records beside those of `apply` (a brake block's
    /// command F_t, a rigid contact's slip), computed by
    /// [`ForceElement::derive`] at output states only: off the hot path,
    /// never traced. A run selects what to summarise by these names and
    /// those of [`ForceElement::quantities`], never by element kind.
    fn derived_quantities(&self) -> &[&'static str] {
        &[]
    }

    /// Values of [`ForceElement::derived_quantities`] at the evaluation
    /// `cx` (the builder's last: kinematics and signals of one state).
    fn derive(&self, _cx: &Context<'_>, _out: &mut [f64]) {}

    /// Some(..) if the static force (at zero velocities) is piecewise linear
    /// with kinks (a stop that only pushes, a coupler's slack); None for a
    /// smooth law. Damping does not enter: it vanishes at rest.
    fn piecewise(&self) -> Option<Piecewise> {
        None
    }
}

/// Relative displacement and velocity u(first) - u(second) along track axis `axis`.
#[inline]
pub fn axial<S: Scalar>(cx: &Context<'_, S>, first: &Point, second: &Point, axis: usize) -> (S, S) {
    let d = cx.kin.displacement(first)[axis] - cx.kin.displacement(second)[axis];
    let dv = cx.kin.velocity(first)[axis] - cx.kin.velocity(second)[axis];
    (d, dv)
}

/// Applies `f` along `axis` on `first` and -f on `second`.
#[inline]
pub fn apply_axial<S: Scalar>(
    w: &mut Wrenches<'_, S>,
    first: &Point,
    second: &Point,
    axis: usize,
    f: S,
) {
    let mut v = [S::c(0.0); 3];
    v[axis] = f;
    w.force_at(first, v);
    w.force_at(second, [-v[0], -v[1], -v[2]]);
}

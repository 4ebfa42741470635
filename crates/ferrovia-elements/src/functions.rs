//! Named functions of a model, evaluated by id: profiles used in kinematic
//! maps (with derivatives) and friction laws used by elements.

use std::sync::Arc;

use ferrovia_expr::{Expr, Scalar, Sym};
use ferrovia_model::{FunctionKind, Model, SpectrumChoice, TrackComponent, Unevenness};
use ferrovia_track::{
    ChineseComponent, ChineseHsrSpectrum, FraComponent, FraSpectrum, GermanComponent, GermanLevel,
    GermanSpectrum, HarmonicProfile, HarmonicSuperposition, MeasuredProfile, Profile, Spectrum,
    Taper, Tapered, WavelengthBand,
};

use crate::laws::friction::{CurtiusKniffler, KarwatzkiP10, stribeck};
use crate::laws::sign::SignRegularisation;
use crate::laws::table::{Table1D, Table2D};

#[derive(Debug, Clone)]
enum Function {
    Harmonic {
        amplitude: f64,
        k: f64,
        phase: f64,
    },
    Expression(Box<[Expr; 3]>),
    Table1d(Table1D),
    Table2d(Table2D),
    Karwatzki(KarwatzkiP10),
    CurtiusKniffler(CurtiusKniffler),
    Coulomb(f64),
    Stribeck {
        mu_s: f64,
        mu_k: f64,
        alpha: f64,
    },
    /// zeta(s) with derivatives in O(1): sampled realisations, measured profiles.
    Profile {
        profile: SharedProfile,
        scale: f64,
    },
}

/// A profile shared between clones of a system.
#[derive(Clone)]
struct SharedProfile(Arc<dyn Profile>);

impl SharedProfile {
    #[inline]
    fn eval(&self, s: f64) -> [f64; 3] {
        self.0.eval(s)
    }
}

impl std::fmt::Debug for SharedProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Profile")
    }
}

fn spectrum(
    choice: SpectrumChoice,
    half_gauge: f64,
) -> Result<Box<dyn Spectrum>, ferrovia_track::TrackError> {
    Ok(match choice {
        SpectrumChoice::German { high, component } => {
            let level = if high {
                GermanLevel::High
            } else {
                GermanLevel::Low
            };
            let c = match component {
                TrackComponent::Vertical => GermanComponent::Vertical,
                TrackComponent::Alignment => GermanComponent::Alignment,
                TrackComponent::CrossLevel => GermanComponent::CrossLevel {
                    half_distance: half_gauge,
                },
                TrackComponent::Gauge => GermanComponent::Gauge,
            };
            Box::new(GermanSpectrum::new(level, c)?)
        }
        SpectrumChoice::Fra { class, component } => {
            let c = match component {
                TrackComponent::Vertical => FraComponent::Vertical,
                TrackComponent::Alignment => FraComponent::Alignment,
                TrackComponent::CrossLevel => FraComponent::CrossLevel,
                TrackComponent::Gauge => FraComponent::Gauge,
            };
            Box::new(FraSpectrum::new(class, c)?)
        }
        SpectrumChoice::Chinese { component } => {
            let c = match component {
                TrackComponent::Vertical => ChineseComponent::Vertical,
                TrackComponent::Alignment => ChineseComponent::Alignment,
                TrackComponent::CrossLevel => ChineseComponent::CrossLevel,
                TrackComponent::Gauge => ChineseComponent::Gauge,
            };
            Box::new(ChineseHsrSpectrum::new(c))
        }
    })
}

/// Builds the O(1) sampled profile of a realisation.
pub fn realise(u: &Unevenness) -> Result<Arc<dyn Profile>, ferrovia_track::TrackError> {
    Ok(Arc::new(superposition(u)?.sample(u.from, u.to)?))
}

/// The harmonics of a realisation (validates every parameter; cheap next
/// to sampling them along the track).
fn superposition(u: &Unevenness) -> Result<HarmonicSuperposition, ferrovia_track::TrackError> {
    let spec = spectrum(u.spectrum, u.half_gauge)?;
    let band = WavelengthBand::new(u.lambda_min, u.lambda_max)?;
    HarmonicSuperposition::new(spec.as_ref(), band, u.bands, u.seed)
}

/// An expression function of s with its two derivatives, as a profile (for a taper).
struct ExpressionProfile(Box<[Expr; 3]>);

impl Profile for ExpressionProfile {
    fn eval(&self, s: f64) -> [f64; 3] {
        let e = |k: usize| self.0[k].eval(&[s], &|_, _, _| f64::NAN);
        [e(0), e(1), e(2)]
    }
}

/// A profile function faded in by `taper:` (see `FunctionKind::Tapered`): an
/// opaque profile of w(s) zeta(s). A realisation samples its taper exactly on
/// top of its interpolant; an even realisation (`scale: 0`) stays zero.
fn tapered(length: f64, kind: &FunctionKind) -> Result<Function, String> {
    let taper = Taper::new(length).map_err(|e| e.to_string())?;
    let shared = |p: Arc<dyn Profile>, scale: f64| Function::Profile {
        profile: SharedProfile(p),
        scale,
    };
    Ok(match kind {
        FunctionKind::Unevenness(u) if u.scale == 0.0 => {
            superposition(u).map_err(|e| e.to_string())?;
            Function::Harmonic {
                amplitude: 0.0,
                k: 0.0,
                phase: 0.0,
            }
        }
        FunctionKind::Unevenness(u) => {
            let sampled = superposition(u)
                .and_then(|h| h.with_taper(length))
                .and_then(|h| h.sample(u.from, u.to))
                .map_err(|e| e.to_string())?;
            shared(Arc::new(sampled), u.scale)
        }
        FunctionKind::Harmonic {
            amplitude,
            wavelength,
            phase,
        } => {
            let h =
                HarmonicProfile::new(*amplitude, *wavelength, *phase).map_err(|e| e.to_string())?;
            shared(Arc::new(Tapered::new(h, taper)), 1.0)
        }
        FunctionKind::Expression { expr } => shared(
            Arc::new(Tapered::new(
                ExpressionProfile(Box::new(expr.clone())),
                taper,
            )),
            1.0,
        ),
        FunctionKind::Measured { path, scale } => {
            let m = MeasuredProfile::from_path(path).map_err(|e| e.to_string())?;
            shared(Arc::new(Tapered::new(m, taper)), *scale)
        }
        other => {
            return Err(format!(
                "a `{}` function cannot be tapered",
                other.kind_name()
            ));
        }
    })
}

/// The reserved derivative order of a friction call: `call(id,
/// FRICTION_ORDER, [state, speed])` is [`Functions::friction`]`(id, state,
/// speed)`. A trace records a table law as this opaque two-argument call, so
/// that generated code calls back into [`Functions`]. (Always two
/// arguments: one-argument calls are grouped by order 0..=n in a tape.)
pub const FRICTION_ORDER: u8 = u8::MAX;

/// zeta, zeta', zeta'' of `amplitude cos(k s + phase)`: one `sin_cos`.
#[inline]
fn harmonic<S: Scalar>(amplitude: f64, k: f64, phase: f64, s: S) -> [S; 3] {
    let (sin, cos) = (s * k + phase).sin_cos();
    [
        cos * amplitude,
        sin * (-amplitude * k),
        cos * (-amplitude * k * k),
    ]
}

/// The functions of a model, indexed as in `Model::functions`.
#[derive(Debug, Clone, Default)]
pub struct Functions {
    fns: Vec<Function>,
}

#[derive(Debug, thiserror::Error)]
#[error("function `{name}`: {message}")]
pub struct FunctionError {
    pub name: String,
    pub message: String,
}

impl Functions {
    pub fn from_model(model: &Model) -> Result<Functions, FunctionError> {
        let mut fns = Vec::with_capacity(model.functions.len());
        for f in &model.functions {
            let err = |m: String| FunctionError {
                name: f.name.clone(),
                message: m,
            };
            fns.push(match &f.kind {
                FunctionKind::Harmonic {
                    amplitude,
                    wavelength,
                    phase,
                } => Function::Harmonic {
                    amplitude: *amplitude,
                    k: 2.0 * std::f64::consts::PI / wavelength,
                    phase: *phase,
                },
                FunctionKind::Expression { expr } => Function::Expression(Box::new(expr.clone())),
                FunctionKind::Table1d { x, y } => Function::Table1d(
                    Table1D::linear(x.clone(), y.clone()).map_err(|e| err(e.to_string()))?,
                ),
                FunctionKind::Table2d { x, y, values } => Function::Table2d(
                    Table2D::from_rows(x.clone(), y.clone(), values)
                        .map_err(|e| err(e.to_string()))?,
                ),
                FunctionKind::Karwatzki => Function::Karwatzki(
                    KarwatzkiP10::new(SignRegularisation::Exact).map_err(|e| err(e.to_string()))?,
                ),
                FunctionKind::CurtiusKniffler => Function::CurtiusKniffler(CurtiusKniffler),
                FunctionKind::Coulomb { mu } => Function::Coulomb(*mu),
                FunctionKind::Stribeck { mu_s, mu_k, alpha } => Function::Stribeck {
                    mu_s: *mu_s,
                    mu_k: *mu_k,
                    alpha: *alpha,
                },
                // An even track (`scale: 0`, e.g. `unevenness_scale = 0`): the
                // realisation is checked but not sampled, since sampling
                // thousands of harmonics along the whole track would be most of
                // a short run's time for a profile that is identically zero.
                FunctionKind::Unevenness(u) if u.scale == 0.0 => {
                    superposition(u).map_err(|e| err(e.to_string()))?;
                    Function::Harmonic {
                        amplitude: 0.0,
                        k: 0.0,
                        phase: 0.0,
                    }
                }
                FunctionKind::Unevenness(u) => Function::Profile {
                    profile: SharedProfile(realise(u).map_err(|e| err(e.to_string()))?),
                    scale: u.scale,
                },
                FunctionKind::Measured { path, scale } => Function::Profile {
                    profile: SharedProfile(Arc::new(
                        MeasuredProfile::from_path(path).map_err(|e| err(e.to_string()))?,
                    )),
                    scale: *scale,
                },
                FunctionKind::Tapered { length, profile } => {
                    tapered(*length, profile).map_err(err)?
                }
            });
        }
        Ok(Functions { fns })
    }

    /// The `order`-th derivative of function `id` at `args` (profiles), or its
    /// value (order 0) for any function; [`FRICTION_ORDER`] is
    /// [`Functions::friction`]. Unknown ids evaluate to NaN.
    pub fn call(&self, id: usize, order: u8, args: &[f64]) -> f64 {
        self.call_s(id, order, args)
    }

    /// [`Functions::call`] over any [`Scalar`]: closed forms are recorded as
    /// formulas, sampled profiles and tables as opaque calls back into
    /// [`Functions::call`].
    fn call_s<S: Scalar>(&self, id: usize, order: u8, args: &[S]) -> S {
        let a = args.first().copied().unwrap_or(S::c(0.0));
        let b = args.get(1).copied().unwrap_or(S::c(0.0));
        if order == FRICTION_ORDER {
            return self.friction(id, a, b);
        }
        match self.fns.get(id) {
            Some(Function::Harmonic {
                amplitude,
                k,
                phase,
            }) => match order {
                0..=2 => harmonic(*amplitude, *k, *phase, a)[order as usize],
                _ => S::c(f64::NAN),
            },
            Some(Function::Profile { profile, scale }) => match order {
                0..=2 => S::user(id, order, &[a], |x| {
                    scale * profile.eval(x[0])[order as usize]
                }),
                _ => S::c(f64::NAN),
            },
            Some(Function::Expression(e)) => match e.get(order as usize) {
                Some(expr) => S::expr(expr, &[a]),
                None => S::c(f64::NAN),
            },
            // A table called as a plain function: recorded as that call (no
            // |speed| of the friction order), served numerically below.
            Some(f @ (Function::Table1d(_) | Function::Table2d(_))) if order == 0 => {
                S::user(id, 0, args, |x| {
                    let (state, speed) = if x.len() > 1 {
                        (x[0], x[1])
                    } else {
                        (0.0, x[0])
                    };
                    self.friction_magnitude(id, f, state, speed)
                })
            }
            Some(f) if order == 0 => {
                let (state, speed) = if args.len() > 1 {
                    (a, b)
                } else {
                    (S::c(0.0), a)
                };
                self.friction_magnitude(id, f, state, speed)
            }
            _ => S::c(f64::NAN),
        }
    }

    /// Friction coefficient magnitude of law `id` at (state, |v|): the first
    /// argument is the law's second variable (block force, travelling speed),
    /// ignored by one-variable laws. Closed-form laws are generic (traced as
    /// formulas); tables and profiles are opaque calls with order
    /// [`FRICTION_ORDER`].
    #[inline]
    pub fn friction<S: Scalar>(&self, id: usize, state: S, speed: S) -> S {
        match self.fns.get(id) {
            Some(f) => self.friction_magnitude(id, f, state, speed.abs()),
            None => S::c(f64::NAN),
        }
    }

    /// Signed friction coefficient of law `id`, the magnitude
    /// `friction(id, state, speed)` times `sign.sign(speed)`; a law that is
    /// odd and smooth in the speed (Curtius-Kniffler) with the exact sign is
    /// evaluated at the signed speed instead: the same values, and the
    /// linearisation sees its slope at zero speed, not the zero slope of
    /// |v| and sign(v).
    #[inline]
    pub fn friction_signed<S: Scalar>(
        &self,
        id: usize,
        state: S,
        speed: S,
        sign: SignRegularisation,
    ) -> S {
        match (self.fns.get(id), sign) {
            (Some(Function::CurtiusKniffler(l)), SignRegularisation::Exact) => {
                l.eval(state.abs(), speed)
            }
            _ => self.friction(id, state, speed) * sign.sign(speed),
        }
    }

    #[inline]
    fn friction_magnitude<S: Scalar>(&self, id: usize, f: &Function, state: S, speed: S) -> S {
        // Tables and profiles: the same opaque call for every argument order.
        let opaque = |eval: &dyn Fn(f64, f64) -> f64| {
            S::user(id, FRICTION_ORDER, &[state, speed], |x| eval(x[0], x[1]))
        };
        match f {
            Function::Karwatzki(l) => l.mu(state, speed),
            Function::CurtiusKniffler(l) => l.eval(state.abs(), speed.abs()),
            Function::Coulomb(mu) => S::c(*mu),
            Function::Stribeck { mu_s, mu_k, alpha } => stribeck(*mu_s, *mu_k, *alpha, speed),
            Function::Table1d(t) => opaque(&|_, v| t.eval(v)),
            Function::Table2d(t) => opaque(&|x, v| t.eval(x, v)),
            Function::Harmonic { .. } | Function::Expression(_) | Function::Profile { .. } => {
                opaque(&|_, v| self.call_profile(f, v))
            }
        }
    }

    fn call_profile(&self, f: &Function, s: f64) -> f64 {
        match f {
            Function::Harmonic {
                amplitude,
                k,
                phase,
            } => harmonic(*amplitude, *k, *phase, s)[0],
            Function::Expression(e) => e[0].eval(&[s], &|_, _, _| f64::NAN),
            Function::Profile { profile, scale } => scale * profile.eval(s)[0],
            _ => f64::NAN,
        }
    }
}

/// Lets a [`ferrovia_expr::Tape`] evaluate a profile and its derivatives at
/// one argument in one call: one `sin_cos` for a harmonic, one sample
/// lookup for a realised or measured profile.
impl ferrovia_expr::UserFunctions for Functions {
    #[inline]
    fn call(&self, id: usize, order: u8, args: &[f64]) -> f64 {
        Functions::call(self, id, order, args)
    }

    fn call_orders(&self, id: usize, arg: f64, out: &mut [f64]) {
        match self.fns.get(id) {
            Some(Function::Harmonic {
                amplitude,
                k,
                phase,
            }) => {
                let d = harmonic(*amplitude, *k, *phase, arg);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = d.get(i).copied().unwrap_or(f64::NAN);
                }
            }
            Some(Function::Profile { profile, scale }) => {
                let d = profile.eval(arg);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = d.get(i).map_or(f64::NAN, |v| scale * v);
                }
            }
            _ => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = Functions::call(self, id, i as u8, &[arg]);
                }
            }
        }
    }
}

/// The kinematics tape over recorded values: a harmonic profile as its
/// formula (one `sin_cos` for zeta, zeta', zeta''), expression functions
/// inlined, sampled and measured profiles and tables as opaque calls that
/// generated code makes through [`Functions::call`].
impl ferrovia_expr::UserCalls<Sym> for Functions {
    fn call(&self, id: usize, order: u8, args: &[Sym]) -> Sym {
        self.call_s(id, order, args)
    }

    fn call_orders(&self, id: usize, arg: Sym, out: &mut [Sym]) {
        let formula = match self.fns.get(id) {
            Some(Function::Harmonic {
                amplitude,
                k,
                phase,
            }) => Some(harmonic(*amplitude, *k, *phase, arg)),
            _ => None,
        };
        for (i, o) in out.iter_mut().enumerate() {
            *o = match (&formula, i) {
                (Some(d), 0..=2) => d[i],
                _ => self.call_s(id, i as u8, &[arg]),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::{functions, opaque_calls};
    use ferrovia_expr::{UserCalls, UserFunctions, trace};
    use ferrovia_model::{SpectrumChoice, TrackComponent};

    fn compile(src: &str) -> Expr {
        let ast = ferrovia_expr::parse(src).expect("parses");
        Expr::compile(
            &ast,
            &|n: &str| (n == "s").then_some(ferrovia_expr::Symbol::Var(0)),
            &|_: &str| None,
        )
        .expect("compiles")
    }

    /// `taper:` on a harmonic, an expression and a realisation: w(s) zeta(s)
    /// with w = (1 - cos(pi s/L))/2 on [0, L] (ferrovia-track's `Taper`,
    /// itself checked in closed form), against the untapered functions and
    /// the realisation's direct sum.
    #[test]
    fn tapered_profiles_fade_in() {
        let l = 20.0;
        let u = ferrovia_model::Unevenness {
            spectrum: SpectrumChoice::German {
                high: false,
                component: TrackComponent::Vertical,
            },
            lambda_min: 2.0,
            lambda_max: 50.0,
            bands: 16,
            seed: 3,
            scale: 1.5,
            from: -5.0,
            to: 60.0,
            half_gauge: 0.75,
        };
        let harmonic = FunctionKind::Harmonic {
            amplitude: 2e-3,
            wavelength: 25.0,
            phase: 0.4,
        };
        let expression = FunctionKind::Expression {
            expr: [compile("1e-3*s^2"), compile("2e-3*s"), compile("2e-3")],
        };
        let taper = |k: &FunctionKind| FunctionKind::Tapered {
            length: l,
            profile: Box::new(k.clone()),
        };
        let f = functions(vec![
            ("h", taper(&harmonic)),
            ("e", taper(&expression)),
            ("u", taper(&FunctionKind::Unevenness(u))),
            ("h0", harmonic.clone()),
            ("e0", expression.clone()),
        ]);
        let w = Taper::new(l).unwrap();
        let direct = superposition(&u).unwrap().with_taper(l).unwrap();
        for s in [-2.0, 0.0, 3.1, 10.0, 19.5, 20.0, 41.3] {
            let plain = |id: usize| [0, 1, 2].map(|k| f.call(id, k, &[s]));
            let expected = [
                w.apply(s, plain(3)),
                w.apply(s, plain(4)),
                direct.eval_direct(s),
            ];
            for (id, e) in expected.iter().enumerate() {
                for (k, ek) in e.iter().enumerate() {
                    let scale = if id == 2 { 1.5 } else { 1.0 };
                    let got = f.call(id, k as u8, &[s]);
                    let tol = if id == 2 {
                        1e-5 * (ek.abs() + 1e-3)
                    } else {
                        1e-15
                    };
                    assert!(
                        (got - scale * ek).abs() <= tol,
                        "{id} order {k} at s = {s}: {got} vs {}",
                        scale * ek
                    );
                }
            }
            if s < 0.0 {
                assert_eq!([0, 1, 2].map(|k| f.call(0, k, &[s])), [0.0; 3]);
            }
        }
    }

    fn profiles() -> Functions {
        functions(vec![
            (
                "harmonic",
                FunctionKind::Harmonic {
                    amplitude: 2e-3,
                    wavelength: 25.0,
                    phase: 0.4,
                },
            ),
            (
                "expression",
                FunctionKind::Expression {
                    expr: [compile("1e-3*s^2"), compile("2e-3*s"), compile("2e-3")],
                },
            ),
            (
                "unevenness",
                FunctionKind::Unevenness(ferrovia_model::Unevenness {
                    spectrum: SpectrumChoice::German {
                        high: false,
                        component: TrackComponent::Vertical,
                    },
                    lambda_min: 2.0,
                    lambda_max: 50.0,
                    bands: 16,
                    seed: 3,
                    scale: 1.0,
                    from: 0.0,
                    to: 200.0,
                    half_gauge: 0.75,
                }),
            ),
        ])
    }

    /// Traced zeta, zeta', zeta'' (`call_orders` and `call`), evaluated as a
    /// tape, are the numeric ones; the harmonic and the expression are
    /// formulas, the sampled profile an opaque call.
    #[test]
    fn traced_profiles_are_the_numeric_profiles() {
        let f = profiles();
        for id in 0..3 {
            let (roots, graph) = trace(|| {
                let s = Sym::var(0);
                let mut d = [Sym::c(0.0); 3];
                UserCalls::<Sym>::call_orders(&f, id, s, &mut d);
                let each: Vec<Sym> = (0..3)
                    .map(|k| UserCalls::<Sym>::call(&f, id, k, &[s]))
                    .collect();
                [d.to_vec(), each].concat()
            });
            let opaque = opaque_calls(&graph, &roots);
            assert_eq!(!opaque.is_empty(), id == 2, "function {id}: {opaque:?}");
            assert!(
                opaque
                    .iter()
                    .all(|&(i, order, arity)| i == 2 && order <= 2 && arity == 1)
            );
            let tape = graph.tape(&roots);
            let mut buf = tape.buffer::<f64>();
            for s in [0.0, 3.7, 41.25, 150.0] {
                tape.eval(&[s], &f, &mut buf);
                let mut d = [0.0; 3];
                UserFunctions::call_orders(&f, id, s, &mut d);
                for (k, &dk) in d.iter().enumerate() {
                    let numeric = f.call(id, k as u8, &[s]);
                    assert_eq!(dk, numeric, "function {id} order {k} at {s}");
                    for r in [k, 3 + k] {
                        let traced = buf[tape.root(r)];
                        assert!(
                            (traced - numeric).abs() <= 1e-13 * numeric.abs(),
                            "function {id} order {k} at {s}: {traced} != {numeric}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_friction_order_serves_friction() {
        let f = functions(vec![
            ("karwatzki", FunctionKind::Karwatzki),
            (
                "grid",
                FunctionKind::Table2d {
                    x: vec![0.0, 1e5],
                    y: vec![0.0, 10.0],
                    values: vec![vec![0.4, 0.3], vec![0.3, 0.2]],
                },
            ),
        ]);
        for id in 0..2 {
            for (state, speed) in [(4e4, -3.0), (2e4, 5.5), (0.0, 0.0)] {
                assert_eq!(
                    f.call(id, FRICTION_ORDER, &[state, speed]),
                    f.friction(id, state, speed)
                );
            }
        }
        let k = KarwatzkiP10::default();
        assert_eq!(f.friction(0, 4e4, -3.0), k.mu(4e4, 3.0));
        assert!(f.call(7, FRICTION_ORDER, &[1.0, 1.0]).is_nan());
    }
}

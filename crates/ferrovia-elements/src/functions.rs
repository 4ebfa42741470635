//! Named functions of a model, evaluated by id: profiles used in kinematic
//! maps (with derivatives) and friction laws used by elements.

use std::sync::Arc;

use ferrovia_expr::Expr;
use ferrovia_model::{FunctionKind, Model, SpectrumChoice, TrackComponent, Unevenness};
use ferrovia_track::{
    ChineseComponent, ChineseHsrSpectrum, FraComponent, FraSpectrum, GermanComponent, GermanLevel,
    GermanSpectrum, HarmonicSuperposition, MeasuredProfile, Profile, Spectrum, WavelengthBand,
};

use crate::laws::friction::{CurtiusKniffler, KarwatzkiP10};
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
            });
        }
        Ok(Functions { fns })
    }

    /// The `order`-th derivative of function `id` at `args` (profiles), or its
    /// value (order 0) for any function. Unknown ids evaluate to NaN.
    pub fn call(&self, id: usize, order: u8, args: &[f64]) -> f64 {
        let a = args.first().copied().unwrap_or(0.0);
        let b = args.get(1).copied().unwrap_or(0.0);
        match self.fns.get(id) {
            Some(Function::Harmonic {
                amplitude,
                k,
                phase,
            }) => {
                let arg = k * a + phase;
                match order {
                    0 => amplitude * arg.cos(),
                    1 => -amplitude * k * arg.sin(),
                    2 => -amplitude * k * k * arg.cos(),
                    _ => f64::NAN,
                }
            }
            Some(Function::Profile { profile, scale }) => match order {
                0..=2 => scale * profile.eval(a)[order as usize],
                _ => f64::NAN,
            },
            Some(Function::Expression(e)) => match e.get(order as usize) {
                Some(expr) => expr.eval(&[a], &|_, _, _| f64::NAN),
                None => f64::NAN,
            },
            Some(f) if order == 0 => self.friction_magnitude(
                f,
                if args.len() > 1 { a } else { 0.0 },
                if args.len() > 1 { b } else { a },
            ),
            _ => f64::NAN,
        }
    }

    /// Friction coefficient magnitude of law `id` at (state, |v|): the first
    /// argument is the law's second variable (block force, travelling speed),
    /// ignored by one-variable laws.
    pub fn friction(&self, id: usize, state: f64, speed: f64) -> f64 {
        match self.fns.get(id) {
            Some(f) => self.friction_magnitude(f, state, speed.abs()),
            None => f64::NAN,
        }
    }

    fn friction_magnitude(&self, f: &Function, state: f64, speed: f64) -> f64 {
        match f {
            Function::Karwatzki(l) => l.mu(state, speed),
            Function::CurtiusKniffler(l) => l.eval(state.abs(), speed.abs()),
            Function::Coulomb(mu) => *mu,
            Function::Stribeck { mu_s, mu_k, alpha } => {
                mu_k + (mu_s - mu_k) * (-alpha * speed.abs()).exp()
            }
            Function::Table1d(t) => t.eval(speed),
            Function::Table2d(t) => t.eval(state, speed),
            Function::Harmonic { .. } | Function::Expression(_) | Function::Profile { .. } => {
                self.call_profile(f, speed)
            }
        }
    }

    fn call_profile(&self, f: &Function, s: f64) -> f64 {
        match f {
            Function::Harmonic {
                amplitude,
                k,
                phase,
            } => amplitude * (k * s + phase).cos(),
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
                let (sin, cos) = (k * arg + phase).sin_cos();
                let d = [
                    amplitude * cos,
                    -amplitude * k * sin,
                    -amplitude * k * k * cos,
                ];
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

/// Traced kinematics (code generation): a harmonic profile as its formula,
/// every other function as an opaque call back into [`Functions::call`].
impl ferrovia_expr::UserCalls<ferrovia_expr::Sym> for Functions {
    fn call(&self, id: usize, order: u8, args: &[ferrovia_expr::Sym]) -> ferrovia_expr::Sym {
        use ferrovia_expr::Scalar;
        ferrovia_expr::Sym::user(id, order, args, |_| f64::NAN)
    }

    fn call_orders(&self, id: usize, arg: ferrovia_expr::Sym, out: &mut [ferrovia_expr::Sym]) {
        use ferrovia_expr::{Scalar, Sym};
        match self.fns.get(id) {
            Some(Function::Harmonic {
                amplitude,
                k,
                phase,
            }) => {
                let (sin, cos) = (arg * *k + *phase).sin_cos();
                let d = [
                    cos * *amplitude,
                    sin * (-amplitude * k),
                    cos * (-amplitude * k * k),
                ];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = d.get(i).copied().unwrap_or(Sym::c(f64::NAN));
                }
            }
            _ => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = Sym::user(id, i as u8, &[arg], |_| f64::NAN);
                }
            }
        }
    }
}

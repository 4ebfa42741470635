//! Scenarios: what to simulate with a model (initial state, excitation,
//! integrator, end condition, outputs). Declared under `scenarios:` in the
//! model file; `ferrovia simulate --scenario NAME` runs one.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::spec::{FunctionSpec, Value};

/// One scenario.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Run this scenario when `simulate` is given none.
    #[serde(default)]
    pub default: bool,
    /// Functions replaced for this scenario (e.g. a random unevenness for `zeta`).
    #[serde(default)]
    pub functions: BTreeMap<String, FunctionSpec>,
    /// Parameters of the model replaced for this scenario (numbers or
    /// expressions of parameters, e.g. `F_B: 0`); parameters derived from them
    /// are evaluated again. `--set` still wins over them.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, Value>,
    #[serde(default)]
    pub initial: InitialSpec,
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// End time, s.
    pub t_end: Value,
    /// Optional early end: standstill of a coordinate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub standstill: Option<StandstillSpec>,
    /// Output sampling interval, s.
    #[serde(default = "default_output")]
    pub output_every: Value,
    /// Channels to record (CSV, summary, plots), by name or pattern with `*`
    /// (`coupler*.force`, `wagon*.x'`, `t` is always recorded); default:
    /// every channel. A long train has tens of thousands.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub record: Vec<String>,
    /// Window statistics and spectra of recorded channels, written to
    /// `summary.json` under `statistics`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statistics: Option<StatisticsSpec>,
}

impl ScenarioSpec {
    /// Name of the scenario [`ScenarioSpec::free_motion`] makes.
    pub const FREE_MOTION: &'static str = "free-motion";

    /// What `simulate` runs on a model that declares no scenarios (a
    /// converted URDF, a model under development): the zero state, no
    /// equilibrium, free motion under the model's gravity and elements until
    /// `t_end`, with dopri5 (adaptive: a model nobody tuned a step for).
    pub fn free_motion(t_end: f64) -> Self {
        ScenarioSpec {
            description: Some(
                "free motion from the zero state (the model declares no scenarios)".to_string(),
            ),
            default: true,
            functions: BTreeMap::new(),
            parameters: BTreeMap::new(),
            initial: InitialSpec {
                equilibrium: false,
                ..InitialSpec::default()
            },
            integrator: IntegratorSpec {
                kind: IntegratorKind::Dopri5,
                dt: Value::Number(1e-3),
                ..IntegratorSpec::default()
            },
            t_end: Value::Number(t_end),
            standstill: None,
            output_every: default_output(),
            record: Vec::new(),
            statistics: None,
        }
    }
}

fn default_output() -> Value {
    Value::Number(0.01)
}

/// Statistics over a time window: per channel max |x|, rms = sqrt(mean x^2)
/// (the mean included), mean, min, max; optionally amplitude spectra (one
/// Hann window over the window, mean removed, amplitude 2|X_k|/sum(w_n)) and
/// the largest amplitude within `tolerance` of given frequencies.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StatisticsSpec {
    /// [t0, t1], s: the samples with t0 <= t <= t1.
    pub window: [Value; 2],
    /// Recorded channels, by name or pattern with `*` (`contact_w*.Q`).
    #[serde(default)]
    pub channels: Vec<String>,
    /// Amplitude spectra and their lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spectra: Option<SpectraSpec>,
    /// Channels formed after the run as weighted sums of recorded channels,
    /// optionally as a sliding mean (the track-shift force of a wheelset,
    /// the primary spring plus damper); their statistics join `channels`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sums: Vec<SumSpec>,
    /// Time-series plots (with `simulate`'s plots on): one panel per channel
    /// name or pattern with `*`, its matches as curves. Default: the spectra
    /// channels. Every spectrum channel also gets a spectrum plot with its
    /// lines marked.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plots: Vec<String>,
}

/// A summed channel: sum of gains\[k\] * channels\[k\] at every sample, then,
/// with `sliding_mean`, the trailing mean over that many seconds (EN 14363's
/// track-shift force: 2 m of track, `2/V`).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SumSpec {
    /// Name of the summed channel in the summary (`track_shift_w1`).
    pub name: String,
    /// Recorded channels by exact name, at least one.
    pub channels: Vec<String>,
    /// One gain per channel (expressions of parameters, `d_p`); default 1 each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gains: Vec<Value>,
    /// Length of the trailing sliding mean, s (an expression, `2/V`), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sliding_mean: Option<Value>,
}

/// Which channels get a spectrum and which lines are read off it.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpectraSpec {
    /// Recorded channels, by name or pattern with `*`.
    pub channels: Vec<String>,
    /// Frequencies of the lines, Hz: expressions of parameters
    /// (`2*Omega0/(2*pi)`).
    #[serde(default)]
    pub lines: Vec<Value>,
    /// Half width of the band a line is looked for in, Hz (default 0.5).
    #[serde(default = "default_tolerance")]
    pub tolerance: Value,
}

fn default_tolerance() -> Value {
    Value::Number(0.5)
}

/// A `statistics:` block with every value evaluated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Statistics {
    /// (t0, t1), s.
    pub window: (f64, f64),
    /// Channel patterns for the window statistics.
    pub channels: Vec<String>,
    /// Channel patterns for the spectra.
    pub spectra: Vec<String>,
    /// Line frequencies, Hz.
    pub lines: Vec<f64>,
    /// Half width of a line's band, Hz.
    pub tolerance: f64,
    /// Summed channels, evaluated.
    pub sums: Vec<Sum>,
}

/// A [`SumSpec`] with its gains and sliding-mean length evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct Sum {
    pub name: String,
    pub channels: Vec<String>,
    /// One per channel.
    pub gains: Vec<f64>,
    /// Trailing-mean length, s.
    pub sliding_mean: Option<f64>,
}

/// The state at t = 0.
#[derive(Debug, Clone, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Start from the static equilibrium under gravity and preloads (default true).
    #[serde(default = "yes")]
    pub equilibrium: bool,
    /// Initial coordinates by name (expressions of parameters); others 0 or
    /// from equilibrium. A name with `*` sets every coordinate it matches
    /// (`wagon*.x`).
    #[serde(default)]
    pub q: BTreeMap<String, Value>,
    /// Initial velocities by name or pattern with `*` (`wagon*.phik1`); others 0.
    #[serde(default)]
    pub qd: BTreeMap<String, Value>,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    #[default]
    Rk4,
    Dopri5,
    Zhai,
    Implicit,
    // ROS2 on M q'' = F with sparse coloured Jacobians and a sparse LU
    // analysed once, for large stiff models (a plain comment keeps the
    // schema a flat enum).
    ImplicitSparse,
}

#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    #[serde(default)]
    pub kind: IntegratorKind,
    /// Step (fixed-step methods) or initial step (dopri5), s.
    #[serde(default = "default_dt")]
    pub dt: Value,
    /// Relative and absolute tolerances of dopri5.
    #[serde(default = "default_rtol")]
    pub rtol: Value,
    #[serde(default = "default_atol")]
    pub atol: Value,
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        IntegratorSpec {
            kind: IntegratorKind::Rk4,
            dt: default_dt(),
            rtol: default_rtol(),
            atol: default_atol(),
        }
    }
}

fn default_dt() -> Value {
    Value::Number(5e-4)
}
fn default_rtol() -> Value {
    Value::Number(1e-6)
}
fn default_atol() -> Value {
    Value::Number(1e-8)
}

/// Stop when |coordinate'| falls below `speed` (after it was above).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StandstillSpec {
    pub coordinate: String,
    /// m/s (or rad/s).
    pub speed: Value,
}

/// A scenario with every value evaluated and every name resolved.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    pub description: Option<String>,
    pub equilibrium: bool,
    /// (coordinate index, value) set at t = 0.
    pub q0: Vec<(usize, f64)>,
    pub qd0: Vec<(usize, f64)>,
    pub integrator: IntegratorKind,
    pub dt: f64,
    pub rtol: f64,
    pub atol: f64,
    pub t_end: f64,
    /// (coordinate index, speed): stop when |q_i'| < speed after it was above.
    pub standstill: Option<(usize, f64)>,
    pub output_every: f64,
    /// Channel patterns to record (`*` = any text); empty: all.
    pub record: Vec<String>,
    /// Window statistics and spectra to write to the summary.
    pub statistics: Option<Statistics>,
    /// Channel patterns of the statistics block's time-series plot panels
    /// (`statistics.plots`, default its spectra channels; empty without a
    /// `statistics:` block). Kept beside [`Statistics`], not in it, so
    /// that code building a [`Statistics`] by hand is unaffected.
    pub plots: Vec<String>,
}

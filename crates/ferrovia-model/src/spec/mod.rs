//! The model document as written by users (the *spec*): plain serde types.
//!
//! These types mirror the YAML one to one so that error paths such as
//! `bodies[2].inertia` name what the user wrote. Nothing here is evaluated:
//! numbers may be expressions of parameters, and names are not yet checked.
//! [`crate::compile`] turns a [`Document`] into a validated [`crate::Model`].

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

mod elements;
pub use elements::*;

/// A number, or an expression of parameters such as `l2/(l1+l2)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum Value {
    Number(f64),
    Expr(String),
}

impl Value {
    /// The text an expression parser sees: numbers are printed exactly.
    pub fn source(&self) -> String {
        match self {
            Value::Number(v) => format!("{v:?}"),
            Value::Expr(s) => s.clone(),
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Number(v)
    }
}

/// Three components (x, y, z) in the track frame, each a [`Value`].
pub type Vec3 = [Value; 3];

/// A whole model file.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    title = "ferrovia model",
    description = "A railway vehicle model for ferrovia (format version 1)."
)]
pub struct Document {
    /// Format version; this build reads version 1.
    pub version: u32,
    /// Model name, reported in every output.
    pub name: String,
    /// Free text about the model: source, parameter set, conventions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Named parameters: numbers or expressions of other parameters.
    /// `--set NAME=VALUE` overrides them.
    #[serde(default)]
    pub parameters: BTreeMap<String, Value>,
    /// Gravity vector in m/s^2 (default `[0, 0, -g]` with `g` = 9.81, or the parameter `g`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<Vec3>,
    /// User-chosen generalized coordinates, in the order of q. Coordinates that
    /// joints create (`prismatic`, `revolute`, `planar`, `spatial`) are appended
    /// in body order unless listed here.
    #[serde(default)]
    pub coordinates: Vec<String>,
    /// Named functions: profiles of one variable, tables and friction laws.
    #[serde(default)]
    pub functions: BTreeMap<String, FunctionSpec>,
    /// Rigid bodies: mass, inertia, nominal position and how each moves (its joint).
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Force elements between bodies and the track frame (`ground`).
    #[serde(default)]
    pub elements: Vec<ElementSpec>,
    /// Reusable groups of coordinates, bodies and elements.
    #[serde(default)]
    pub templates: BTreeMap<String, TemplateSpec>,
    /// Instances of templates, `count` times each.
    #[serde(default)]
    pub instances: Vec<InstanceSpec>,
    /// What to simulate: `ferrovia simulate --scenario NAME`.
    #[serde(default)]
    pub scenarios: BTreeMap<String, crate::scenario::ScenarioSpec>,
}

/// A rigid body.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique body name; `ground` is the track frame.
    pub name: String,
    /// Whether the body is part of the model: a parameter expression, kept
    /// when nonzero, dropped when 0 (default: kept). `enabled: brakes` with
    /// `--set brakes=0` removes the body, and the declared coordinates that
    /// only its joint uses, from the model; elements on it must be disabled too.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<Value>,
    /// Mass in kg.
    pub mass: Value,
    /// Inertia tensor about the centre of gravity, in track axes, kg m^2.
    #[serde(default)]
    pub inertia: InertiaSpec,
    /// Nominal position of the centre of gravity in the track frame, m.
    #[serde(default = "zero3")]
    pub cg: Vec3,
    /// Named points, as offsets from the centre of gravity, m.
    #[serde(default)]
    pub points: BTreeMap<String, Vec3>,
    /// How the body moves: this defines (or uses) generalized coordinates.
    pub joint: JointSpec,
}

pub(crate) fn zero3() -> Vec3 {
    [Value::Number(0.0), Value::Number(0.0), Value::Number(0.0)]
}

/// Inertia tensor components about the centre of gravity (kg m^2).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// Moment about x (roll), kg m^2.
    #[serde(default = "zero")]
    pub ixx: Value,
    /// Moment about y (pitch), kg m^2.
    #[serde(default = "zero")]
    pub iyy: Value,
    /// Moment about z (yaw), kg m^2.
    #[serde(default = "zero")]
    pub izz: Value,
    /// Product of inertia xy, kg m^2 (tensor component, not its negative).
    #[serde(default = "zero")]
    pub ixy: Value,
    /// Product of inertia xz, kg m^2.
    #[serde(default = "zero")]
    pub ixz: Value,
    /// Product of inertia yz, kg m^2.
    #[serde(default = "zero")]
    pub iyz: Value,
}

fn zero() -> Value {
    Value::Number(0.0)
}

impl Default for InertiaSpec {
    fn default() -> Self {
        InertiaSpec {
            ixx: zero(),
            iyy: zero(),
            izz: zero(),
            ixy: zero(),
            ixz: zero(),
            iyz: zero(),
        }
    }
}

/// How a body moves relative to the moving track frame.
///
/// Every joint is a small-displacement map: the body's displacement
/// u = (x, y, z, rx, ry, rz) from its nominal pose is a function of the
/// generalized coordinates and time; a point at offset r from the centre of
/// gravity moves by (x, y, z) + (rx, ry, rz) x r.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
// A document is read once: the size of the tree variant does not matter.
#[allow(clippy::large_enum_variant)]
pub enum JointSpec {
    /// The body does not move.
    Fixed,
    /// Translation along `axis` by one coordinate (default name `BODY.s`).
    Prismatic {
        /// Direction in the track frame, e.g. `[0, 0, 1]` (normalised).
        axis: Vec3,
        /// Name of the coordinate (default given above).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        coordinate: Option<String>,
    },
    /// Rotation about `axis` through the centre of gravity by one coordinate
    /// (default name `BODY.angle`).
    Revolute {
        /// Direction in the track frame, e.g. `[0, 0, 1]` (normalised).
        axis: Vec3,
        /// Name of the coordinate (default given above).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        coordinate: Option<String>,
    },
    /// Motion in the x-z plane: coordinates `BODY.x`, `BODY.z`, `BODY.ry`.
    Planar,
    /// Six small displacements: `BODY.x`, `BODY.y`, `BODY.z`, `BODY.rx`, `BODY.ry`, `BODY.rz`.
    Spatial,
    /// A link of a kinematic tree with exact large-rotation kinematics, as in
    /// URDF: the body's frame is its parent's frame moved by `origin` and then
    /// by the joint motion. For such bodies `cg` and `inertia` are in the
    /// body's own (link) frame, not in track axes. A model whose bodies are
    /// tree bodies is assembled by recursive algorithms (CRBA, RNEA); mixing
    /// them with the small-displacement joints is not supported yet.
    Tree {
        /// Parent body (listed earlier), or `ground` / absent for a root.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        parent: Option<String>,
        /// Joint name (URDF `<joint name>`), for outputs and the graph
        /// (default: the coordinate name, or `BODY.joint` for a fixed joint).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The joint motion.
        #[serde(rename = "type")]
        motion: TreeJointType,
        /// Pose of the joint frame in the parent's frame at q = 0 (URDF `<origin>`).
        #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
        origin: OriginSpec,
        /// Joint axis in the joint frame, revolute/continuous/prismatic
        /// (default `[1, 0, 0]`, as URDF; normalised).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axis: Option<Vec3>,
        /// Name of the coordinate (default: `name`, else `BODY.q`); `planar`
        /// creates `C.x`, `C.y`, `C.angle` and `floating` `C.x`, `C.y`, `C.z`,
        /// `C.rz`, `C.ry`, `C.rx` (Z-Y-X angles).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        coordinate: Option<String>,
        /// Joint limits, kept in the model (not enforced by the dynamics).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        limits: Option<LimitsSpec>,
        /// This joint follows another one: q = multiplier * q_leader + offset
        /// (an ideal constraint; the joint has no coordinate of its own).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mimic: Option<MimicSpec>,
    },
    /// A flexible rail (shared/specs/ballasted-train.md, "Track"): a
    /// Timoshenko beam on hinged ends at X = 0 (the body's `cg`) and
    /// X = `length` along +x, by modal superposition with unit modal mass.
    /// It creates the coordinates `BODY.qz{k}`, `BODY.wz{k}` (k = 1..modes_z:
    /// vertical deflection and shear rotation), `BODY.qy{k}`, `BODY.wy{k}`
    /// (lateral) and `BODY.qt{k}` (torsion), in that order. The body's `mass`
    /// is the rail's mass rho_r A_r l_r (kg); its `inertia` stays zero.
    /// Elements attach at `{ body: RAIL, at: [X, dy, dz] }`: the abscissa X
    /// (0 <= X <= length) and an offset (dy, dz) from the torsion centre.
    ModalRail(ModalRailSpec),
    /// User-chosen generalized coordinates: each displacement component is an
    /// expression of coordinates, parameters, functions and time `t`
    /// (missing components are zero). Example: `z: alpha1*z1 + alpha2*z2`.
    Map {
        /// Longitudinal displacement x, m.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        x: Option<Value>,
        /// Lateral displacement y, m.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        y: Option<Value>,
        /// Vertical displacement z, m (up).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z: Option<Value>,
        /// Roll rotation about x, rad.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rx: Option<Value>,
        /// Pitch rotation about y, rad.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ry: Option<Value>,
        /// Yaw rotation about z, rad.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rz: Option<Value>,
    },
}

/// Parameters of a `modal_rail` joint (SI units).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalRailSpec {
    /// Length l_r between the hinged ends, m (> 0).
    pub length: Value,
    /// Vertical bending modes NM_z (a whole number >= 1).
    pub modes_z: Value,
    /// Lateral bending modes NM_y (a whole number >= 1).
    pub modes_y: Value,
    /// Torsion modes NM_t (a whole number >= 1).
    pub modes_t: Value,
    /// Young's modulus E_r, Pa.
    pub young: Value,
    /// Shear modulus G_r, Pa.
    pub shear: Value,
    /// Cross-section area A_r, m^2.
    pub area: Value,
    /// Second moment of area for vertical bending I_ry, m^4.
    pub i_y: Value,
    /// Second moment of area for lateral bending I_rz, m^4.
    pub i_z: Value,
    /// Polar moment I_r0 of the torsion shapes, m^4 (default I_ry + I_rz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub i_0: Option<Value>,
    /// Shear coefficient of vertical bending kap_rz.
    pub kappa_z: Value,
    /// Shear coefficient of lateral bending kap_ry.
    pub kappa_y: Value,
    /// Torsional stiffness GK_r = G_r K_rt, N m^2.
    pub torsion: Value,
    /// Spacing l_s of uniformly spaced supports (sleepers at (i - 1/2) l_s),
    /// m: it must divide `length` (then N_b = l_r / l_s bays). Optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing: Option<Value>,
}

/// Motion of a tree joint (URDF joint types).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TreeJointType {
    /// Rigidly attached to the parent.
    Fixed,
    /// Rotation about `axis` within `limits`, one angle (rad).
    Revolute,
    /// Rotation about `axis` without limits, one angle (rad).
    Continuous,
    /// Translation along `axis`, one displacement (m).
    Prismatic,
    /// Motion in the joint frame's x-y plane: x, y (m) and the angle about z (rad).
    Planar,
    /// Free motion: x, y, z (m) in the parent frame, then Z-Y-X angles (rad).
    Floating,
}

/// A pose: translation `xyz` (m), then fixed-axis roll-pitch-yaw `rpy` (rad),
/// R = Rz(yaw) Ry(pitch) Rx(roll), as URDF `<origin>`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OriginSpec {
    /// Translation, m.
    #[serde(default = "zero3")]
    pub xyz: Vec3,
    /// Roll, pitch, yaw about the fixed x, y, z axes, rad.
    #[serde(default = "zero3")]
    pub rpy: Vec3,
}

impl Default for OriginSpec {
    fn default() -> Self {
        OriginSpec {
            xyz: zero3(),
            rpy: zero3(),
        }
    }
}

impl OriginSpec {
    /// Whether both parts are literally zero (then it is not written out).
    pub fn is_identity(&self) -> bool {
        self.xyz
            .iter()
            .chain(&self.rpy)
            .all(|v| *v == Value::Number(0.0))
    }
}

/// Joint limits (URDF `<limit>`), kept in the model for users and tools.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Lower position limit, rad or m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<Value>,
    /// Upper position limit, rad or m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<Value>,
    /// Largest joint effort, N m or N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<Value>,
    /// Largest joint speed, rad/s or m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Value>,
}

/// A joint that follows a leader coordinate (URDF `<mimic>`).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MimicSpec {
    /// The leader coordinate (a one-dof tree joint's coordinate).
    pub coordinate: String,
    /// q = multiplier * q_leader + offset (default 1).
    #[serde(default = "one")]
    pub multiplier: Value,
    /// Offset, rad or m (default 0).
    #[serde(default = "zero")]
    pub offset: Value,
}

/// A point of a body where a force element attaches.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum Attachment {
    /// `ground` or a body name: its centre of gravity.
    Body(String),
    /// A body and a point on it.
    Point(PointRef),
}

#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointRef {
    /// A body name, or `ground`.
    pub body: String,
    /// A named point of the body, or an offset `[x, y, z]` from its centre of gravity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<PointAt>,
}

#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum PointAt {
    Named(String),
    Offset(Vec3),
}

/// An axis of the track frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// Side of a wheel on which a brake block bears, along x.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Front,
    Rear,
}

/// Which rail a wheel runs on: `left` is +y, `right` is -y.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RailSide {
    Left,
    Right,
}

/// How sign(v) is smoothed near zero speed.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RegularisationSpec {
    /// The exact sign: chatters at zero speed.
    Exact,
    /// tanh(v / v_eps).
    Tanh {
        /// Speed scale of the smoothing, m/s (e.g. 0.01).
        v_eps: Value,
    },
    /// Linear in |v| < v_eps, saturated beyond.
    Linear {
        /// Speed below which sign(v) is linear, m/s.
        v_eps: Value,
    },
}

/// A named function.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FunctionSpec {
    /// zeta(s) = amplitude * cos(2 pi s / wavelength + phase).
    Harmonic {
        /// Amplitude, m.
        amplitude: Value,
        /// Wavelength, m.
        wavelength: Value,
        /// Phase, rad.
        #[serde(default = "zero")]
        phase: Value,
        /// Fade-in length L, m (> 0): the profile is zero for s < 0, times
        /// (1 - cos(pi s / L))/2 for 0 <= s <= L, unchanged beyond (a run
        /// starting on even track).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        taper: Option<Value>,
    },
    /// A function of one variable given by an expression of `s` and parameters.
    Expression {
        /// The expression, e.g. `0.001*sin(2*pi*s/8)`.
        expr: String,
        /// Fade-in length L, m (> 0): the profile is zero for s < 0, times
        /// (1 - cos(pi s / L))/2 for 0 <= s <= L, unchanged beyond (a run
        /// starting on even track).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        taper: Option<Value>,
    },
    /// A 1D table: linear interpolation, constant beyond the ends.
    Table1d {
        /// Abscissae, strictly increasing.
        x: Vec<f64>,
        /// One value per abscissa.
        y: Vec<f64>,
    },
    /// A 2D table on a grid, bilinear interpolation: `values[i][j]` at (x[i], y[j]).
    Table2d {
        /// First axis, strictly increasing.
        x: Vec<f64>,
        /// Second axis, strictly increasing.
        y: Vec<f64>,
        /// One row per entry of `x`, each with one value per entry of `y`.
        values: Vec<Vec<f64>>,
    },
    /// A named law from the library.
    Law {
        /// Which law of the library.
        law: LawName,
    },
    /// Coulomb friction coefficient (constant).
    Coulomb {
        /// Friction coefficient.
        mu: Value,
    },
    /// Stribeck: mu_k + (mu_s - mu_k) exp(-alpha |v|).
    Stribeck {
        /// Static friction coefficient.
        mu_s: Value,
        /// Kinetic friction coefficient.
        mu_k: Value,
        /// Decay with speed, s/m.
        alpha: Value,
    },
    /// A random track unevenness: harmonic superposition of a published
    /// spectrum (seed 000 eq. 15, one-sided amplitudes sqrt(2 S dOmega)),
    /// phases from SplitMix64(`seed`), sampled on [from, to] for O(1) use.
    Unevenness {
        spectrum: SpectrumSpec,
        /// Shortest and longest wavelength, m (default 1 .. 80).
        #[serde(default = "default_wavelengths")]
        wavelengths: [Value; 2],
        #[serde(default = "default_bands")]
        bands: Value,
        #[serde(default)]
        seed: u64,
        /// Amplitude factor (e.g. a parameter `unevenness_scale`).
        #[serde(default = "one")]
        scale: Value,
        /// Sampled range of the argument s, m.
        from: Value,
        to: Value,
        /// Fade-in length L, m (> 0): the profile is zero for s < 0, times
        /// (1 - cos(pi s / L))/2 for 0 <= s <= L, unchanged beyond (a run
        /// starting on even track).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        taper: Option<Value>,
    },
    /// A measured profile: CSV with columns s [m], zeta [m], relative to the model file.
    Measured {
        path: String,
        #[serde(default = "one")]
        scale: Value,
        /// Fade-in length L, m (> 0): the profile is zero for s < 0, times
        /// (1 - cos(pi s / L))/2 for 0 <= s <= L, unchanged beyond (a run
        /// starting on even track).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        taper: Option<Value>,
    },
}

fn default_wavelengths() -> [Value; 2] {
    [Value::Number(1.0), Value::Number(80.0)]
}

fn default_bands() -> Value {
    Value::Number(2048.0)
}

/// A published track spectrum.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpectrumSpec {
    pub family: SpectrumFamily,
    #[serde(default)]
    pub component: TrackComponentSpec,
    /// German: `low` or `high` interference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<GermanLevelSpec>,
    /// FRA track class 1..6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class: Option<u8>,
    /// Half distance between the contact points for cross level, m (default 0.75).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_gauge: Option<Value>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumFamily {
    /// German high-speed spectra (low / high interference).
    German,
    /// US FRA classes 1-6.
    Fra,
    /// Chinese high-speed TB/T 3352-2014.
    Chinese,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TrackComponentSpec {
    #[default]
    Vertical,
    Alignment,
    CrossLevel,
    Gauge,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GermanLevelSpec {
    Low,
    High,
}

/// Laws of the library, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LawName {
    /// Cast-iron P10 block friction mu_t(F_t, v) (Karwatzki).
    Karwatzki,
    /// Wheel-rail force-connection coefficient mu_s(v, w) (Curtius-Kniffler peak).
    CurtiusKniffler,
}

/// A reusable group; names inside are local and get the instance prefix.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TemplateSpec {
    /// Local coordinates; instance `w1` names `z` as `w1.z`.
    #[serde(default)]
    pub coordinates: Vec<String>,
    /// Local bodies; instance `w1` names `S` as `w1.S`.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Local elements; instance `w1` names `primary` as `w1.primary`.
    #[serde(default)]
    pub elements: Vec<ElementSpec>,
}

/// `count` instances of a template named `NAME{i}` (i = 1..count): every local
/// name `n` becomes `NAME{i}.n`; `i` is a parameter inside the template.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    /// Instance name prefix; `{i}` is replaced by the instance number, or the
    /// number is appended when `{i}` is absent and count > 1.
    pub name: String,
    /// Name of a template under `templates:`.
    pub template: String,
    /// Number of instances: a whole number or a parameter (default 1).
    #[serde(default = "one")]
    pub count: Value,
    /// Offset of nominal positions of instance i: an expression of `i`.
    #[serde(default = "zero3")]
    pub offset: Vec3,
    /// Elements joining instance i to instance i + 1, for i = 1..count-1
    /// (none when count < 2): couplers between wagons, springs between track
    /// segments. Local names resolve in instance i, `next.NAME` in instance
    /// i + 1; `i` is the number of the first instance. The element `NAME`
    /// becomes `NAME{i}` (`{i}` replaced, or the number appended).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<ElementSpec>,
}

fn one() -> Value {
    Value::Number(1.0)
}

/// Path of the committed JSON Schema, relative to the repository root.
pub const SCHEMA_PATH: &str = "schemas/model.schema.json";

/// The JSON Schema (draft 2020-12) of [`Document`], as written to
/// [`SCHEMA_PATH`] by `cargo xtask schema`: pretty JSON with a trailing newline.
pub fn json_schema() -> String {
    let schema = schemars::SchemaGenerator::new(
        schemars::generate::SchemaSettings::draft2020_12().for_deserialize(),
    )
    .into_root_schema_for::<Document>();
    let mut text = serde_json::to_string_pretty(&schema).expect("a schema serialises to JSON");
    text.push('\n');
    text
}

//! The validated model: every number evaluated, every name resolved to an index.
//!
//! This is what the EoM builder compiles; it never holds a reference back to
//! the YAML. Expressions that remain (kinematic maps, time functions) are
//! compiled [`Expr`]s whose variable slots are documented on each field.

use std::collections::BTreeMap;

use ferrovia_expr::Expr;

/// A validated, fully evaluated model.
#[derive(Debug, Clone)]
pub struct Model {
    pub name: String,
    /// Display name of the file it came from.
    pub source_name: String,
    /// Every parameter after overrides, evaluated.
    pub parameters: BTreeMap<String, f64>,
    /// Gravity vector, m/s^2.
    pub gravity: [f64; 3],
    /// Generalized coordinates, in the order of q (n entries).
    pub coordinates: Vec<String>,
    pub functions: Vec<Function>,
    pub bodies: Vec<Body>,
    pub elements: Vec<Element>,
    /// Flexible rails (`joint: { kind: modal_rail }`), in body order.
    pub rails: Vec<ModalRail>,
    /// Points of the rails where elements attach: each is a body of
    /// `bodies` (massless, joint [`JointKind::RailPoint`]) whose state the
    /// builder reads from its rail's modes at the abscissa X(t).
    pub rail_points: Vec<RailPoint>,
}

impl Model {
    pub fn n_coordinates(&self) -> usize {
        self.coordinates.len()
    }

    /// Slot of time `t` in kinematic-map expressions (coordinates take 0..n).
    pub fn time_slot(&self) -> usize {
        self.coordinates.len()
    }

    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c == name)
    }

    pub fn element_index(&self, name: &str) -> Option<usize> {
        self.elements.iter().position(|e| e.name == name)
    }

    /// The rail (index into `rails`) whose body is `b`.
    pub fn rail_of_body(&self, b: usize) -> Option<usize> {
        self.rails.iter().position(|r| r.body == b)
    }

    /// Coordinates body `b` moves with: its joint's, a rail's modal
    /// coordinates, or for a rail point those of its rail it reads.
    pub fn body_coordinates(&self, b: usize) -> Vec<usize> {
        let n = self.n_coordinates();
        match self.bodies[b].joint.kind {
            JointKind::ModalRail => self
                .rails
                .iter()
                .find(|r| r.body == b)
                .map_or_else(Vec::new, ModalRail::all_coordinates),
            JointKind::RailPoint => self
                .rail_points
                .iter()
                .find(|p| p.body == b)
                .map_or_else(Vec::new, |p| self.rails[p.rail].point_coordinates()),
            _ => self.bodies[b].joint.coordinates(n),
        }
    }

    /// Whether the bodies form a kinematic tree (`kind: tree`, URDF).
    pub fn is_tree(&self) -> bool {
        self.bodies.iter().any(|b| b.tree.is_some())
    }
}

/// A named function; its index is its id in expressions.
#[derive(Debug, Clone)]
pub struct Function {
    pub name: String,
    pub kind: FunctionKind,
}

#[derive(Debug, Clone)]
pub enum FunctionKind {
    /// amplitude * cos(2 pi s / wavelength + phase).
    Harmonic {
        amplitude: f64,
        wavelength: f64,
        phase: f64,
    },
    /// An expression of one variable (slot 0), with its symbolic derivatives.
    Expression {
        expr: [Expr; 3],
    },
    Table1d {
        x: Vec<f64>,
        y: Vec<f64>,
    },
    Table2d {
        x: Vec<f64>,
        y: Vec<f64>,
        values: Vec<Vec<f64>>,
    },
    Karwatzki,
    CurtiusKniffler,
    Coulomb {
        mu: f64,
    },
    Stribeck {
        mu_s: f64,
        mu_k: f64,
        alpha: f64,
    },
    /// A random realisation of a track spectrum (harmonic superposition),
    /// sampled on [from, to] m for O(1) evaluation.
    Unevenness(Unevenness),
    /// A measured profile zeta(s) read from a CSV file (s, zeta in m).
    Measured {
        path: std::path::PathBuf,
        scale: f64,
    },
    /// A profile (harmonic, expression, unevenness, measured) faded in over
    /// `length` m (`taper:`): w(s) zeta(s) with w = 0 for s < 0,
    /// (1 - cos(pi s / L))/2 for 0 <= s <= L, 1 beyond.
    Tapered {
        length: f64,
        profile: Box<FunctionKind>,
    },
}

/// Which published spectrum an unevenness realisation follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpectrumChoice {
    /// German high-speed spectra; `high` = high interference.
    German {
        high: bool,
        component: TrackComponent,
    },
    /// FRA track class 1..6.
    Fra {
        class: u8,
        component: TrackComponent,
    },
    /// Chinese high-speed TB/T 3352-2014.
    Chinese { component: TrackComponent },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackComponent {
    Vertical,
    Alignment,
    CrossLevel,
    Gauge,
}

/// Parameters of a spectrum realisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unevenness {
    pub spectrum: SpectrumChoice,
    /// Shortest and longest wavelength, m.
    pub lambda_min: f64,
    pub lambda_max: f64,
    pub bands: usize,
    pub seed: u64,
    /// Amplitude factor (0 gives an even track).
    pub scale: f64,
    /// Sampled range of s, m.
    pub from: f64,
    pub to: f64,
    /// Half distance between contact points for cross level, m.
    pub half_gauge: f64,
}

impl FunctionKind {
    /// Number of arguments.
    pub fn arity(&self) -> usize {
        match self {
            FunctionKind::Table2d { .. }
            | FunctionKind::Karwatzki
            | FunctionKind::CurtiusKniffler => 2,
            _ => 1,
        }
    }

    /// How often the function may be differentiated in kinematic maps.
    pub fn max_order(&self) -> u8 {
        match self {
            FunctionKind::Harmonic { .. }
            | FunctionKind::Expression { .. }
            | FunctionKind::Unevenness(_)
            | FunctionKind::Measured { .. }
            | FunctionKind::Tapered { .. } => 2,
            _ => 0,
        }
    }

    pub fn kind_name(&self) -> &'static str {
        match self {
            FunctionKind::Harmonic { .. } => "harmonic",
            FunctionKind::Expression { .. } => "expression",
            FunctionKind::Table1d { .. } => "table1d",
            FunctionKind::Table2d { .. } => "table2d",
            FunctionKind::Karwatzki => "law karwatzki",
            FunctionKind::CurtiusKniffler => "law curtius_kniffler",
            FunctionKind::Coulomb { .. } => "coulomb",
            FunctionKind::Stribeck { .. } => "stribeck",
            FunctionKind::Unevenness(_) => "unevenness",
            FunctionKind::Measured { .. } => "measured",
            FunctionKind::Tapered { profile, .. } => profile.kind_name(),
        }
    }
}

/// A rigid body with its joint.
#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    /// kg.
    pub mass: f64,
    /// About the centre of gravity, track axes, kg m^2.
    pub inertia: [[f64; 3]; 3],
    /// Nominal centre of gravity in the track frame, m.
    pub cg: [f64; 3],
    pub points: BTreeMap<String, [f64; 3]>,
    pub joint: Joint,
    /// For a tree body (`kind: tree`): its joint to the parent. Then `cg`
    /// and `inertia` are in the link frame and `joint.u` is unused (zero).
    pub tree: Option<TreeJoint>,
}

/// A tree body's joint to its parent, evaluated (see `spec::JointSpec::Tree`).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeJoint {
    /// Joint name (URDF `<joint name>`).
    pub name: String,
    /// Parent body index, always lower than this body's (None: the ground).
    pub parent: Option<usize>,
    pub motion: TreeMotion,
    /// Joint frame in the parent frame at q = 0: translation (m) and
    /// roll-pitch-yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
    pub origin_xyz: [f64; 3],
    pub origin_rpy: [f64; 3],
    /// Unit axis in the joint frame (revolute, continuous, prismatic).
    pub axis: [f64; 3],
    /// One entry per degree of freedom of `motion` (1, 3 planar, 6 floating, 0 fixed).
    pub dofs: Vec<TreeDof>,
    pub limits: Option<Limits>,
}

/// Motion of a tree joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TreeMotion {
    Fixed,
    Revolute,
    Continuous,
    Prismatic,
    /// x, y, angle about z of the joint frame.
    Planar,
    /// x, y, z, then Z-Y-X angles.
    Floating,
}

impl TreeMotion {
    pub fn name(self) -> &'static str {
        match self {
            TreeMotion::Fixed => "fixed",
            TreeMotion::Revolute => "revolute",
            TreeMotion::Continuous => "continuous",
            TreeMotion::Prismatic => "prismatic",
            TreeMotion::Planar => "planar",
            TreeMotion::Floating => "floating",
        }
    }

    /// Degrees of freedom.
    pub fn dof(self) -> usize {
        match self {
            TreeMotion::Fixed => 0,
            TreeMotion::Revolute | TreeMotion::Continuous | TreeMotion::Prismatic => 1,
            TreeMotion::Planar => 3,
            TreeMotion::Floating => 6,
        }
    }
}

/// What drives one degree of freedom of a tree joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TreeDof {
    /// Generalized coordinate index.
    Coordinate(usize),
    /// q = multiplier * q[leader] + offset (a mimic joint).
    Mimic {
        leader: usize,
        multiplier: f64,
        offset: f64,
    },
}

/// Joint limits as written (None where not given).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limits {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

/// Joint kinds, kept for display and topology.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    Prismatic,
    Revolute,
    Planar,
    Spatial,
    Map,
    /// A link of a kinematic tree: see [`Body::tree`].
    Tree,
    /// A flexible rail: its state is its modes ([`ModalRail`]), not u.
    ModalRail,
    /// A point of a flexible rail ([`RailPoint`]): massless, read and
    /// loaded through its rail's mode shapes.
    RailPoint,
}

impl JointKind {
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Prismatic => "prismatic",
            JointKind::Revolute => "revolute",
            JointKind::Planar => "planar",
            JointKind::Spatial => "spatial",
            JointKind::Map => "map",
            JointKind::Tree => "tree",
            JointKind::ModalRail => "modal_rail",
            JointKind::RailPoint => "rail_point",
        }
    }
}

/// A flexible rail, evaluated (spec `ModalRailSpec`; shared/specs/ballasted-train.md).
///
/// Hinged Timoshenko beam along +x from X = 0 (its body's `cg`) to
/// X = `length`, alpha_k = k pi / l_r, unit modal mass: deflection
/// z_r(X) = sum_k Z_k(X) qz_k, y_r(X) = sum_k Z_k(X) qy_k, torsion
/// phi_r(X) = sum_k Phi_k(X) qt_k with Z_k = sqrt(2/(m_r l_r)) sin(alpha_k X),
/// Phi_k = sqrt(2/(rho_r I_r0 l_r)) sin(alpha_k X); the shear rotations
/// wz, wy carry cos shapes and receive no force.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalRail {
    /// Index of the rail's body in `Model::bodies`.
    pub body: usize,
    /// l_r, m.
    pub length: f64,
    /// E_r, G_r (Pa), rho_r (kg/m^3), A_r (m^2).
    pub young: f64,
    pub shear: f64,
    pub density: f64,
    pub area: f64,
    /// I_ry, I_rz, I_r0 (m^4).
    pub i_y: f64,
    pub i_z: f64,
    pub i_0: f64,
    /// kap_rz, kap_ry.
    pub kappa_z: f64,
    pub kappa_y: f64,
    /// GK_r, N m^2.
    pub torsion: f64,
    /// Spacing l_s of uniform supports, m, when declared (it divides l_r).
    pub spacing: Option<f64>,
    /// Coordinate indices of qz_k, wz_k (NM_z each), qy_k, wy_k (NM_y), qt_k (NM_t).
    pub qz: Vec<usize>,
    pub wz: Vec<usize>,
    pub qy: Vec<usize>,
    pub wy: Vec<usize>,
    pub qt: Vec<usize>,
}

impl ModalRail {
    /// m_r = rho_r A_r, kg/m.
    pub fn line_mass(&self) -> f64 {
        self.density * self.area
    }

    /// Every modal coordinate, ascending.
    pub fn all_coordinates(&self) -> Vec<usize> {
        let mut c: Vec<usize> = [&self.qz, &self.wz, &self.qy, &self.wy, &self.qt]
            .into_iter()
            .flatten()
            .copied()
            .collect();
        c.sort_unstable();
        c
    }

    /// The coordinates a point's state reads (qz, qy, qt), ascending.
    pub fn point_coordinates(&self) -> Vec<usize> {
        let mut c: Vec<usize> = [&self.qz, &self.qy, &self.qt]
            .into_iter()
            .flatten()
            .copied()
            .collect();
        c.sort_unstable();
        c
    }
}

/// A point of a flexible rail at the abscissa X(t) = `x0` + `speed` t (m):
/// fixed (pads, probes: speed 0) or moving (a wheel's contact point).
/// Its body (massless, in `Model::bodies`) has the displacement
/// (0, y_r(X), z_r(X), phi_r(X), 0, 0) and the material velocity
/// (0, y_r'(X), z_r'(X), phi_r'(X), 0, 0) (sums of the shapes times the
/// modal rates; the speed of X itself does not enter); a wrench
/// (F, M) on it loads the modes with F_z Z_k(X), F_y Z_k(X), M_x Phi_k(X).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailPoint {
    /// Index of the point's body in `Model::bodies`.
    pub body: usize,
    /// Index of its rail in `Model::rails`.
    pub rail: usize,
    /// X at t = 0, m.
    pub x0: f64,
    /// dX/dt, m/s.
    pub speed: f64,
}

/// Small-displacement map of a body: u = (x, y, z, rx, ry, rz) as expressions
/// of q (slots 0..n) and t (slot n), user functions by index in `Model::functions`.
#[derive(Debug, Clone)]
pub struct Joint {
    pub kind: JointKind,
    pub u: [Expr; 6],
}

impl Joint {
    /// Coordinates (indices) this joint moves with.
    pub fn coordinates(&self, n: usize) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .u
            .iter()
            .flat_map(|e| e.slots())
            .filter(|&s| s < n)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

/// A point of a body (None: the ground), offset from its centre of gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub body: Option<usize>,
    pub offset: [f64; 3],
}

/// How sign(v) is smoothed near zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Regularisation {
    Exact,
    Tanh { v_eps: f64 },
    Linear { v_eps: f64 },
}

impl Default for Regularisation {
    /// tanh(v / 1 mm/s): smooth enough for explicit integrators, negligible above 1 cm/s.
    fn default() -> Self {
        Regularisation::Tanh { v_eps: 1e-3 }
    }
}

#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub def: ElementDef,
}

mod elements;
pub use elements::*;

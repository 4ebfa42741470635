//! Compiled elements: one struct per kind with evaluated parameters and
//! resolved indices; see the kind's spec struct (`spec::XxxSpec`) for its law.
//! [`ElementDef`] and its dispatch come from the one list of kinds,
//! [`for_each_element_kind!`](crate::for_each_element_kind).

use ferrovia_expr::Expr;

use super::{Point, Regularisation};

/// What every compiled element kind tells the rest of the model.
pub trait ElementBodies {
    /// Bodies the element connects (None = ground), for the graph.
    fn bodies(&self) -> Vec<Option<usize>>;
}

/// `spring_damper`: linear spring-damper in track axes.
#[derive(Debug, Clone)]
pub struct SpringDamperDef {
    pub first: Point,
    pub second: Point,
    /// (kx, ky, kz), N/m.
    pub stiffness: [f64; 3],
    /// (cx, cy, cz), N s/m.
    pub damping: [f64; 3],
    /// Force on `first` in the nominal position, N.
    pub preload: [f64; 3],
}

/// `point_to_point`: spring-damper along the line between two points.
#[derive(Debug, Clone)]
pub struct PointToPointDef {
    pub first: Point,
    pub second: Point,
    /// N/m.
    pub stiffness: f64,
    /// N s/m.
    pub damping: f64,
    /// Force at the nominal length, N (tension positive).
    pub preload: f64,
}

/// `bilinear_damper`: C1 below the knee speed v0, C2 above.
#[derive(Debug, Clone)]
pub struct BilinearDamperDef {
    pub first: Point,
    pub second: Point,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// N s/m.
    pub c1: f64,
    /// N s/m.
    pub c2: f64,
    /// m/s.
    pub v0: f64,
}

/// `coupler`: dead band, then two stiffnesses.
#[derive(Debug, Clone)]
pub struct CouplerDef {
    pub first: Point,
    pub second: Point,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// m.
    pub slack: f64,
    /// m (at least `slack`).
    pub knee: f64,
    /// N/m.
    pub k1: f64,
    /// N/m.
    pub k2: f64,
    /// N s/m, acting only while engaged (|Delta| > slack).
    pub damping: f64,
}

/// `unilateral`: linear spring-damper that never pulls.
#[derive(Debug, Clone)]
pub struct UnilateralDef {
    pub first: Point,
    pub second: Point,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// N/m.
    pub stiffness: f64,
    /// N s/m.
    pub damping: f64,
    /// Penetration in the nominal position, m.
    pub initial_penetration: f64,
}

/// `hertz`: N = (delta/G)^1.5.
#[derive(Debug, Clone)]
pub struct HertzDef {
    pub first: Point,
    pub second: Point,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// Hertz constant G, m/N^(2/3).
    pub g: f64,
    /// Penetration in the nominal position, m.
    pub initial_penetration: f64,
}

/// `friction`: F = -mu(|v|) sign(v) N along one axis.
#[derive(Debug, Clone)]
pub struct FrictionDef {
    pub first: Point,
    pub second: Point,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// Index of mu(v) in `Model::functions`.
    pub friction: usize,
    /// N.
    pub normal_force: f64,
    pub regularisation: Regularisation,
}

/// `rigid_contact`: wheel on a kinematically slaved support.
#[derive(Debug, Clone)]
pub struct RigidContactDef {
    pub wheel: Point,
    /// The support body.
    pub support: usize,
    /// Rolling radius, m.
    pub radius: f64,
    /// Index of mu_s(v, w) in `Model::functions`.
    pub creep_law: usize,
    /// Body whose x speed is the travelling speed.
    pub travel_speed_of: usize,
    pub regularisation: Regularisation,
}

/// `brake_block`: a block on a wheel, hung from a carrier.
#[derive(Debug, Clone)]
pub struct BrakeBlockDef {
    /// The wheel body.
    pub wheel: usize,
    pub carrier: Point,
    /// +1 for a block on the front side of the wheel, -1 for the rear.
    pub side: f64,
    /// m.
    pub radius: f64,
    /// Suspension geometry: V = r/(r + delta) S.
    pub delta: f64,
    /// Block force F_t(t): slot 0 is t.
    pub force: Expr,
    /// Index of mu_t(F_t, v) in `Model::functions`.
    pub friction: usize,
    pub regularisation: Regularisation,
}

/// `bearing`: bearing friction and rolling resistance.
#[derive(Debug, Clone)]
pub struct BearingDef {
    /// The wheel body.
    pub wheel: usize,
    /// The body carrying the bearings.
    pub carrier: usize,
    /// m.
    pub radius: f64,
    /// (a, b, c) of the bearing friction, reacting on the carrier.
    pub bearing: [f64; 3],
    /// (a', b', c') of bearing plus rolling friction, braking the wheel.
    pub total: [f64; 3],
    pub regularisation: Regularisation,
}

/// `joint_damping`: Q = -damping q' - friction sign(q') on one coordinate
/// of a tree joint.
#[derive(Debug, Clone)]
pub struct JointDampingDef {
    /// The coordinate's index.
    pub coordinate: usize,
    pub damping: f64,
    pub friction: f64,
    pub regularisation: Regularisation,
}

/// `air_drag`: F = c v^2 sign(v) against x.
#[derive(Debug, Clone)]
pub struct AirDragDef {
    pub at: Point,
    /// N s^2/m^2.
    pub coefficient: f64,
    pub regularisation: Regularisation,
}

/// `gyro`: M_x = I_wy Omega0 rx', M_z = -I_wy Omega0 rz' on one body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroDef {
    /// The spinning body (six coordinates).
    pub body: usize,
    /// Spin inertia I_wy (kg m^2), >= 0.
    pub spin_inertia: f64,
    /// Nominal spin rate Omega0 = V/R0 (rad/s).
    pub spin_rate: f64,
}

/// A wheel's place along the track and its rail's functions (ids).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailDef {
    /// V, m/s.
    pub speed: f64,
    /// X_1 - X_i, m.
    pub offset: f64,
    /// Function ids of z_v, y_a, theta_c (None: zero).
    pub vertical: Option<usize>,
    pub alignment: Option<usize>,
    pub cross_level: Option<usize>,
    /// b_c, m.
    pub half_gauge: f64,
}

/// `flange`: F_y = -side k_fl max(0, side dy - g_fl) on the wheelset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlangeDef {
    pub wheelset: usize,
    pub side: crate::spec::RailSide,
    pub b0: f64,
    pub r0: f64,
    pub rail: RailDef,
    pub stiffness: f64,
    pub clearance: f64,
}

/// A `wheel_rail` contact geometry, evaluated.
#[derive(Debug, Clone)]
pub enum ContactGeometryDef {
    /// Conicity lam (rad) and rail head radius R_rh (m).
    Cone {
        conicity: f64,
        rail_head_radius: f64,
    },
    /// The rigid contact table of the profiles, built once by compile
    /// (shared by the wheels and wheel_rail elements that use the same
    /// profiles and placement).
    Profiles(std::sync::Arc<ferrovia_contact::ContactTable>),
}

/// `wheel_rail`: Hertz normal force and SHE-saturated Kalker creep forces.
#[derive(Debug, Clone)]
pub struct WheelRailDef {
    pub wheelset: usize,
    pub side: crate::spec::RailSide,
    pub b0: f64,
    pub r0: f64,
    pub rail: RailDef,
    pub geometry: ContactGeometryDef,
    /// Hertz G, m/N^(2/3).
    pub g: f64,
    /// Q0, N.
    pub static_load: f64,
    /// E, Pa.
    pub young: f64,
    pub poisson: f64,
    pub friction: f64,
}

/// `clamp`: F = gain F_c(t) - k (Delta - d0) - c Delta' along one axis.
#[derive(Debug, Clone)]
pub struct ClampDef {
    pub first: Point,
    pub second: Point,
    /// Track axis 0 (x), 1 (y) or 2 (z).
    pub axis: usize,
    pub stiffness: f64,
    pub damping: f64,
    pub free_length: f64,
    pub gain: f64,
    /// F_c(t) (N), `Var(0)` = t.
    pub force: Expr,
}

/// `disc_pad`: unilateral pad contact on a disc face and its friction.
#[derive(Debug, Clone)]
pub struct DiscPadDef {
    pub wheelset: usize,
    pub pad: usize,
    pub caliper: usize,
    /// r_P, m.
    pub point: [f64; 3],
    /// +1 or -1.
    pub sigma: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub spin_rate: f64,
    /// (order k >= 1, amplitude a_k in m).
    pub thickness: Vec<(u32, f64)>,
    pub phase: f64,
    /// Function id of mu(f, |V_b|).
    pub friction: usize,
    pub v_eps: f64,
}

/// `rail_pad`: three-component pad between a rail point and a sleeper seat.
#[derive(Debug, Clone)]
pub struct RailPadDef {
    pub rail: Point,
    pub seat: Point,
    /// k_z, k_y (N/m), k_t (N m/rad).
    pub stiffness: [f64; 3],
    /// c_z, c_y (N s/m), c_t (N m s/rad).
    pub damping: [f64; 3],
}

impl ElementBodies for RailPadDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.rail.body, self.seat.body]
    }
}

/// `moving_load`: a constant wrench on a moving rail point.
#[derive(Debug, Clone)]
pub struct MovingLoadDef {
    /// The moving rail point (its body is a `RailPoint`).
    pub point: Point,
    pub x0: f64,
    pub speed: f64,
    /// Length l_r of its rail, m: X(t) outside [0, l_r] stops a run.
    pub rail_length: f64,
    /// (F_y, F_z) in N, M_x in N m.
    pub lateral: f64,
    pub vertical: f64,
    pub roll: f64,
}

impl ElementBodies for MovingLoadDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.point.body]
    }
}

/// Elements between two points: the axial ones and the spring-damper.
macro_rules! two_point_bodies {
    ($($D:ty),*) => {$(
        impl ElementBodies for $D {
            fn bodies(&self) -> Vec<Option<usize>> {
                vec![self.first.body, self.second.body]
            }
        }
    )*};
}
two_point_bodies!(
    SpringDamperDef,
    PointToPointDef,
    BilinearDamperDef,
    CouplerDef,
    UnilateralDef,
    HertzDef,
    FrictionDef,
    ClampDef
);

impl ElementBodies for RigidContactDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.wheel.body, Some(self.support)]
    }
}

impl ElementBodies for BrakeBlockDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.wheel), self.carrier.body]
    }
}

impl ElementBodies for BearingDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.wheel), Some(self.carrier)]
    }
}

impl ElementBodies for AirDragDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![self.at.body, None]
    }
}

impl ElementBodies for JointDampingDef {
    /// A joint-space force: it connects no bodies.
    fn bodies(&self) -> Vec<Option<usize>> {
        Vec::new()
    }
}

impl ElementBodies for GyroDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.body)]
    }
}

impl ElementBodies for FlangeDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.wheelset)]
    }
}

impl ElementBodies for WheelRailDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.wheelset)]
    }
}

impl ElementBodies for DiscPadDef {
    fn bodies(&self) -> Vec<Option<usize>> {
        vec![Some(self.wheelset), Some(self.pad), Some(self.caliper)]
    }
}

macro_rules! element_def_enum {
    ($($V:ident $name:literal $Spec:ty, $Def:ty;)*) => {
        /// A force element with evaluated parameters, one variant per kind.
        #[derive(Debug, Clone)]
        pub enum ElementDef {
            $($V($Def),)*
        }

        impl ElementDef {
            /// The `kind:` as written in the model file.
            pub fn kind_name(&self) -> &'static str {
                match self {
                    $(ElementDef::$V(_) => $name,)*
                }
            }

            /// Bodies the element connects (None = ground), for the graph.
            pub fn bodies(&self) -> Vec<Option<usize>> {
                match self {
                    $(ElementDef::$V(d) => d.bodies(),)*
                }
            }
        }
    };
}
crate::for_each_element_kind!(element_def_enum);

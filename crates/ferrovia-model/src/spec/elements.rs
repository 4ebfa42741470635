//! The elements section: one spec struct per kind (the list of kinds is
//! [`for_each_element_kind!`](crate::for_each_element_kind)).

use super::*;

use std::borrow::Cow;

use schemars::{Schema, SchemaGenerator};

use crate::compile::{Rename, Renamer};

/// Defines an element's spec struct, closed (unknown keys refused, with the
/// allowed ones listed) and inlined into the schema, and its renaming inside
/// template instances, field by field through [`Rename`].
macro_rules! element_spec {
    ($(#[$m:meta])* pub struct $S:ident { $($(#[$fm:meta])* pub $f:ident: $t:ty,)* }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
        #[serde(deny_unknown_fields)]
        #[schemars(inline)]
        pub struct $S {
            $($(#[$fm])* pub $f: $t,)*
        }

        impl Rename for $S {
            fn rename(&self, r: &Renamer) -> Self {
                $S {
                    $($f: self.$f.rename(r),)*
                }
            }
        }
    };
}

macro_rules! element_kind_enum {
    ($($V:ident $name:literal $Spec:ty, $Def:ty;)*) => {
        /// An element's `kind:` and its parameters, one variant per kind.
        #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
        #[serde(tag = "kind")]
        pub enum ElementKind {
            $(#[serde(rename = $name)] $V($Spec),)*
        }

        impl ElementKind {
            /// The `kind:` as written.
            pub fn kind_name(&self) -> &'static str {
                match self {
                    $(ElementKind::$V(_) => $name,)*
                }
            }
        }

        impl Rename for ElementKind {
            fn rename(&self, r: &Renamer) -> Self {
                match self {
                    $(ElementKind::$V(s) => ElementKind::$V(s.rename(r)),)*
                }
            }
        }
    };
}
crate::for_each_element_kind!(element_kind_enum);

/// A name of the document written as a plain string (in YAML and in the
/// schema), typed so that template renaming knows what it names.
macro_rules! name_newtype {
    ($(#[$m:meta])* $N:ident) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $N(pub String);

        impl std::ops::Deref for $N {
            type Target = str;
            fn deref(&self) -> &str {
                &self.0
            }
        }

        impl std::fmt::Display for $N {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(&self.0)
            }
        }

        impl From<&str> for $N {
            fn from(s: &str) -> Self {
                $N(s.to_string())
            }
        }

        impl From<String> for $N {
            fn from(s: String) -> Self {
                $N(s)
            }
        }

        /// The schema of a string, so the schema stays as before typing.
        impl JsonSchema for $N {
            fn inline_schema() -> bool {
                true
            }
            fn schema_name() -> Cow<'static, str> {
                String::schema_name()
            }
            fn json_schema(g: &mut SchemaGenerator) -> Schema {
                String::json_schema(g)
            }
        }
    };
}

name_newtype!(
    /// A body's name (local names of a template get the instance prefix).
    BodyName
);
name_newtype!(
    /// A function's name (functions are global: never renamed).
    FunctionName
);
name_newtype!(
    /// A coordinate's name (local names of a template get the instance prefix).
    CoordinateName
);

/// A force element. Its `name` is the key of its outputs.
// Unknown keys are refused by the element kind: serde cannot deny them on a
// struct with a flattened part.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[schemars(transform = element_schema)]
pub struct ElementSpec {
    /// Unique element name: the key of its outputs (`gravity` is reserved).
    pub name: String,
    /// Whether the element is part of the model: a parameter expression,
    /// kept when nonzero, dropped when 0 (default: kept), e.g. `enabled: brakes`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<Value>,
    #[serde(flatten)]
    pub kind: ElementKind,
}

element_spec! {
    /// Linear spring-damper in track axes: Delta = u(first) - u(second);
    /// force on `first` = -K Delta - C Delta' + preload, reaction on `second`.
    pub struct SpringDamperSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Stiffness (kx, ky, kz), N/m.
        #[serde(default = "zero3")]
        pub stiffness: Vec3,
        /// Damping (cx, cy, cz), N s/m.
        #[serde(default = "zero3")]
        pub damping: Vec3,
        /// Force on `first` in the nominal position (x, y, z), N.
        #[serde(default = "zero3")]
        pub preload: Vec3,
    }
}

element_spec! {
    /// Point-to-point spring-damper along the line between the points, with
    /// free length (default: the nominal distance) and preload (tension positive).
    pub struct PointToPointSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Stiffness, N/m.
        pub stiffness: Value,
        /// Damping coefficient, N s/m.
        #[serde(default = "zero")]
        pub damping: Value,
        /// Force at the nominal length, N (tension positive).
        #[serde(default = "zero")]
        pub preload: Value,
    }
}

element_spec! {
    /// Bilinear damper along one axis (seed 002): C1 below v0, C2 above.
    pub struct BilinearDamperSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Axis of the track frame along which the element acts: `x`, `y` or `z`.
        pub axis: Axis,
        /// Damping below the knee speed v0, N s/m.
        pub c1: Value,
        /// Damping above the knee speed v0, N s/m.
        pub c2: Value,
        /// Knee speed, m/s.
        pub v0: Value,
    }
}

element_spec! {
    /// Coupler with slack along one axis (seed 002): dead band, then two stiffnesses.
    /// Delta = u(second) - u(first), positive in compression.
    pub struct CouplerSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Axis of the track frame along which the element acts: `x`, `y` or `z`.
        pub axis: Axis,
        /// Free play on either side of Delta = 0: no force while |Delta| < slack, m.
        pub slack: Value,
        /// |Delta| where the second stiffness starts, m (at least `slack`).
        pub knee: Value,
        /// Stiffness between `slack` and `knee`, N/m.
        pub k1: Value,
        /// Stiffness beyond `knee`, N/m.
        pub k2: Value,
        /// Damping of the engaged draw gear or buffers (|Delta| > slack), N s/m.
        /// It never makes the coupler pull the cars together in compression,
        /// nor push them apart in tension (the force keeps the sign of Delta).
        #[serde(default = "zero")]
        pub damping: Value,
    }
}

element_spec! {
    /// Unilateral linear spring-damper that never pulls (seed 001 eq. 1).
    /// Penetration r = gap0 + u(first) - u(second) along `axis`; force -f on `first`.
    pub struct UnilateralSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Axis of the track frame along which the element acts: `x`, `y` or `z`.
        pub axis: Axis,
        /// Stiffness, N/m.
        pub stiffness: Value,
        /// Damping coefficient, N s/m.
        #[serde(default = "zero")]
        pub damping: Value,
        /// Penetration in the nominal position (gap0), m; negative for a gap.
        #[serde(default = "zero")]
        pub initial_penetration: Value,
    }
}

element_spec! {
    /// Hertz contact N = (delta/G)^1.5 (seed 001 eq. 13), delta as `unilateral`.
    pub struct HertzSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Axis of the track frame along which the element acts: `x`, `y` or `z`.
        pub axis: Axis,
        /// Hertz constant G in m/N^(2/3).
        pub g: Value,
        /// Penetration in the nominal position (gap0), m; negative for a gap.
        #[serde(default = "zero")]
        pub initial_penetration: Value,
    }
}

element_spec! {
    /// Friction between two points along one axis with a given normal force:
    /// F = -mu(|v|) sign(v) N on `first`, v the relative sliding speed.
    pub struct FrictionSpec {
        /// First attachment: a body (its centre of gravity), `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// Second attachment, as `first`.
        pub second: Attachment,
        /// Axis of the track frame along which the element acts: `x`, `y` or `z`.
        pub axis: Axis,
        /// A friction function of one variable (speed) or a number.
        pub friction: FunctionName,
        /// Normal force N, newtons.
        pub normal_force: Value,
        /// How sign(v) is smoothed near zero speed (default: tanh with v_eps = 1 mm/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub regularisation: Option<RegularisationSpec>,
    }
}

element_spec! {
    /// Rigid wheel-on-support contact (seed 000 eqs. 8-9): the support body is
    /// kinematically slaved to the wheel, the normal force N is its constraint
    /// reaction, and the creep force mu_s(v, w) sign(w) N depends on it.
    pub struct RigidContactSpec {
        /// The wheel and its contact point.
        pub wheel: Attachment,
        /// The body carried by the contact (a track mass).
        pub support: BodyName,
        /// Rolling radius, m.
        pub radius: Value,
        /// Friction law mu_s(v, w): travelling speed v, creep speed w.
        pub creep_law: FunctionName,
        /// Body whose centre-of-gravity x speed is the travelling speed
        /// (default: the wheel's).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub travel_speed_of: Option<BodyName>,
        /// How sign(v) is smoothed near zero speed (default: tanh with v_eps = 1 mm/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub regularisation: Option<RegularisationSpec>,
    }
}

element_spec! {
    /// Brake block on a wheel, hung from a carrier (seed 000 eqs. 4-7).
    pub struct BrakeBlockSpec {
        /// The wheel body (a wheelset).
        pub wheel: BodyName,
        /// The block's hanger point on the carrier body.
        pub carrier: Attachment,
        pub side: Side,
        /// Wheel radius, m.
        pub radius: Value,
        /// Brake suspension geometry: V = r/(r + delta) S.
        pub delta: Value,
        /// Block force F_t(t), N: an expression of `t` and parameters.
        pub force: Value,
        /// Friction law mu_t(F_t, v).
        pub friction: FunctionName,
        /// How sign(v) is smoothed near zero speed (default: tanh with v_eps = 1 mm/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub regularisation: Option<RegularisationSpec>,
    }
}

element_spec! {
    /// Bearing friction and rolling resistance (seed 000 eqs. 13-14).
    pub struct BearingSpec {
        /// The wheel body (a wheelset).
        pub wheel: BodyName,
        /// The body that carries the wheel's bearings.
        pub carrier: BodyName,
        /// Wheel radius, m.
        pub radius: Value,
        /// Bearing friction (a, b, c): reacts on the carrier.
        pub bearing: [Value; 3],
        /// Bearing plus rolling friction (a', b', c'): brakes the wheel.
        pub total: [Value; 3],
        /// How sign(v) is smoothed near zero speed (default: tanh with v_eps = 1 mm/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub regularisation: Option<RegularisationSpec>,
    }
}

element_spec! {
    /// Viscous and dry friction in one tree joint (URDF `<dynamics damping
    /// friction>`): generalized force Q = -damping q' - friction sign(q') on
    /// its coordinate, sign smoothed as `regularisation`.
    pub struct JointDampingSpec {
        /// The tree joint's coordinate.
        pub coordinate: CoordinateName,
        /// Viscous coefficient, N m s/rad (revolute) or N s/m (prismatic).
        #[serde(default = "zero")]
        pub damping: Value,
        /// Dry friction torque (N m) or force (N).
        #[serde(default = "zero")]
        pub friction: Value,
        /// How sign(q') is smoothed near zero speed (default: tanh with v_eps = 1e-3).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub regularisation: Option<RegularisationSpec>,
    }
}

element_spec! {
    /// Air drag F = c v^2 sign(v) against x (seed 000 eq. 11), v the x speed
    /// of the body's centre of gravity, applied at the attachment point.
    pub struct AirDragSpec {
        /// Where the drag acts: a body or a point of it.
        pub at: Attachment,
        /// Drag coefficient c, N s^2/m^2.
        pub coefficient: Value,
        /// How sign(v) is smoothed near zero speed (default: tanh with v_eps = 1 mm/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub regularisation: Option<RegularisationSpec>,
    }
}

element_spec! {
    /// Gyroscopic torques of a wheelset's nominal spin (trailer-car spec):
    /// the spin H = I_wy Omega0 about the axle (y) turned by the roll and yaw
    /// rates gives M_x = +I_wy Omega0 psi', M_z = -I_wy Omega0 phi' (N m) on
    /// `body`, phi' = rx', psi' = rz' (rad/s). The spin itself stays out of
    /// the body's rotation (its ry is only the perturbation).
    pub struct GyroSpec {
        /// The spinning body, free in six coordinates (`joint: { kind: spatial }`).
        pub body: BodyName,
        /// Spin inertia I_wy, kg m^2 (>= 0).
        pub spin_inertia: Value,
        /// Nominal spin rate Omega0 = V/R0, rad/s (positive for forward running).
        pub spin_rate: Value,
    }
}

element_spec! {
    /// Where along the track a wheel's contact point is (s = V t - offset,
    /// m) and which functions of s give its rail's position there.
    pub struct RailSpec {
        /// Travelling speed V, m/s (> 0).
        pub speed: Value,
        /// Distance of the wheel behind the leading wheelset, X_1 - X_i, m.
        #[serde(default = "zero")]
        pub offset: Value,
        /// Vertical irregularity z_v(s), m (a one-variable function; none: even).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub vertical: Option<FunctionName>,
        /// Alignment y_a(s), m (lateral rail position; none: straight).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub alignment: Option<FunctionName>,
        /// Cross level theta_c(s), rad (none: level).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cross_level: Option<FunctionName>,
        /// Half distance b_c of the cross-level angle, m (>= 0): the rail
        /// rises by side b_c theta_c.
        #[serde(default = "zero")]
        pub half_gauge: Value,
    }
}

element_spec! {
    /// Flange stop, a dead-band lateral spring between a wheelset and its
    /// rail (trailer-car spec): dy = y(wheelset) - y_a(s),
    /// F_y = -side k_fl max(0, side dy - g_fl) (N) along y at the contact
    /// point (0, side b0, -R0), side = +1 left, -1 right. It only pushes the
    /// wheelset back towards the track centre. Reports `force` (F_y, N).
    pub struct FlangeSpec {
        /// The wheelset, free in six coordinates (`joint: { kind: spatial }`).
        pub wheelset: BodyName,
        /// The wheel's rail: `left` (+y) or `right` (-y).
        pub side: RailSide,
        /// Lateral half distance b0 of the contact points, m (> 0).
        pub b0: Value,
        /// Nominal rolling radius R0, m (> 0): the contact point is R0 below the centre.
        pub r0: Value,
        /// Where the wheel is along the track; only the alignment is read.
        pub rail: RailSpec,
        /// Flange stiffness k_fl, N/m (>= 0).
        pub stiffness: Value,
        /// Flange-way clearance g_fl, m (>= 0).
        pub clearance: Value,
    }
}

/// The wheel-rail contact geometry of a `wheel_rail` element.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactGeometrySpec {
    /// A cone of equivalent conicity lam on a rail head of transverse
    /// radius R_rh: approach = delta_r = lam y_out, contact angle = lam.
    Cone {
        /// Equivalent conicity lam, rad (>= 0).
        conicity: Value,
        /// Transverse radius R_rh of the rail head, m (> 0).
        rail_head_radius: Value,
    },
    /// Rigid contact tables of a wheel profile on a rail profile (both
    /// wheels and rails the same profiles, mirrored), computed once over
    /// the wheelset's lateral displacement y relative to the rail: rolling
    /// radius, contact angle, contact point, and the Hertz ellipse from the
    /// profiles' own curvatures there. The element's `r0` is the wheel
    /// profile's nominal radius at its origin.
    Profiles {
        /// Wheel profile: SIMPACK `.prw` or a two-column file (y z with
        /// `# units:`, `# y:`, `# z:` declarations), relative to the model file.
        wheel: String,
        /// Rail profile: SIMPACK `.prr` or a two-column file, relative to the model file.
        rail: String,
        /// Track gauge, m, measured `gauge_height` below the rail top.
        #[serde(default = "gauge")]
        gauge: Value,
        /// Depth of the gauge point below the rail top, m.
        #[serde(default = "gauge_height")]
        gauge_height: Value,
        /// Rail inclination, rad (atan(1/40) for 1:40); 0 when it is inside the rail profile.
        #[serde(default = "zero")]
        inclination: Value,
        /// Flange-back distance of the wheelset, m.
        #[serde(default = "fb_dist")]
        fb_dist: Value,
        /// Lateral position of the flange back in the wheel profile, m.
        #[serde(default = "fb_pos")]
        fb_pos: Value,
        /// The table covers -y_max <= y <= y_max, m (> 0); a wheelset
        /// outside stops the run with an error naming the element.
        #[serde(default = "y_max")]
        y_max: Value,
        /// Grid step of the table, m (> 0, dividing y_max).
        #[serde(default = "y_step")]
        y_step: Value,
    },
}

fn gauge() -> Value {
    Value::Number(1.435)
}
fn gauge_height() -> Value {
    Value::Number(0.014)
}
fn fb_dist() -> Value {
    Value::Number(1.360)
}
fn fb_pos() -> Value {
    Value::Number(-0.070)
}
fn y_max() -> Value {
    Value::Number(0.012)
}
fn y_step() -> Value {
    Value::Number(1e-4)
}

impl Rename for ContactGeometrySpec {
    fn rename(&self, r: &Renamer) -> Self {
        match self {
            ContactGeometrySpec::Cone {
                conicity,
                rail_head_radius,
            } => ContactGeometrySpec::Cone {
                conicity: conicity.rename(r),
                rail_head_radius: rail_head_radius.rename(r),
            },
            // Files stay as written; the numbers may name parameters.
            ContactGeometrySpec::Profiles {
                wheel,
                rail,
                gauge,
                gauge_height,
                inclination,
                fb_dist,
                fb_pos,
                y_max,
                y_step,
            } => ContactGeometrySpec::Profiles {
                wheel: wheel.clone(),
                rail: rail.clone(),
                gauge: gauge.rename(r),
                gauge_height: gauge_height.rename(r),
                inclination: inclination.rename(r),
                fb_dist: fb_dist.rename(r),
                fb_pos: fb_pos.rename(r),
                y_max: y_max.rename(r),
                y_step: y_step.rename(r),
            },
        }
    }
}

element_spec! {
    /// Wheel on a rigid rail (trailer-car spec, seed 001 eq. 13): Hertz
    /// normal force N = (delta/G)^1.5 with delta = delta0 + z_r - z - side b
    /// phi + approach, delta0 = G (Q0/cos gamma0)^(2/3); Kalker creep forces
    /// (T_x, T_y, M_z) saturated by Shen-Hedrick-Elkins at mu N; side = +1
    /// left, -1 right; forces of the rail on the wheel at (0, side b0, -R0).
    /// Reports N, Q, Y, T_x, T_y, M_z (N, N m), delta (m), the creepages,
    /// Y_Q and dQ_Q0.
    pub struct WheelRailSpec {
        /// The wheelset, free in six coordinates (`joint: { kind: spatial }`).
        pub wheelset: BodyName,
        /// The wheel's rail: `left` (+y) or `right` (-y).
        pub side: RailSide,
        /// Lateral half distance b0 of the contact points, m (> 0).
        pub b0: Value,
        /// Nominal rolling radius R0, m (> 0).
        pub r0: Value,
        /// The rail under the wheel; its speed V is also the creepages' V.
        pub rail: RailSpec,
        /// Contact geometry, e.g. `{ kind: cone, conicity: 0.1, rail_head_radius: 0.3 }`
        /// or `{ kind: profiles, wheel: s1002.prw, rail: uic60.prr }`.
        pub geometry: ContactGeometrySpec,
        /// Hertz constant G, m/N^(2/3) (> 0).
        pub g: Value,
        /// Static vertical wheel load Q0, N (>= 0).
        pub static_load: Value,
        /// Young's modulus E, Pa (> 0).
        pub young: Value,
        /// Poisson's ratio nu (the cone's Kalker table: 0.25).
        pub poisson: Value,
        /// Wheel-rail friction coefficient mu (>= 0): saturation at mu N.
        pub friction: Value,
    }
}

element_spec! {
    /// Brake clamp (trailer-car spec): a one-axis spring-damper whose force
    /// also follows a command of time. Delta = u(first) - u(second) along
    /// `axis` (m); force on `first` F = gain F_c(t) - k (Delta - d0) - c Delta'
    /// (N), the reaction on `second`. Reports `force` (N).
    pub struct ClampSpec {
        /// The pressed body (the pad): a body, `ground`, or `{ body: NAME, at: POINT }`.
        pub first: Attachment,
        /// The body that holds it (the caliper), as `first`.
        pub second: Attachment,
        /// Axis of the track frame along which it acts: `x`, `y` or `z`.
        pub axis: Axis,
        /// Return spring k, N/m (>= 0).
        pub stiffness: Value,
        /// Return damping c, N s/m (>= 0).
        #[serde(default = "zero")]
        pub damping: Value,
        /// Delta d0 at which the spring is relaxed, m.
        #[serde(default = "zero")]
        pub free_length: Value,
        /// Gain on the command: lever ratio and sense (dimensionless).
        pub gain: Value,
        /// The command F_c(t), N: an expression of `t` and parameters, e.g. `F_B*min(1, t/t_ramp)`.
        pub force: Value,
    }
}

element_spec! {
    /// Brake pad on a rotating disc of a wheelset (seed 001 eqs. 1-10):
    /// penetration r = sigma (y_P - pad.y) + u(theta), theta = Omega0 t +
    /// beta + phase, u = sum a_k cos(k theta) the face's thickness variation;
    /// normal force f = max(0, k_y r + c_y r') for r > 0 (+sigma f along y on
    /// the pad); friction F_f = mu(f, |V_b|) f against the sliding velocity
    /// V_b of the caliper over the disc material (x, z), its direction
    /// smoothed by v_eps. Reports f, F_f, F_dpx, F_dpz (N), T_dp (N m), r (m).
    pub struct DiscPadSpec {
        /// The wheelset carrying the disc, free in six coordinates.
        pub wheelset: BodyName,
        /// The pad body (its y coordinate is read).
        pub pad: BodyName,
        /// The caliper body (its x', z' are the pad's).
        pub caliper: BodyName,
        /// Pad point r_P on the wheelset, offset from its centre, m.
        pub point: Vec3,
        /// Face sense sigma_p: +1 (the pad is on the +y side of its face and pushes towards -y) or -1.
        pub sigma: Value,
        /// Contact stiffness k_y, N/m (>= 0).
        pub stiffness: Value,
        /// Contact damping c_y, N s/m (>= 0).
        #[serde(default = "zero")]
        pub damping: Value,
        /// Nominal spin rate Omega0, rad/s.
        pub spin_rate: Value,
        /// Thickness variation as `[order k, amplitude a_k]` pairs (k an integer >= 1, a_k in m >= 0).
        #[serde(default)]
        pub thickness: Vec<[Value; 2]>,
        /// Angular position of this disc's variation, rad.
        #[serde(default = "zero")]
        pub phase: Value,
        /// The pad friction law mu(f, |V_b|): a function of two variables or a one-variable friction law.
        pub friction: FunctionName,
        /// Regularisation speed v_eps of the sliding direction, m/s (> 0).
        pub v_eps: Value,
    }
}

/// Schema of [`ElementSpec`] for editors: schemars puts `name` beside a
/// `oneOf` of the flattened kinds and drops their `additionalProperties:
/// false`. We copy `name` into every kind so that each branch is a closed
/// object (unknown keys flagged, `name` completed) without relying on
/// `unevaluatedProperties`, which not every editor supports.
fn element_schema(schema: &mut schemars::Schema) {
    let Some(obj) = schema.as_object_mut() else {
        return;
    };
    // The keys every kind shares (`name`, `enabled`), copied into each kind.
    let Some(serde_json::Value::Object(shared)) = obj.get("properties").cloned() else {
        return;
    };
    let Some(serde_json::Value::Array(kinds)) = obj.get_mut("oneOf") else {
        return;
    };
    for kind in kinds
        .iter_mut()
        .filter_map(serde_json::Value::as_object_mut)
    {
        if let Some(serde_json::Value::Object(props)) = kind.get_mut("properties") {
            for (key, value) in &shared {
                props.insert(key.clone(), value.clone());
            }
        }
        if let Some(serde_json::Value::Array(required)) = kind.get_mut("required") {
            required.insert(0, "name".into());
        }
        kind.insert("additionalProperties".into(), false.into());
    }
    obj.remove("properties");
    obj.remove("required");
}

element_spec! {
    /// Three-component rail pad (shared/specs/ballasted-train.md, `pad{i}{r}`)
    /// between a point of a rail (its foot, `{ body: RAIL, at: [X_i, 0, -h_f] }`)
    /// and a sleeper's seat. With dz = u_z(rail) - u_z(seat), dy = u_y(rail)
    /// - u_y(seat), dphi = rx(rail) - rx(seat): on the rail F_z = -k_z dz -
    /// c_z dz', F_y = -k_y dy - c_y dy' at its point and the moment M_t = -k_t
    /// dphi - c_t dphi' about x; on the seat -F_z, -F_y and -M_t. N, N m.
    pub struct RailPadSpec {
        /// The rail's point (usually its foot).
        pub rail: Attachment,
        /// The sleeper's seat under the rail.
        pub seat: Attachment,
        /// Vertical stiffness k_pz, N/m, and damping c_pz, N s/m.
        pub k_z: Value,
        #[serde(default = "zero")]
        pub c_z: Value,
        /// Lateral stiffness k_py, N/m, and damping c_py, N s/m.
        #[serde(default = "zero")]
        pub k_y: Value,
        #[serde(default = "zero")]
        pub c_y: Value,
        /// Roll stiffness k_pt, N m/rad, and damping c_pt, N m s/rad.
        #[serde(default = "zero")]
        pub k_t: Value,
        #[serde(default = "zero")]
        pub c_t: Value,
    }
}

element_spec! {
    /// A constant load moving along a flexible rail (spec check 5): the
    /// force (0, F_y, F_z) and the moment (M_x, 0, 0) on the rail at its
    /// torsion centre at X(t) = x0 + speed t. N, N m; +z up, +y left.
    pub struct MovingLoadSpec {
        /// The rail (a body with `joint: { kind: modal_rail }`).
        pub rail: BodyName,
        /// X at t = 0, m (on the rail).
        pub x0: Value,
        /// dX/dt, m/s.
        pub speed: Value,
        /// Vertical force F_z on the rail, N (negative: a weight).
        pub vertical: Value,
        /// Lateral force F_y, N.
        #[serde(default = "zero")]
        pub lateral: Value,
        /// Moment M_x about the rail's axis, N m.
        #[serde(default = "zero")]
        pub roll: Value,
    }
}

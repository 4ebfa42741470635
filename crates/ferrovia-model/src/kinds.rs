//! The element kinds, listed once.
//!
//! As MuJoCo's `mjxmacro.h`, one list drives every place that handles each
//! kind: the spec enum (`spec::ElementKind`, its `kind_name` and template
//! renaming), the compiled enum (`ElementDef`, its `kind_name` and bodies),
//! the compile dispatch (`compile/elements`) and `ferrovia_elements::build`.
//! Adding a kind is its spec struct, its def struct, one line here, its
//! `CompileElement` impl and its element file (ARCHITECTURE.md, "Adding an
//! element kind").

/// Calls `$m! { ... }` with one line per element kind, in the order of the
/// schema: `Variant "kind_name" SpecType, DefType;`.
///
/// ```
/// macro_rules! names {
///     ($($v:ident $name:literal $spec:ty, $def:ty;)*) => { [$($name),*] };
/// }
/// let kinds = ferrovia_model::for_each_element_kind!(names);
/// assert_eq!(kinds[0], "spring_damper");
/// ```
#[macro_export]
macro_rules! for_each_element_kind {
    ($m:ident) => {
        $m! {
            SpringDamper "spring_damper" $crate::spec::SpringDamperSpec, $crate::SpringDamperDef;
            PointToPoint "point_to_point" $crate::spec::PointToPointSpec, $crate::PointToPointDef;
            BilinearDamper "bilinear_damper" $crate::spec::BilinearDamperSpec, $crate::BilinearDamperDef;
            Coupler "coupler" $crate::spec::CouplerSpec, $crate::CouplerDef;
            Unilateral "unilateral" $crate::spec::UnilateralSpec, $crate::UnilateralDef;
            Hertz "hertz" $crate::spec::HertzSpec, $crate::HertzDef;
            Friction "friction" $crate::spec::FrictionSpec, $crate::FrictionDef;
            RigidContact "rigid_contact" $crate::spec::RigidContactSpec, $crate::RigidContactDef;
            BrakeBlock "brake_block" $crate::spec::BrakeBlockSpec, $crate::BrakeBlockDef;
            Bearing "bearing" $crate::spec::BearingSpec, $crate::BearingDef;
            JointDamping "joint_damping" $crate::spec::JointDampingSpec, $crate::JointDampingDef;
            AirDrag "air_drag" $crate::spec::AirDragSpec, $crate::AirDragDef;
            Gyro "gyro" $crate::spec::GyroSpec, $crate::GyroDef;
            Flange "flange" $crate::spec::FlangeSpec, $crate::FlangeDef;
            WheelRail "wheel_rail" $crate::spec::WheelRailSpec, $crate::WheelRailDef;
            Clamp "clamp" $crate::spec::ClampSpec, $crate::ClampDef;
            DiscPad "disc_pad" $crate::spec::DiscPadSpec, $crate::DiscPadDef;
            RailPad "rail_pad" $crate::spec::RailPadSpec, $crate::RailPadDef;
            MovingLoad "moving_load" $crate::spec::MovingLoadSpec, $crate::MovingLoadDef;
        }
    };
}

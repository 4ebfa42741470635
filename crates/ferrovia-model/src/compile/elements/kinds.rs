//! One `CompileElement` impl per element kind: evaluated parameters,
//! resolved names, checks of the values.

use super::*;

/// A command of time (a brake block's force F_t(t), a clamp's command):
/// `value` compiled with `t` as variable 0 and the parameters `p` as
/// constants; None after a located diagnostic per name that resolves to
/// neither (`hint` says what the command may use).
fn time_command(
    cx: &mut Cx,
    value: &Value,
    path: &str,
    p: &BTreeMap<String, f64>,
    hint: &str,
) -> Option<Expr> {
    let ast = cx.parse_value(value, path)?;
    let compiled = Expr::compile(
        &ast,
        &|n: &str| {
            if n == "t" {
                Some(Symbol::Var(0))
            } else {
                p.get(n).map(|v| Symbol::Const(*v))
            }
        },
        &|_: &str| None,
    );
    match compiled {
        Ok(e) => Some(e),
        Err(errs) => {
            let mut names: Vec<&str> = p.keys().map(String::as_str).collect();
            names.push("t");
            for er in errs {
                cx.resolve_error(&er, value, path, "parameter", hint, &names, &[]);
            }
            None
        }
    }
}

impl CompileElement for spec::SpringDamperSpec {
    type Def = SpringDamperDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<SpringDamperDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::SpringDamperSpec {
            first,
            second,
            stiffness,
            damping,
            preload,
        } = self;
        Some(SpringDamperDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            stiffness: cx.nonneg3(stiffness, &f("stiffness"), p),
            damping: cx.nonneg3(damping, &f("damping"), p),
            preload: cx.vec3(preload, &f("preload"), p),
        })
    }
}

impl CompileElement for spec::PointToPointSpec {
    type Def = PointToPointDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<PointToPointDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::PointToPointSpec {
            first,
            second,
            stiffness,
            damping,
            preload,
        } = self;
        Some(PointToPointDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            stiffness: cx.nonneg(stiffness, &f("stiffness"), p),
            damping: cx.nonneg(damping, &f("damping"), p),
            preload: cx.num(preload, &f("preload"), p),
        })
    }
}

impl CompileElement for spec::BilinearDamperSpec {
    type Def = BilinearDamperDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<BilinearDamperDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::BilinearDamperSpec {
            first,
            second,
            axis,
            c1,
            c2,
            v0,
        } = self;
        Some(BilinearDamperDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            axis: axis.index(),
            c1: cx.nonneg(c1, &f("c1"), p),
            c2: cx.nonneg(c2, &f("c2"), p),
            v0: cx.positive(v0, &f("v0"), p),
        })
    }
}

impl CompileElement for spec::CouplerSpec {
    type Def = CouplerDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<CouplerDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::CouplerSpec {
            first,
            second,
            axis,
            slack,
            knee,
            k1,
            k2,
            damping,
        } = self;
        let slack = cx.nonneg(slack, &f("slack"), p);
        let knee_v = cx.nonneg(knee, &f("knee"), p);
        if knee_v < slack {
            cx.push(
                Diagnostic::error(
                    f("knee"),
                    format!("knee {knee_v} m lies inside the slack {slack} m"),
                )
                .expected("knee >= slack")
                .hint("the second stiffness starts at |Delta| = knee, after the dead band"),
            );
        }
        Some(CouplerDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            axis: axis.index(),
            slack,
            knee: knee_v,
            k1: cx.nonneg(k1, &f("k1"), p),
            k2: cx.nonneg(k2, &f("k2"), p),
            damping: cx.nonneg(damping, &f("damping"), p),
        })
    }
}

impl CompileElement for spec::UnilateralSpec {
    type Def = UnilateralDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<UnilateralDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::UnilateralSpec {
            first,
            second,
            axis,
            stiffness,
            damping,
            initial_penetration,
        } = self;
        Some(UnilateralDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            axis: axis.index(),
            stiffness: cx.nonneg(stiffness, &f("stiffness"), p),
            damping: cx.nonneg(damping, &f("damping"), p),
            initial_penetration: cx.num(initial_penetration, &f("initial_penetration"), p),
        })
    }
}

impl CompileElement for spec::HertzSpec {
    type Def = HertzDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<HertzDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::HertzSpec {
            first,
            second,
            axis,
            g,
            initial_penetration,
        } = self;
        Some(HertzDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            axis: axis.index(),
            g: cx.positive(g, &f("g"), p),
            initial_penetration: cx.num(initial_penetration, &f("initial_penetration"), p),
        })
    }
}

impl CompileElement for spec::FrictionSpec {
    type Def = FrictionDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<FrictionDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::FrictionSpec {
            first,
            second,
            axis,
            friction,
            normal_force,
            regularisation,
        } = self;
        Some(FrictionDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            axis: axis.index(),
            friction: cx.function_ref(friction, &f("friction"), 1, c)?,
            normal_force: cx.nonneg(normal_force, &f("normal_force"), p),
            regularisation: cx.regularisation(regularisation, &f("regularisation"), p),
        })
    }
}

impl CompileElement for spec::RigidContactSpec {
    type Def = RigidContactDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<RigidContactDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::RigidContactSpec {
            wheel,
            support,
            radius,
            creep_law,
            travel_speed_of,
            regularisation,
        } = self;
        let support_i = cx.body_ref(support, &f("support"), c)?;
        let travel = match travel_speed_of {
            Some(b) => cx.body_ref(b, &f("travel_speed_of"), c)?,
            None => cx.attach(wheel, &f("wheel"), c)?.body?,
        };
        Some(RigidContactDef {
            wheel: cx.attach(wheel, &f("wheel"), c)?,
            support: support_i,
            radius: cx.positive(radius, &f("radius"), p),
            creep_law: cx.function_ref(creep_law, &f("creep_law"), 2, c)?,
            travel_speed_of: travel,
            regularisation: cx.regularisation(regularisation, &f("regularisation"), p),
        })
    }
}

impl CompileElement for spec::BrakeBlockSpec {
    type Def = BrakeBlockDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<BrakeBlockDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::BrakeBlockSpec {
            wheel,
            carrier,
            side,
            radius,
            delta,
            force,
            friction,
            regularisation,
        } = self;
        let force = time_command(
            cx,
            force,
            &f("force"),
            p,
            "the block force may use `t`, parameters and built-in functions, e.g. `Ft_max*min(1, t/Ft_rise)`",
        )?;
        Some(BrakeBlockDef {
            wheel: cx.body_ref(wheel, &f("wheel"), c)?,
            carrier: cx.attach(carrier, &f("carrier"), c)?,
            side: match side {
                spec::Side::Front => 1.0,
                spec::Side::Rear => -1.0,
            },
            radius: cx.positive(radius, &f("radius"), p),
            delta: cx.nonneg(delta, &f("delta"), p),
            force,
            friction: cx.function_ref(friction, &f("friction"), 2, c)?,
            regularisation: cx.regularisation(regularisation, &f("regularisation"), p),
        })
    }
}

impl CompileElement for spec::BearingSpec {
    type Def = BearingDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<BearingDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::BearingSpec {
            wheel,
            carrier,
            radius,
            bearing,
            total,
            regularisation,
        } = self;
        Some(BearingDef {
            wheel: cx.body_ref(wheel, &f("wheel"), c)?,
            carrier: cx.body_ref(carrier, &f("carrier"), c)?,
            radius: cx.positive(radius, &f("radius"), p),
            bearing: cx.nonneg3(bearing, &f("bearing"), p),
            total: cx.nonneg3(total, &f("total"), p),
            regularisation: cx.regularisation(regularisation, &f("regularisation"), p),
        })
    }
}

impl CompileElement for spec::AirDragSpec {
    type Def = AirDragDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<AirDragDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::AirDragSpec {
            at,
            coefficient,
            regularisation,
        } = self;
        Some(AirDragDef {
            at: cx.attach(at, &f("at"), c)?,
            coefficient: cx.nonneg(coefficient, &f("coefficient"), p),
            regularisation: cx.regularisation(regularisation, &f("regularisation"), p),
        })
    }
}

impl CompileElement for spec::JointDampingSpec {
    type Def = JointDampingDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<JointDampingDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::JointDampingSpec {
            coordinate,
            damping,
            friction,
            regularisation,
        } = self;
        Some(JointDampingDef {
            coordinate: cx.coordinate_ref(coordinate, &f("coordinate"), c.coords)?,
            damping: cx.nonneg(damping, &f("damping"), p),
            friction: cx.nonneg(friction, &f("friction"), p),
            regularisation: cx.regularisation(regularisation, &f("regularisation"), p),
        })
    }
}

impl CompileElement for spec::GyroSpec {
    type Def = GyroDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<GyroDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::GyroSpec {
            body,
            spin_inertia,
            spin_rate,
        } = self;
        Some(GyroDef {
            body: cx.spatial_body(body, &f("body"), c)?,
            spin_inertia: cx.nonneg(spin_inertia, &f("spin_inertia"), p),
            spin_rate: cx.num(spin_rate, &f("spin_rate"), p),
        })
    }
}

impl CompileElement for spec::FlangeSpec {
    type Def = FlangeDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<FlangeDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::FlangeSpec {
            wheelset,
            side,
            b0,
            r0,
            rail,
            stiffness,
            clearance,
        } = self;
        Some(FlangeDef {
            wheelset: cx.spatial_body(wheelset, &f("wheelset"), c)?,
            side: *side,
            b0: cx.positive(b0, &f("b0"), p),
            r0: cx.positive(r0, &f("r0"), p),
            rail: cx.rail(rail, &f("rail"), c)?,
            stiffness: cx.nonneg(stiffness, &f("stiffness"), p),
            clearance: cx.nonneg(clearance, &f("clearance"), p),
        })
    }
}

impl CompileElement for spec::WheelRailSpec {
    type Def = WheelRailDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<WheelRailDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::WheelRailSpec {
            wheelset,
            side,
            b0,
            r0,
            rail,
            geometry,
            g,
            static_load,
            young,
            poisson,
            friction,
        } = self;
        let geometry = match geometry {
            spec::ContactGeometrySpec::Cone {
                conicity,
                rail_head_radius,
            } => {
                let path = f("geometry.conicity");
                let lam = cx.num(conicity, &path, p);
                if lam < 0.0 {
                    cx.push(
                        Diagnostic::error(&path, format!("must not be negative, found {lam}"))
                            .expected("an equivalent conicity >= 0 (rad)")
                            .hint("the conicity is the cone's slope, the same on both wheels; the side fixes the sign of the rolling-radius difference"),
                    );
                }
                ContactGeometryDef::Cone {
                    conicity: lam,
                    rail_head_radius: cx.positive(
                        rail_head_radius,
                        &f("geometry.rail_head_radius"),
                        p,
                    ),
                }
            }
            spec::ContactGeometrySpec::Profiles {
                wheel,
                rail,
                gauge,
                gauge_height,
                inclination,
                fb_dist,
                fb_pos,
                y_max,
                y_step,
            } => {
                let g = |s: &str| f(&format!("geometry.{s}"));
                let placement = ferrovia_contact::Placement {
                    gauge: cx.positive(gauge, &g("gauge"), p),
                    gauge_height: cx.nonneg(gauge_height, &g("gauge_height"), p),
                    inclination: cx.num(inclination, &g("inclination"), p),
                    cant: 0.0,
                    fb_dist: cx.positive(fb_dist, &g("fb_dist"), p),
                    fb_pos: cx.num(fb_pos, &g("fb_pos"), p),
                    r_nom: cx.positive(r0, &f("r0"), p),
                };
                let input = super::profiles::ProfilesInput {
                    wheel,
                    rail,
                    placement,
                    y_max: cx.positive(y_max, &g("y_max"), p),
                    y_step: cx.positive(y_step, &g("y_step"), p),
                };
                let ok = cx.diags.iter().all(|d| !d.path.starts_with(path));
                ContactGeometryDef::Profiles(if ok {
                    super::profiles::contact_table(cx, &input, path)?
                } else {
                    return None;
                })
            }
        };
        let nu = cx.num(poisson, &f("poisson"), p);
        if nu != 0.25 {
            cx.push(
                Diagnostic::error(
                    f("poisson"),
                    format!("Poisson's ratio {nu} is not tabulated"),
                )
                .expected("0.25")
                .hint("the cone's Kalker coefficients are tabulated at nu = 0.25 only (steel)"),
            );
        }
        Some(WheelRailDef {
            wheelset: cx.spatial_body(wheelset, &f("wheelset"), c)?,
            side: *side,
            b0: cx.positive(b0, &f("b0"), p),
            r0: cx.positive(r0, &f("r0"), p),
            rail: cx.rail(rail, &f("rail"), c)?,
            geometry,
            g: cx.positive(g, &f("g"), p),
            static_load: cx.nonneg(static_load, &f("static_load"), p),
            young: cx.positive(young, &f("young"), p),
            poisson: nu,
            friction: cx.nonneg(friction, &f("friction"), p),
        })
    }
}

impl CompileElement for spec::ClampSpec {
    type Def = ClampDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<ClampDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::ClampSpec {
            first,
            second,
            axis,
            stiffness,
            damping,
            free_length,
            gain,
            force,
        } = self;
        let force = time_command(
            cx,
            force,
            &f("force"),
            p,
            "the clamp command may use `t`, parameters and built-in functions, e.g. `F_B*min(1, t/t_ramp)`",
        )?;
        Some(ClampDef {
            first: cx.attach(first, &f("first"), c)?,
            second: cx.attach(second, &f("second"), c)?,
            axis: axis.index(),
            stiffness: cx.nonneg(stiffness, &f("stiffness"), p),
            damping: cx.nonneg(damping, &f("damping"), p),
            free_length: cx.num(free_length, &f("free_length"), p),
            gain: cx.num(gain, &f("gain"), p),
            force,
        })
    }
}

impl CompileElement for spec::DiscPadSpec {
    type Def = DiscPadDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<DiscPadDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let spec::DiscPadSpec {
            wheelset,
            pad,
            caliper,
            point,
            sigma,
            stiffness,
            damping,
            spin_rate,
            thickness,
            phase,
            friction,
            v_eps,
        } = self;
        let sp = f("sigma");
        let sigma = cx.num(sigma, &sp, p);
        if sigma != 1.0 && sigma != -1.0 {
            cx.push(
                Diagnostic::error(&sp, format!("must be +1 or -1, found {sigma}"))
                    .expected("1 or -1")
                    .hint("+1: the pad is on the +y side of its disc face and pushes towards -y; -1: the other face"),
            );
        }
        let mut harmonics = Vec::with_capacity(thickness.len());
        for (i, [k, a]) in thickness.iter().enumerate() {
            let kp = format!("{path}.thickness[{i}][0]");
            let order = cx.num(k, &kp, p);
            if order < 1.0 || order.fract() != 0.0 || order > f64::from(u32::MAX) {
                cx.push(
                    Diagnostic::error(&kp, format!("order {order} is not a whole number >= 1"))
                        .expected("a harmonic order 1, 2, 3, ...")
                        .hint("each entry is `[order k, amplitude a_k]`: a_k cos(k theta) per turn of the disc"),
                );
            }
            let amplitude = cx.nonneg(a, &format!("{path}.thickness[{i}][1]"), p);
            harmonics.push((order.max(1.0) as u32, amplitude));
        }
        Some(DiscPadDef {
            wheelset: cx.spatial_body(wheelset, &f("wheelset"), c)?,
            pad: cx.body_ref(pad, &f("pad"), c)?,
            caliper: cx.body_ref(caliper, &f("caliper"), c)?,
            point: cx.vec3(point, &f("point"), p),
            sigma,
            stiffness: cx.nonneg(stiffness, &f("stiffness"), p),
            damping: cx.nonneg(damping, &f("damping"), p),
            spin_rate: cx.num(spin_rate, &f("spin_rate"), p),
            thickness: harmonics,
            phase: cx.num(phase, &f("phase"), p),
            friction: cx.function_ref(friction, &f("friction"), 2, c)?,
            v_eps: cx.positive(v_eps, &f("v_eps"), p),
        })
    }
}

impl CompileElement for spec::RailPadSpec {
    type Def = RailPadDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<RailPadDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let stiffness = [
            cx.nonneg(&self.k_z, &f("k_z"), p),
            cx.nonneg(&self.k_y, &f("k_y"), p),
            cx.nonneg(&self.k_t, &f("k_t"), p),
        ];
        let damping = [
            cx.nonneg(&self.c_z, &f("c_z"), p),
            cx.nonneg(&self.c_y, &f("c_y"), p),
            cx.nonneg(&self.c_t, &f("c_t"), p),
        ];
        Some(RailPadDef {
            rail: cx.attach(&self.rail, &f("rail"), c)?,
            seat: cx.attach(&self.seat, &f("seat"), c)?,
            stiffness,
            damping,
        })
    }
}

impl CompileElement for spec::MovingLoadSpec {
    type Def = MovingLoadDef;

    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<MovingLoadDef> {
        let p = c.params;
        let f = |s: &str| format!("{path}.{s}");
        let x0 = cx.num(&self.x0, &f("x0"), p);
        let speed = cx.num(&self.speed, &f("speed"), p);
        let vertical = cx.num(&self.vertical, &f("vertical"), p);
        let lateral = cx.num(&self.lateral, &f("lateral"), p);
        let roll = cx.num(&self.roll, &f("roll"), p);
        let body = cx.body_ref(&self.rail, &f("rail"), c)?;
        let Some(rail) = c.rails.iter().position(|r| r.body == body) else {
            cx.push(
                Diagnostic::error(f("rail"), format!("body `{}` is not a flexible rail", &*self.rail))
                    .expected("a body with `joint: { kind: modal_rail }`")
                    .hint("a moving load runs along a modal rail; on a rigid body use a spring or a force element"),
            );
            return None;
        };
        let point = cx.rail_point(rail, x0, speed, [0.0, 0.0], &f("x0"), c)?;
        Some(MovingLoadDef {
            point,
            x0,
            speed,
            rail_length: c.rails[rail].length,
            lateral,
            vertical,
            roll,
        })
    }
}

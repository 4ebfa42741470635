//! The bodies section: masses, inertias and small-displacement joints.

use super::*;

impl Cx<'_> {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn body(
        &mut self,
        b: &Flat<spec::BodySpec>,
        params: &BTreeMap<String, f64>,
        coords: &HashMap<&str, usize>,
        fns: &HashMap<&str, usize>,
        functions: &[Function],
        n: usize,
    ) -> Option<Body> {
        let s = &b.item;
        let p = &b.path;
        let mass = self.num(&s.mass, &format!("{p}.mass"), params);
        let is_tree = matches!(s.joint, spec::JointSpec::Tree { .. });
        // A massless tree link is fine where its joint carries mass further
        // out (URDF `world` links, frames on fixed joints): checked per joint.
        if mass.is_finite() && (mass < 0.0 || mass == 0.0 && !is_tree) {
            let hint = if mass == 0.0 {
                "massless bodies make the mass matrix singular: give the mass in kg, or attach the elements to a neighbouring body"
            } else {
                "a mass is positive: check the sign (ferrovia uses kg)"
            };
            self.push(
                Diagnostic::error(
                    format!("{p}.mass"),
                    format!("body `{}` has mass {mass} kg", s.name),
                )
                .expected("a mass > 0 kg")
                .hint(hint),
            );
        }
        let i = &s.inertia;
        let ip = format!("{p}.inertia");
        let ixx = self.num(&i.ixx, &format!("{ip}.ixx"), params);
        let iyy = self.num(&i.iyy, &format!("{ip}.iyy"), params);
        let izz = self.num(&i.izz, &format!("{ip}.izz"), params);
        let ixy = self.num(&i.ixy, &format!("{ip}.ixy"), params);
        let ixz = self.num(&i.ixz, &format!("{ip}.ixz"), params);
        let iyz = self.num(&i.iyz, &format!("{ip}.iyz"), params);
        let inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        let mut cg = self.vec3(&s.cg, &format!("{p}.cg"), params);
        if !is_tree {
            // A tree body's cg is in its link frame; instances offset the root's origin.
            for (c, o) in cg.iter_mut().zip(b.offset) {
                *c += o;
            }
        }
        let mut points = BTreeMap::new();
        for (name, v) in &s.points {
            points.insert(
                name.clone(),
                self.vec3(v, &format!("{p}.points.{name}"), params),
            );
        }
        let joint = self.joint(
            &s.joint,
            &s.name,
            &format!("{p}.joint"),
            params,
            coords,
            fns,
            functions,
            n,
        )?;
        let n_used = joint.coordinates(n).len();
        if n_used > limits::MAX_BODY_COORDINATES {
            self.push(
                Diagnostic::error(
                    format!("{p}.joint"),
                    format!("the joint of body `{}` depends on {n_used} coordinates", s.name),
                )
                .expected(format!(
                    "a map of at most {} coordinates (MAX_BODY_COORDINATES)",
                    limits::MAX_BODY_COORDINATES
                ))
                .hint("a body moves with a few coordinates; a long sum of coordinates belongs in several bodies or elements"),
            );
        }
        // Rotational inertia matters only along rotations the joint has.
        if inertia.iter().flatten().all(|x| x.is_finite()) {
            self.check_inertia(&inertia, &joint, &s.name, &ip);
        }
        // A NaN here was reported where it came from (or comes from a
        // poisoned parameter): the body stays, so that the elements on it
        // are still checked, and the model is refused for that error.
        Some(Body {
            name: s.name.clone(),
            mass,
            inertia,
            cg,
            points,
            joint,
            tree: None,
        })
    }

    pub(super) fn check_inertia(
        &mut self,
        inertia: &[[f64; 3]; 3],
        joint: &Joint,
        name: &str,
        path: &str,
    ) {
        let rotates = joint.kind != JointKind::Tree
            && joint.u[3..].iter().any(|e| e.as_constant() != Some(0.0));
        let eig = symmetric_eigenvalues(inertia);
        let all_zero = inertia.iter().flatten().all(|x| *x == 0.0);
        if all_zero {
            if rotates {
                self.push(
                    Diagnostic::error(path, format!("body `{name}` rotates but has no inertia"))
                        .expected("an inertia tensor with positive principal moments")
                        .hint("give ixx, iyy, izz in kg m^2 about the centre of gravity"),
                );
            }
            return;
        }
        let [a, b, c] = eig;
        let g = |x: f64| sig4(x);
        let fmt = format!("principal moments {}, {}, {} kg m^2", g(a), g(b), g(c));
        let tol = 1e-9 * c.abs().max(1.0);
        if a < -tol {
            self.push(
                Diagnostic::error(path, format!("inertia tensor of body `{name}` is not positive definite: {fmt}"))
                    .expected("three positive principal moments")
                    .hint("the products of inertia ixy, ixz, iyz are too large for the moments ixx, iyy, izz: check their values and signs (ferrovia uses kg m^2 about the centre of gravity)"),
            );
        } else if a + b < c - tol && joint.kind == JointKind::Tree {
            // Published robot models break it (Allegro fingertips); peers accept them.
            self.push(
                Diagnostic::warning(path, format!("inertia tensor of body `{name}` violates the triangle inequality: {fmt}, and {} + {} < {}", g(a), g(b), g(c)))
                    .expected("each principal moment at most the sum of the other two")
                    .hint("no rigid body has such moments: check the source of the data; the dynamics are computed as given"),
            );
        } else if a + b < c - tol {
            self.push(
                Diagnostic::error(path, format!("inertia tensor of body `{name}` violates the triangle inequality: {fmt}, and {} + {} < {}", g(a), g(b), g(c)))
                    .expected("each principal moment at most the sum of the other two")
                    .hint("no rigid body has such moments; in a planar model give the unused moments a plausible value, e.g. all equal to the one that matters"),
            );
        } else if a <= 0.0 && rotates {
            // Semi-definite is fine for a body that never rotates about that axis.
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn joint(
        &mut self,
        j: &spec::JointSpec,
        body: &str,
        path: &str,
        params: &BTreeMap<String, f64>,
        coords: &HashMap<&str, usize>,
        fns: &HashMap<&str, usize>,
        functions: &[Function],
        n: usize,
    ) -> Option<Joint> {
        use spec::JointSpec as J;
        let zero = || Expr::constant(0.0);
        let var = |name: &str| coords.get(name).map(|&i| Expr::var(i));
        let mut u = [zero(), zero(), zero(), zero(), zero(), zero()];
        let kind = match j {
            J::Fixed => JointKind::Fixed,
            J::Prismatic { axis, coordinate } | J::Revolute { axis, coordinate } => {
                let rev = matches!(j, J::Revolute { .. });
                let mut a = self.vec3(axis, &format!("{path}.axis"), params);
                let mut norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if norm.is_nan() {
                    // Reported where it came from: a stand-in axis keeps the
                    // coordinate and the checks after it (the model is refused).
                    (a, norm) = ([1.0, 0.0, 0.0], 1.0);
                }
                if norm <= 0.0 {
                    self.push(
                        Diagnostic::error(format!("{path}.axis"), "joint axis has zero length")
                            .expected("a non-zero direction such as [0, 0, 1]"),
                    );
                    return None;
                }
                let default = if rev {
                    format!("{body}.angle")
                } else {
                    format!("{body}.s")
                };
                let c = coordinate.clone().unwrap_or(default);
                var(&c)?;
                let off = if rev { 3 } else { 0 };
                let qi = *coords.get(c.as_str())?;
                for k in 0..3 {
                    u[off + k] = scaled_var(qi, a[k] / norm);
                }
                if rev {
                    JointKind::Revolute
                } else {
                    JointKind::Prismatic
                }
            }
            J::Planar => {
                u[0] = var(&format!("{body}.x"))?;
                u[2] = var(&format!("{body}.z"))?;
                u[4] = var(&format!("{body}.ry"))?;
                JointKind::Planar
            }
            J::Spatial => {
                for (k, d) in DOFS.iter().enumerate() {
                    u[k] = var(&format!("{body}.{d}"))?;
                }
                JointKind::Spatial
            }
            J::Map {
                x,
                y,
                z,
                rx,
                ry,
                rz,
            } => {
                let comps = [x, y, z, rx, ry, rz];
                let mut ok = true;
                for (k, c) in comps.iter().enumerate() {
                    let Some(v) = c else { continue };
                    let p = format!("{path}.{}", DOFS[k]);
                    match self.kinematic_expr(v, &p, params, coords, fns, functions, n) {
                        Some(e) => u[k] = e,
                        None => ok = false,
                    }
                }
                if !ok {
                    return None;
                }
                JointKind::Map
            }
            // Its modes are compiled with the coordinates (`Cx::modal_rail`).
            J::ModalRail(_) => JointKind::ModalRail,
            // Resolved after all bodies are known (`Cx::tree_joints`).
            J::Tree { .. } => JointKind::Tree,
        };
        Some(Joint { kind, u })
    }

    /// Compiles an expression of coordinates (slots 0..n), `t` (slot n), parameters and functions,
    /// and proves it can be differentiated twice (Jacobians and J'q' terms need it).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn kinematic_expr(
        &mut self,
        v: &Value,
        path: &str,
        params: &BTreeMap<String, f64>,
        coords: &HashMap<&str, usize>,
        fns: &HashMap<&str, usize>,
        functions: &[Function],
        n: usize,
    ) -> Option<Expr> {
        let ast = self.parse_value(v, path)?;
        let resolve_var = |name: &str| {
            if let Some(&i) = coords.get(name) {
                Some(Symbol::Var(i))
            } else if name == "t" {
                Some(Symbol::Var(n))
            } else {
                params.get(name).map(|x| Symbol::Const(*x))
            }
        };
        let resolve_fn = |name: &str| {
            fns.get(name).map(|&id| UserFn {
                id,
                max_order: functions[id].kind.max_order(),
                arity: functions[id].kind.arity(),
            })
        };
        match Expr::compile(&ast, &resolve_var, &resolve_fn) {
            Ok(e) => {
                // Two derivatives along every slot must exist.
                for s in e.slots() {
                    let d1 = match e.derivative(s) {
                        Ok(d) => d,
                        Err(err) => {
                            self.push(Diagnostic::error(path, format!("cannot differentiate: {err}")).hint("kinematic maps need functions with two derivatives (harmonic, expression profiles)"));
                            return None;
                        }
                    };
                    for s2 in d1.slots() {
                        if let Err(err) = d1.derivative(s2) {
                            self.push(Diagnostic::error(path, format!("cannot differentiate twice: {err}")).hint("kinematic maps need functions with two derivatives (harmonic, expression profiles)"));
                            return None;
                        }
                    }
                }
                Some(e)
            }
            Err(errs) => {
                let mut known: Vec<&str> = coords.keys().copied().collect();
                known.sort_unstable();
                known.extend(params.keys().map(String::as_str));
                known.push("t");
                let mut fn_names: Vec<&str> = fns.keys().copied().collect();
                fn_names.sort_unstable();
                let mut coord_names: Vec<&str> = coords.keys().copied().collect();
                coord_names.sort_unstable();
                let allowed = format!(
                    "joints may use the coordinates ({}), parameters, `t` and functions",
                    coord_names.join(", ")
                );
                for er in errs {
                    self.resolve_error(
                        &er,
                        v,
                        path,
                        "coordinate or parameter",
                        &allowed,
                        &known,
                        &fn_names,
                    );
                }
                None
            }
        }
    }
}

/// c * q_i as an expression.
pub(super) fn scaled_var(i: usize, c: f64) -> Expr {
    match ferrovia_expr::parse(&format!("{c:?} * q")) {
        Ok(ast) => Expr::compile(&ast, &|_: &str| Some(Symbol::Var(i)), &|_: &str| None)
            .unwrap_or_else(|_| Expr::var(i)),
        Err(_) => Expr::var(i),
    }
}

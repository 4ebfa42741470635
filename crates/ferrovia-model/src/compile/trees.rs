//! Tree joints (`kind: tree`, URDF robots): parents, axes, mimics, limits.

use super::*;

impl Cx<'_> {
    /// Resolves the tree joints of `bodies` (parents listed first, no cycles,
    /// origins, axes, coordinates, mimics, limits) and checks that the model
    /// does not mix them with small-displacement joints and that every moving
    /// joint carries mass. Returns whether the model is a tree model.
    pub(super) fn tree_joints(
        &mut self,
        flat: &[Flat<spec::BodySpec>],
        bodies: &mut [Body],
        names: &HashMap<String, usize>,
        coords: &HashMap<&str, usize>,
        params: &BTreeMap<String, f64>,
    ) -> bool {
        use spec::{JointSpec as J, TreeJointType as T};
        if !flat.iter().any(|b| matches!(b.item.joint, J::Tree { .. })) {
            return false;
        }
        let parent_name = |b: &spec::BodySpec| match &b.joint {
            J::Tree {
                parent: Some(p), ..
            } if p != GROUND => Some(p.clone()),
            _ => None,
        };
        let mut ok = true;
        for (i, b) in flat.iter().enumerate() {
            let path = format!("{}.joint", b.path);
            let J::Tree {
                parent,
                name,
                motion,
                origin,
                axis,
                limits,
                mimic,
                ..
            } = &b.item.joint
            else {
                self.push(
                    Diagnostic::error(format!("{path}.kind"), format!("body `{}` has a small-displacement joint in a model of tree bodies: mixing them is not supported yet", b.item.name))
                        .expected("`kind: tree`")
                        .hint("give every body of this model a tree joint (`kind: tree`, `parent`, `type`), or model the tree in a separate file"),
                );
                ok = false;
                continue;
            };
            let parent = match parent.as_deref() {
                None | Some(GROUND) => None,
                Some(p) => match names.get(p) {
                    Some(&k) if k < i => Some(k),
                    Some(&k) => {
                        // Later in the file: a cycle, or just the wrong order.
                        let mut chain = vec![b.item.name.clone()];
                        let mut at = k;
                        let mut cycle = false;
                        for _ in 0..flat.len() {
                            chain.push(flat[at].item.name.clone());
                            if at == i {
                                cycle = true;
                                break;
                            }
                            match parent_name(&flat[at].item).and_then(|n| names.get(&n).copied()) {
                                Some(next) => at = next,
                                None => break,
                            }
                        }
                        let d = if cycle {
                            Diagnostic::error(format!("{path}.parent"), format!("the parents form a cycle: {}", chain.join(" -> ")))
                                .expected("a tree: every chain of parents ends at `ground`")
                                .hint("a kinematic tree has no loops; closed chains are not supported by tree joints")
                        } else {
                            Diagnostic::error(format!("{path}.parent"), format!("parent `{p}` of body `{}` is listed after it", b.item.name))
                                .expected("a body listed earlier, or `ground`")
                                .hint(format!("move `{p}` before `{}`: parents come first, which also fixes the order of the coordinates", b.item.name))
                        };
                        self.push(d);
                        ok = false;
                        None
                    }
                    None => {
                        let hint = match closest(p, names.keys().map(String::as_str)) {
                            Some(s) => format!("did you mean `{s}`?"),
                            None => "name a body of the model, or `ground` for a root".to_string(),
                        };
                        self.push(
                            Diagnostic::error(
                                format!("{path}.parent"),
                                format!("unknown parent body `{p}`"),
                            )
                            .expected("the name of a body, or `ground`")
                            .hint(hint),
                        );
                        ok = false;
                        None
                    }
                },
            };
            let origin_xyz = self.vec3(&origin.xyz, &format!("{path}.origin.xyz"), params);
            let origin_rpy = self.vec3(&origin.rpy, &format!("{path}.origin.rpy"), params);
            let mut axis_v = [1.0, 0.0, 0.0];
            if matches!(motion, T::Revolute | T::Continuous | T::Prismatic)
                && let Some(a) = axis
            {
                let a = self.vec3(a, &format!("{path}.axis"), params);
                let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if norm.is_nan() {
                    // Reported where it came from; the default axis stands in.
                } else if norm <= 0.0 {
                    self.push(
                        Diagnostic::error(format!("{path}.axis"), "joint axis has zero length")
                            .expected("a non-zero direction such as [0, 0, 1]"),
                    );
                    ok = false;
                } else {
                    axis_v = [a[0] / norm, a[1] / norm, a[2] / norm];
                }
            }
            let created = created_coordinates(&b.item);
            let mut dofs: Vec<TreeDof> = created
                .iter()
                .filter_map(|c| coords.get(c.as_str()).map(|&k| TreeDof::Coordinate(k)))
                .collect();
            if dofs.len() != created.len() {
                ok = false;
            }
            let m_motion = tree_motion(*motion);
            if let Some(m) = mimic {
                if m_motion.dof() != 1 {
                    self.push(
                        Diagnostic::error(
                            format!("{path}.mimic"),
                            format!("a {} joint cannot mimic another joint", m_motion.name()),
                        )
                        .expected("`mimic` on a revolute, continuous or prismatic joint"),
                    );
                    ok = false;
                } else if let Some(&leader) = coords.get(m.coordinate.as_str()) {
                    dofs = vec![TreeDof::Mimic {
                        leader,
                        multiplier: self.num(
                            &m.multiplier,
                            &format!("{path}.mimic.multiplier"),
                            params,
                        ),
                        offset: self.num(&m.offset, &format!("{path}.mimic.offset"), params),
                    }];
                } else {
                    let hint = match closest(&m.coordinate, coords.keys().copied()) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "name the coordinate of a one-dof tree joint".to_string(),
                    };
                    self.push(
                        Diagnostic::error(
                            format!("{path}.mimic.coordinate"),
                            format!("unknown leader coordinate `{}`", m.coordinate),
                        )
                        .expected("the coordinate of a joint that is not itself a mimic")
                        .hint(hint),
                    );
                    ok = false;
                }
            }
            let limits = limits.as_ref().map(|l| {
                let mut get = |v: &Option<Value>, k: &str| {
                    v.as_ref()
                        .map(|v| self.num(v, &format!("{path}.limits.{k}"), params))
                };
                Limits {
                    lower: get(&l.lower, "lower"),
                    upper: get(&l.upper, "upper"),
                    effort: get(&l.effort, "effort"),
                    velocity: get(&l.velocity, "velocity"),
                }
            });
            if let Some(Limits {
                lower: Some(lo),
                upper: Some(hi),
                ..
            }) = limits
                && lo > hi
            {
                self.push(
                    Diagnostic::error(
                        format!("{path}.limits"),
                        format!("lower limit {lo} is above the upper limit {hi}"),
                    )
                    .expected("lower <= upper")
                    .hint("swap the limits, or check their signs"),
                );
            }
            let name = name.clone().unwrap_or_else(|| match m_motion {
                TreeMotion::Fixed => format!("{}.joint", b.item.name),
                _ => tree_coordinate(&b.item),
            });
            bodies[i].tree = Some(TreeJoint {
                name,
                parent,
                motion: m_motion,
                origin_xyz,
                origin_rpy,
                axis: axis_v,
                dofs,
                limits,
            });
            if parent.is_none() {
                // Instances shift the root of their tree.
                let t = bodies[i].tree.as_mut().map(|t| &mut t.origin_xyz);
                for (x, o) in t.into_iter().flatten().zip(b.offset) {
                    *x += o;
                }
            }
        }
        if !ok {
            return true;
        }
        // Every moving joint must carry mass, or M is singular: subtree sums,
        // children after parents.
        let mut carried: Vec<f64> = bodies
            .iter()
            .map(|b| b.mass + b.inertia[0][0] + b.inertia[1][1] + b.inertia[2][2])
            .collect();
        for i in (0..bodies.len()).rev() {
            if let Some(p) = bodies[i].tree.as_ref().and_then(|t| t.parent) {
                carried[p] += carried[i];
            }
        }
        for (i, b) in bodies.iter().enumerate() {
            let Some(t) = &b.tree else { continue };
            if t.motion != TreeMotion::Fixed && carried[i] <= 0.0 {
                self.push(
                    Diagnostic::error(format!("{}.mass", flat[i].path), format!("joint `{}` moves no mass: body `{}` and everything after it are massless", t.name, b.name))
                        .expected("a mass > 0 kg on this body or one of its descendants")
                        .hint("the mass matrix would be singular: give the link its mass, or make the joint fixed"),
                );
            }
        }
        true
    }

    pub(super) fn coordinate_ref(
        &mut self,
        name: &str,
        path: &str,
        coords: &HashMap<&str, usize>,
    ) -> Option<usize> {
        if let Some(&i) = coords.get(name) {
            return Some(i);
        }
        let hint = match closest(name, coords.keys().copied()) {
            Some(s) => format!("did you mean `{s}`?"),
            None => "name a generalized coordinate of the model".to_string(),
        };
        self.push(
            Diagnostic::error(path, format!("unknown coordinate `{name}`"))
                .expected("the name of a coordinate")
                .hint(hint),
        );
        None
    }
}

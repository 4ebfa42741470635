//! Validation of a read robot and its translation into the model format.
//!
//! Conventions (the crate documentation states them for users):
//! - one body per link, named after the link; one tree joint per URDF joint,
//!   named after the joint; the root link hangs from `ground` by a fixed joint;
//! - bodies, and so coordinates, in depth-first order from the root link,
//!   children in file order; one coordinate per moving joint, named after it
//!   (one angle per continuous joint); mimic joints have none;
//! - the inertial origin's rotation is applied to the inertia tensor, so the
//!   body's `cg` and `inertia` are in link axes;
//! - `<dynamics damping friction>` becomes a `joint_damping` element
//!   `JOINT.dynamics`; `<limit>` becomes the joint's `limits`.

use std::collections::HashMap;

use ferrovia_model::Diagnostic;
use ferrovia_model::compile::symmetric_eigenvalues;
use ferrovia_model::diagnostic::closest;
use ferrovia_model::spec::{
    BodySpec, Document, ElementKind, ElementSpec, InertiaSpec, JointDampingSpec, JointSpec,
    LimitsSpec, MimicSpec, OriginSpec, TreeJointType, Value,
};

use crate::xml::{Joint, Robot};

fn n(v: f64) -> Value {
    Value::Number(v)
}

fn v3(v: [f64; 3]) -> [Value; 3] {
    [n(v[0]), n(v[1]), n(v[2])]
}

/// R = Rz(yaw) Ry(pitch) Rx(roll), row-major.
pub fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// R I R^T.
fn rotate(r: &[[f64; 3]; 3], i: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut ri = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            ri[a][b] = (0..3).map(|k| r[a][k] * i[k][b]).sum();
        }
    }
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            out[a][b] = (0..3).map(|k| ri[a][k] * r[b][k]).sum();
        }
    }
    // Exactly symmetric, whatever the rounding.
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let m = 0.5 * (out[a][b] + out[b][a]);
        out[a][b] = m;
        out[b][a] = m;
    }
    out
}

/// A joint name as a coordinate name: letters, digits, `_` and `.`, starting
/// with a letter or `_` (other characters become `_`).
pub fn coordinate_name(joint: &str) -> String {
    let mut s: String = joint
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if !s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        s.insert(0, '_');
    }
    while s.ends_with('.') {
        s.pop();
        s.push('_');
    }
    s
}

fn tree_type(kind: &str) -> Option<TreeJointType> {
    Some(match kind {
        "fixed" => TreeJointType::Fixed,
        "revolute" => TreeJointType::Revolute,
        "continuous" => TreeJointType::Continuous,
        "prismatic" => TreeJointType::Prismatic,
        "planar" => TreeJointType::Planar,
        "floating" => TreeJointType::Floating,
        _ => return None,
    })
}

/// Validates the robot and translates it; problems go to `diags`.
/// `None` when an error prevents a translation.
pub fn to_document(
    robot: &Robot,
    source_name: &str,
    diags: &mut Vec<Diagnostic>,
) -> Option<Document> {
    let errors_before = diags.iter().filter(|d| d.is_error()).count();
    // Names.
    let mut links: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if let Some(&first) = links.get(l.name.as_str()) {
            let at = robot.links[first]
                .loc
                .map_or(String::new(), |l| format!(" (line {})", l.line));
            diags.push(
                Diagnostic::error(
                    format!("{}@name", l.path),
                    format!("duplicate link name `{}`", l.name),
                )
                .at(l.loc)
                .expected("a name no other link has")
                .hint(format!(
                    "the first link `{}` is {}{at}",
                    l.name, robot.links[first].path
                )),
            );
        } else {
            links.insert(&l.name, i);
        }
        if l.name == ferrovia_model::GROUND {
            diags.push(
                Diagnostic::error(
                    format!("{}@name", l.path),
                    "a link named `ground` clashes with ferrovia's fixed frame",
                )
                .at(l.loc)
                .hint("rename the link: `ground` is where the root link is attached"),
            );
        }
    }
    let mut joints: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if let Some(&first) = joints.get(j.name.as_str()) {
            let at = robot.joints[first]
                .loc
                .map_or(String::new(), |l| format!(" (line {})", l.line));
            diags.push(
                Diagnostic::error(
                    format!("{}@name", j.path),
                    format!("duplicate joint name `{}`", j.name),
                )
                .at(j.loc)
                .expected("a name no other joint has")
                .hint(format!(
                    "the first joint `{}` is {}{at}; joint names become coordinate names",
                    j.name, robot.joints[first].path
                )),
            );
        } else {
            joints.insert(&j.name, i);
        }
    }
    if robot.links.is_empty() {
        diags.push(
            Diagnostic::error("robot", "the robot has no links")
                .hint("a URDF robot needs at least one <link>"),
        );
        return None;
    }
    // Topology: each link has at most one parent joint; one root; no cycles.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let known = |name: &str| links.get(name).copied();
        let mut ends = [None, None];
        for (k, (end, what)) in [(&j.parent, "parent"), (&j.child, "child")]
            .into_iter()
            .enumerate()
        {
            match known(&end.value) {
                Some(l) => ends[k] = Some(l),
                None => {
                    let hint = match closest(&end.value, links.keys().copied()) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "name a <link> of this robot".to_string(),
                    };
                    diags.push(
                        Diagnostic::error(
                            format!("{}/{what}@link", j.path),
                            format!(
                                "joint `{}` names an unknown {what} link `{}`",
                                j.name, end.value
                            ),
                        )
                        .at(end.loc)
                        .expected("the name of a <link>")
                        .hint(hint),
                    );
                }
            }
        }
        let (Some(p), Some(c)) = (ends[0], ends[1]) else {
            continue;
        };
        if p == c {
            diags.push(
                Diagnostic::error(
                    format!("{}/child@link", j.path),
                    format!(
                        "joint `{}` connects link `{}` to itself",
                        j.name, j.child.value
                    ),
                )
                .at(j.child.loc)
                .expected("a child link other than the parent"),
            );
            continue;
        }
        if let Some(first) = parent_joint[c] {
            let fj = &robot.joints[first];
            diags.push(
                Diagnostic::error(
                    format!("{}/child@link", j.path),
                    format!(
                        "link `{}` is the child of two joints, `{}` and `{}`",
                        j.child.value, fj.name, j.name
                    ),
                )
                .at(j.child.loc)
                .expected("each link the child of at most one joint (a tree)")
                .hint("closed kinematic loops are not URDF; remove one of the joints"),
            );
            continue;
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    if roots.len() > 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&r| robot.links[r].name.as_str())
            .collect();
        let l = &robot.links[roots[1]];
        diags.push(
            Diagnostic::error(format!("{}@name", l.path), format!("the robot has {} root links: {}", roots.len(), names.join(", ")))
                .at(l.loc)
                .expected("one root link, which no joint has as its child")
                .hint("connect every link to the tree with a joint (a fixed joint for rigidly attached parts)"),
        );
    }
    // Depth-first from the root, children in file order.
    let mut order: Vec<(usize, Option<usize>)> = Vec::new(); // (link, parent joint)
    let mut seen = vec![false; robot.links.len()];
    if let Some(&root) = roots.first() {
        let mut stack = vec![(root, None)];
        while let Some((l, pj)) = stack.pop() {
            if seen[l] {
                continue;
            }
            seen[l] = true;
            order.push((l, pj));
            for &ji in children[l].iter().rev() {
                if let Some(&c) = links.get(robot.joints[ji].child.value.as_str()) {
                    stack.push((c, Some(ji)));
                }
            }
        }
    }
    // Not reached from the root although it has a parent joint: on a cycle
    // (a root is a link without a parent joint; O(1) per link).
    if let Some(l) = (0..robot.links.len()).find(|&l| !seen[l] && parent_joint[l].is_some()) {
        let link = &robot.links[l];
        let mut chain = vec![link.name.clone()];
        let mut at = l;
        for _ in 0..robot.links.len() {
            let Some(j) = parent_joint[at] else { break };
            let Some(&p) = links.get(robot.joints[j].parent.value.as_str()) else {
                break;
            };
            chain.push(robot.links[p].name.clone());
            if p == l {
                break;
            }
            at = p;
        }
        diags.push(
            Diagnostic::error(
                format!("{}@name", link.path),
                format!("the joints form a cycle: {}", chain.join(" <- ")),
            )
            .at(link.loc)
            .expected("a tree: following parents from any link reaches the root")
            .hint("closed kinematic loops are not URDF; remove one of the joints of the cycle"),
        );
    }
    // Joints: type, axis, mimic, limits.
    let mut coord: HashMap<&str, String> = HashMap::new();
    for j in &robot.joints {
        let Some(t) = tree_type(&j.kind.value) else {
            diags.push(
                Diagnostic::error(
                    format!("{}@type", j.path),
                    format!("unknown joint type `{}`", j.kind.value),
                )
                .at(j.kind.loc)
                .expected("revolute, continuous, prismatic, fixed, floating or planar")
                .hint(
                    match closest(
                        &j.kind.value,
                        [
                            "revolute",
                            "continuous",
                            "prismatic",
                            "fixed",
                            "floating",
                            "planar",
                        ],
                    ) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "URDF joint types are lower case".to_string(),
                    },
                ),
            );
            continue;
        };
        let one_dof = matches!(
            t,
            TreeJointType::Revolute | TreeJointType::Continuous | TreeJointType::Prismatic
        );
        if one_dof && j.axis.value.iter().all(|x| *x == 0.0) {
            diags.push(
                Diagnostic::error(
                    format!("{}/axis@xyz", j.path),
                    format!("joint `{}` has a zero axis", j.name),
                )
                .at(j.axis.loc)
                .expected("a non-zero direction such as `0 0 1`")
                .hint("the axis is normalised, but it must point somewhere"),
            );
        }
        if matches!(t, TreeJointType::Revolute | TreeJointType::Prismatic) {
            match &j.limit {
                None => diags.push(
                    Diagnostic::warning(j.path.clone(), format!("{} joint `{}` has no <limit>", j.kind.value, j.name))
                        .at(j.loc)
                        .hint("URDF requires <limit> on revolute and prismatic joints; the dynamics do not need it"),
                ),
                Some(l) => {
                    if let (Some(lo), Some(hi)) = (l.lower, l.upper)
                        && lo > hi
                    {
                        diags.push(
                            Diagnostic::error(format!("{}/limit", j.path), format!("joint `{}`: lower limit {lo} is above the upper limit {hi}", j.name))
                                .at(l.loc)
                                .expected("lower <= upper")
                                .hint("swap the limits, or check their signs"),
                        );
                    }
                }
            }
        }
        if t != TreeJointType::Fixed {
            let c = coordinate_name(&j.name);
            if c != j.name {
                diags.push(
                    Diagnostic::warning(format!("{}@name", j.path), format!("joint name `{}` is used as coordinate `{c}`", j.name))
                        .at(j.loc)
                        .hint("coordinate names take letters, digits, `_` and `.`; rename the joint to choose the name"),
                );
            }
            coord.insert(&j.name, c);
        }
    }
    for j in &robot.joints {
        let Some(m) = &j.mimic else { continue };
        let leader = joints
            .get(m.joint.value.as_str())
            .map(|&i| &robot.joints[i]);
        let bad = match leader {
            None => Some((
                format!(
                    "joint `{}` mimics an unknown joint `{}`",
                    j.name, m.joint.value
                ),
                match closest(&m.joint.value, joints.keys().copied()) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => "name a joint of this robot".to_string(),
                },
            )),
            Some(l) if l.name == j.name => Some((
                format!("joint `{}` mimics itself", j.name),
                "name the joint it follows".to_string(),
            )),
            Some(l) if l.mimic.is_some() => Some((
                format!(
                    "joint `{}` mimics `{}`, which is itself a mimic joint",
                    j.name, l.name
                ),
                format!(
                    "mimic the leader of `{}` directly, with the product of the multipliers",
                    l.name
                ),
            )),
            Some(l)
                if !matches!(
                    tree_type(&l.kind.value),
                    Some(
                        TreeJointType::Revolute
                            | TreeJointType::Continuous
                            | TreeJointType::Prismatic
                    )
                ) =>
            {
                Some((
                    format!(
                        "joint `{}` mimics `{}`, a {} joint",
                        j.name, l.name, l.kind.value
                    ),
                    "a mimic leader is a revolute, continuous or prismatic joint".to_string(),
                ))
            }
            Some(_) => None,
        };
        if let Some((msg, hint)) = bad {
            diags.push(
                Diagnostic::error(format!("{}/mimic@joint", j.path), msg)
                    .at(m.joint.loc)
                    .expected("the name of a one-dof joint that is not a mimic")
                    .hint(hint),
            );
        }
    }
    // Masses and inertias.
    // Centre of mass and inertia tensor in link axes, per link.
    type MassGeometry = ([f64; 3], [[f64; 3]; 3]);
    let mut inertia_of: Vec<Option<MassGeometry>> = vec![None; robot.links.len()];
    for (li, l) in robot.links.iter().enumerate() {
        let Some(i) = &l.inertial else { continue };
        let m = i.mass.value;
        if m < 0.0 {
            diags.push(
                Diagnostic::error(
                    format!("{}/inertial/mass@value", l.path),
                    format!("link `{}` has mass {m} kg", l.name),
                )
                .at(i.mass.loc)
                .expected("a mass >= 0 kg")
                .hint("a mass is positive: check the sign"),
            );
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
        let tensor = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        let e = symmetric_eigenvalues(&tensor);
        let tol = 1e-9 * e[2].abs().max(f64::MIN_POSITIVE);
        let fmt = format!(
            "principal moments {:.4e}, {:.4e}, {:.4e} kg m^2",
            e[0], e[1], e[2]
        );
        if e[0] < -tol {
            diags.push(
                Diagnostic::error(format!("{}/inertial/inertia", l.path), format!("inertia tensor of link `{}` is not positive semidefinite: {fmt}", l.name))
                    .at(i.inertia_loc)
                    .expected("principal moments >= 0")
                    .hint("the products ixy, ixz, iyz are too large for the moments, or a sign is wrong (URDF writes the tensor components, not their negatives)"),
            );
        } else if e[0] + e[1] < e[2] - tol {
            diags.push(
                Diagnostic::warning(format!("{}/inertial/inertia", l.path), format!("inertia tensor of link `{}` violates the triangle inequality: {fmt}", l.name))
                    .at(i.inertia_loc)
                    .expected("each principal moment at most the sum of the other two")
                    .hint("no rigid body has such moments: check the data; ferrovia uses them as given, as Pinocchio does"),
            );
        }
        if m > 0.0 && e[2] == 0.0 && m.is_finite() {
            // A point mass: fine for M as long as something else gives rotational inertia.
        }
        let r = rpy_matrix(i.rpy);
        let rotated = if i.rpy == [0.0; 3] {
            tensor
        } else {
            rotate(&r, &tensor)
        };
        inertia_of[li] = Some((i.xyz, rotated));
    }
    // Every moving joint must carry some mass.
    let mut carried: Vec<f64> = robot
        .links
        .iter()
        .map(|l| {
            l.inertial.as_ref().map_or(0.0, |i| {
                i.mass.value.max(0.0) + i.inertia[0] + i.inertia[3] + i.inertia[5]
            })
        })
        .collect();
    for &(l, pj) in order.iter().rev() {
        if let Some(&p) = pj.and_then(|j| links.get(robot.joints[j].parent.value.as_str())) {
            carried[p] += carried[l];
        }
    }
    for &(l, pj) in &order {
        let Some(j) = pj.map(|j| &robot.joints[j]) else {
            continue;
        };
        if j.kind.value != "fixed"
            && tree_type(&j.kind.value).is_some()
            && (carried[l].is_nan() || carried[l] <= 0.0)
        {
            diags.push(
                Diagnostic::error(j.path.clone(), format!("joint `{}` moves no mass: link `{}` and everything after it are massless", j.name, robot.links[l].name))
                    .at(j.loc)
                    .expected("an <inertial> with a mass > 0 on the child link or beyond")
                    .hint("the mass matrix would be singular: give the link its <inertial>, or make the joint fixed"),
            );
        }
    }
    if diags.iter().filter(|d| d.is_error()).count() > errors_before {
        return None;
    }

    // Translation.
    let mut bodies = Vec::with_capacity(order.len());
    let mut elements = Vec::new();
    for &(l, pj) in &order {
        let link = &robot.links[l];
        let (cg, inertia) = inertia_of[l].unwrap_or(([0.0; 3], [[0.0; 3]; 3]));
        let mass = link.inertial.as_ref().map_or(0.0, |i| i.mass.value);
        let joint = match pj.map(|j| &robot.joints[j]) {
            None => JointSpec::Tree {
                parent: None,
                name: Some(format!("{}.root", link.name)),
                motion: TreeJointType::Fixed,
                origin: OriginSpec::default(),
                axis: None,
                coordinate: None,
                limits: None,
                mimic: None,
            },
            Some(j) => tree_joint(j, robot, &links, &coord, &mut elements),
        };
        bodies.push(BodySpec {
            name: link.name.clone(),
            enabled: None,
            mass: n(mass),
            inertia: InertiaSpec {
                ixx: n(inertia[0][0]),
                iyy: n(inertia[1][1]),
                izz: n(inertia[2][2]),
                ixy: n(inertia[0][1]),
                ixz: n(inertia[0][2]),
                iyz: n(inertia[1][2]),
            },
            cg: v3(cg),
            points: Default::default(),
            joint,
        });
    }
    Some(Document {
        version: 1,
        name: robot.name.clone(),
        description: Some(format!(
            "Converted from the URDF robot `{}` ({source_name}). Tree bodies: cg and inertia in link axes; coordinates named after the joints, depth-first from the root link, children in file order.",
            robot.name
        )),
        parameters: Default::default(),
        gravity: Some([n(0.0), n(0.0), n(-9.81)]),
        coordinates: Vec::new(),
        functions: Default::default(),
        bodies,
        elements,
        templates: Default::default(),
        instances: Vec::new(),
        scenarios: Default::default(),
    })
}

fn tree_joint(
    j: &Joint,
    robot: &Robot,
    links: &HashMap<&str, usize>,
    coord: &HashMap<&str, String>,
    elements: &mut Vec<ElementSpec>,
) -> JointSpec {
    let motion = tree_type(&j.kind.value).unwrap_or(TreeJointType::Fixed);
    let one_dof = matches!(
        motion,
        TreeJointType::Revolute | TreeJointType::Continuous | TreeJointType::Prismatic
    );
    let parent = links
        .get(j.parent.value.as_str())
        .map(|&p| robot.links[p].name.clone());
    let mimic = j.mimic.as_ref().and_then(|m| {
        coord.get(m.joint.value.as_str()).map(|c| MimicSpec {
            coordinate: c.clone(),
            multiplier: n(m.multiplier),
            offset: n(m.offset),
        })
    });
    let coordinate = coord
        .get(j.name.as_str())
        .filter(|c| **c != j.name)
        .cloned();
    let c = coord.get(j.name.as_str()).cloned();
    if (j.damping != 0.0 || j.friction != 0.0)
        && one_dof
        && mimic.is_none()
        && let Some(c) = &c
    {
        elements.push(ElementSpec {
            name: format!("{}.dynamics", j.name),
            enabled: None,
            kind: ElementKind::JointDamping(JointDampingSpec {
                coordinate: c.clone().into(),
                damping: n(j.damping),
                friction: n(j.friction),
                regularisation: None,
            }),
        });
    }
    let limits = j.limit.as_ref().filter(|_| one_dof).map(|l| LimitsSpec {
        lower: l
            .lower
            .map(n)
            .filter(|_| motion != TreeJointType::Continuous),
        upper: l
            .upper
            .map(n)
            .filter(|_| motion != TreeJointType::Continuous),
        effort: l.effort.map(n),
        velocity: l.velocity.map(n),
    });
    JointSpec::Tree {
        parent,
        name: Some(j.name.clone()),
        motion,
        origin: OriginSpec {
            xyz: v3(j.xyz),
            rpy: v3(j.rpy),
        },
        axis: one_dof.then(|| v3(j.axis.value)),
        coordinate,
        limits,
        mimic,
    }
}

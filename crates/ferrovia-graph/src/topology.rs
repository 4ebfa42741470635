//! [`Topology`]: the graph of a model, its structural checks and renderings.
//!
//! Node indices: the ground is node 0, body `b` (index in `Model::bodies`)
//! is node `b + 1`. Edge weights say whether an edge is a joint coupling or a
//! force element; see the crate documentation for what each means.

use std::collections::BTreeMap;
use std::fmt::{self, Write as _};

use ferrovia_model::{GROUND, JointKind, Model, pad_right, shown_name};
use petgraph::dot::{Config, Dot};
use petgraph::graph::{EdgeReference, Graph, NodeIndex};
use petgraph::unionfind::UnionFind;
use petgraph::visit::EdgeRef;

/// A node: the ground or a body.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// The fixed reference, the (moving) track frame.
    Ground,
    Body {
        /// Index in `Model::bodies`.
        index: usize,
        name: String,
        /// kg.
        mass: f64,
        /// Coordinates (indices into q) its joint map uses, ascending.
        coordinates: Vec<usize>,
    },
}

impl Node {
    pub fn name(&self) -> &str {
        match self {
            Node::Ground => GROUND,
            Node::Body { name, .. } => name,
        }
    }
}

impl fmt::Display for Node {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An edge: a joint coupling (body -> owner of coordinates it uses, or
/// ground) or a force element (first body -> second body).
#[derive(Debug, Clone, PartialEq)]
pub enum Edge {
    Joint {
        /// The body whose joint this is (the edge's source).
        body: usize,
        kind: JointKind,
        /// To a body: the coordinates of that body the map uses. To the
        /// ground: the body's own coordinates (empty for a joint without
        /// degrees of freedom: fixed, or driven by time only). Ascending.
        coordinates: Vec<usize>,
    },
    Element {
        /// Index in `Model::elements`.
        index: usize,
        name: String,
        /// The element's kind as written in the model, e.g. `spring_damper`.
        kind: &'static str,
    },
}

impl Edge {
    pub fn is_joint(&self) -> bool {
        matches!(self, Edge::Joint { .. })
    }
}

impl fmt::Display for Edge {
    /// `joint: map` or `spring_damper primary1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Edge::Joint { kind, .. } => write!(f, "joint: {}", kind.name()),
            Edge::Element { name, kind, .. } => write!(f, "{kind} {name}"),
        }
    }
}

/// Bodies with no path to ground through joints or force elements.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct Disconnected {
    /// Body names, in file order.
    pub bodies: Vec<String>,
}

impl fmt::Display for Disconnected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = self.bodies.iter().map(|b| format!("`{b}`")).collect();
        let (subject, it, falls) = match names.len() {
            1 => (format!("body {} is", names[0]), "it", "it moves"),
            _ => (
                format!("bodies {} are", names.join(", ")),
                "them",
                "they move",
            ),
        };
        write!(
            f,
            "{subject} not connected to ground: no force element or joint ties {it} to the ground or to a body that is, so {falls} under gravity alone"
        )
    }
}

/// The topology of a validated model.
#[derive(Debug, Clone)]
pub struct Topology {
    name: String,
    /// Coordinate names, in the order of q (n).
    coordinates: Vec<String>,
    /// Gravity vector, m/s^2 (for the text listing).
    gravity: [f64; 3],
    /// Owner body of each coordinate (n); `None` only for a coordinate no joint uses.
    owners: Vec<Option<usize>>,
    graph: Graph<Node, Edge>,
}

impl Topology {
    /// Builds the graph of a model.
    ///
    /// # Panics
    /// If the model's body indices are out of range, which a model from
    /// [`ferrovia_model::compile`] never is.
    pub fn new(model: &Model) -> Topology {
        let n = model.n_coordinates();
        let used: Vec<Vec<usize>> = model
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| match &b.tree {
                // A tree joint's own coordinates (a mimic joint has none).
                Some(t) => t
                    .dofs
                    .iter()
                    .filter_map(|d| match d {
                        ferrovia_model::TreeDof::Coordinate(c) => Some(*c),
                        ferrovia_model::TreeDof::Mimic { .. } => None,
                    })
                    .collect(),
                // A flexible rail's modes; a rail point's are its rail's.
                None => model.body_coordinates(i),
            })
            .collect();
        let mut owners: Vec<Option<usize>> = vec![None; n];
        for (b, cs) in used.iter().enumerate() {
            for &c in cs {
                owners[c].get_or_insert(b);
            }
        }

        // At least one joint edge per body, one edge per two-body element.
        let mut graph = Graph::with_capacity(
            model.bodies.len() + 1,
            model.bodies.len() + model.elements.len(),
        );
        let ground = graph.add_node(Node::Ground);
        for (index, (body, coordinates)) in model.bodies.iter().zip(&used).enumerate() {
            graph.add_node(Node::Body {
                index,
                name: body.name.clone(),
                mass: body.mass,
                coordinates: coordinates.clone(),
            });
        }
        let node = |b: usize| NodeIndex::new(b + 1);

        for (b, (body, cs)) in model.bodies.iter().zip(&used).enumerate() {
            let kind = body.joint.kind;
            if let Some(t) = &body.tree {
                // A tree joint: child -> parent (or ground), like other joint edges.
                let parent = t.parent.map_or(ground, node);
                graph.add_edge(
                    node(b),
                    parent,
                    Edge::Joint {
                        body: b,
                        kind,
                        coordinates: cs.clone(),
                    },
                );
                continue;
            }
            // Borrowed coordinates grouped by owner, owners in file order.
            let mut borrowed: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
            for &c in cs {
                match owners[c] {
                    Some(o) if o != b => borrowed.entry(o).or_default().push(c),
                    _ => {}
                }
            }
            if borrowed.is_empty() {
                graph.add_edge(
                    node(b),
                    ground,
                    Edge::Joint {
                        body: b,
                        kind,
                        coordinates: cs.clone(),
                    },
                );
            }
            for (o, coordinates) in borrowed {
                graph.add_edge(
                    node(b),
                    node(o),
                    Edge::Joint {
                        body: b,
                        kind,
                        coordinates,
                    },
                );
            }
        }

        for (index, e) in model.elements.iter().enumerate() {
            let weight = Edge::Element {
                index,
                name: e.name.clone(),
                kind: e.def.kind_name(),
            };
            let ends: Vec<NodeIndex> = e
                .def
                .bodies()
                .into_iter()
                .map(|b| b.map_or(ground, node))
                .collect();
            match ends.as_slice() {
                [] => {}
                // An element on one body acts against the surroundings.
                [only] => {
                    graph.add_edge(*only, ground, weight);
                }
                [first, rest @ ..] => {
                    for &r in rest {
                        graph.add_edge(*first, r, weight.clone());
                    }
                }
            }
        }

        Topology {
            name: model.name.clone(),
            coordinates: model.coordinates.clone(),
            gravity: model.gravity,
            owners,
            graph,
        }
    }

    /// The graph: node 0 is the ground, node `b + 1` is body `b`.
    pub fn graph(&self) -> &Graph<Node, Edge> {
        &self.graph
    }

    pub fn ground(&self) -> NodeIndex {
        NodeIndex::new(0)
    }

    /// The node of body `b` (index in `Model::bodies`).
    pub fn body(&self, b: usize) -> NodeIndex {
        NodeIndex::new(b + 1)
    }

    pub fn n_bodies(&self) -> usize {
        self.graph.node_count() - 1
    }

    /// The body that owns coordinate `c`: the first body whose joint uses it.
    pub fn owner(&self, c: usize) -> Option<usize> {
        self.owners.get(c).copied().flatten()
    }

    /// Joint edges (one or more per body).
    pub fn joint_edges(&self) -> impl Iterator<Item = EdgeReference<'_, Edge>> {
        self.graph
            .edge_references()
            .filter(|e| e.weight().is_joint())
    }

    /// Force-element edges (one per element between two bodies).
    pub fn element_edges(&self) -> impl Iterator<Item = EdgeReference<'_, Edge>> {
        self.graph
            .edge_references()
            .filter(|e| !e.weight().is_joint())
    }

    /// Whether the joint edges form a tree rooted at ground: every body
    /// borrows coordinates from at most one other body.
    pub fn is_tree(&self) -> bool {
        let nodes = self.graph.node_count();
        let mut uf = UnionFind::new(nodes);
        let mut edges = 0;
        for e in self.joint_edges() {
            edges += 1;
            if !uf.union(e.source().index(), e.target().index()) {
                return false;
            }
        }
        edges + 1 == nodes
    }

    /// Independent loops of the whole graph, E - V + C (C connected
    /// components). When the joints form a tree, these are the loops closed
    /// by force elements, one per element; otherwise they include the
    /// [`kinematic_loops`](Self::kinematic_loops).
    pub fn loops(&self) -> usize {
        cyclomatic(
            self.graph.edge_count(),
            self.graph.node_count(),
            components(self, |_| true),
        )
    }

    /// Independent loops of the joint edges alone: closed by maps that use
    /// coordinates of several bodies (0 for a tree).
    pub fn kinematic_loops(&self) -> usize {
        let edges = self.joint_edges().count();
        cyclomatic(
            edges,
            self.graph.node_count(),
            components(self, Edge::is_joint),
        )
    }

    /// Bodies (indices in `Model::bodies`) with no path to ground through
    /// force elements, couplings to other bodies, or joints without degrees
    /// of freedom. A joint edge to ground that carries coordinates is a free
    /// motion, not a connection: such a body, with no element on it, falls.
    pub fn disconnected(&self) -> Vec<usize> {
        let mut uf = UnionFind::new(self.graph.node_count());
        for e in self.graph.edge_references() {
            let ties = match e.weight() {
                Edge::Element { .. } => true,
                Edge::Joint { coordinates, .. } => {
                    e.target() != self.ground() || coordinates.is_empty()
                }
            };
            if ties {
                uf.union(e.source().index(), e.target().index());
            }
        }
        let g = uf.find(self.ground().index());
        (0..self.n_bodies())
            .filter(|&b| uf.find(self.body(b).index()) != g)
            .collect()
    }

    /// `Ok` when every body is connected to ground (see [`disconnected`](Self::disconnected)).
    pub fn connected_to_ground(&self) -> Result<(), Disconnected> {
        let d = self.disconnected();
        if d.is_empty() {
            return Ok(());
        }
        Err(Disconnected {
            bodies: d
                .iter()
                .map(|&b| self.graph[self.body(b)].name().to_string())
                .collect(),
        })
    }

    /// Graphviz DOT: bodies as ellipses, ground as a box, joint edges bold
    /// (labelled `joint: KIND` and the coordinates they carry), element
    /// edges dashed (labelled `KIND NAME`). Render with `dot -Tsvg`.
    pub fn to_dot(&self) -> String {
        let node_attr = |_: &Graph<Node, Edge>, (_, node): (NodeIndex, &Node)| {
            let shape = match node {
                Node::Ground => "box",
                Node::Body { .. } => "ellipse",
            };
            format!("label = \"{}\" shape = {shape} ", dot_escape(node.name()))
        };
        let edge_attr = |_: &Graph<Node, Edge>, e: EdgeReference<'_, Edge>| match e.weight() {
            Edge::Joint { coordinates, .. } => {
                let label = match coordinates.is_empty() {
                    true => e.weight().to_string(),
                    false => format!("{}\n{}", e.weight(), self.full_names(coordinates)),
                };
                format!("label = \"{}\" style = bold ", dot_escape(&label))
            }
            Edge::Element { .. } => format!(
                "label = \"{}\" style = dashed ",
                dot_escape(&e.weight().to_string())
            ),
        };
        let dot = Dot::with_attr_getters(
            &self.graph,
            &[Config::NodeNoLabel, Config::EdgeNoLabel],
            &edge_attr,
            &node_attr,
        );
        dot.to_string()
    }

    /// A listing for a person: bodies with mass and coordinates, joint
    /// edges, elements per kind, and a summary line.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{}: {} bodies, {} coordinates",
            shown_name(&self.name),
            self.n_bodies(),
            self.coordinates.len()
        );

        // Bodies.
        let mut rows = vec![
            ["body", "mass/kg", "own coordinates", "from other bodies"]
                .map(String::from)
                .to_vec(),
        ];
        for node in self.graph.node_weights() {
            let Node::Body {
                index,
                name,
                mass,
                coordinates,
            } = node
            else {
                continue;
            };
            let own: Vec<usize> = coordinates
                .iter()
                .copied()
                .filter(|&c| self.owner(c) == Some(*index))
                .collect();
            let borrowed: Vec<String> = self
                .joint_edges()
                .filter(|e| e.source() == self.body(*index) && e.target() != self.ground())
                .filter_map(|e| match e.weight() {
                    Edge::Joint { coordinates, .. } => Some(format!(
                        "{} ({})",
                        self.names(coordinates),
                        shown_name(self.graph[e.target()].name())
                    )),
                    Edge::Element { .. } => None,
                })
                .collect();
            rows.push(vec![
                shown_name(name).into_owned(),
                format!("{mass}"),
                or_dash(self.names(&own)),
                or_dash(borrowed.join("; ")),
            ]);
        }
        out.push_str("\nbodies\n");
        table(&mut out, &rows);

        // Joint edges.
        let mut rows = vec![
            ["body", "joint", "to", "coordinates"]
                .map(String::from)
                .to_vec(),
        ];
        for e in self.joint_edges() {
            if let Edge::Joint {
                kind, coordinates, ..
            } = e.weight()
            {
                rows.push(vec![
                    shown_name(self.graph[e.source()].name()).into_owned(),
                    kind.name().to_string(),
                    shown_name(self.graph[e.target()].name()).into_owned(),
                    or_dash(self.names(coordinates)),
                ]);
            }
        }
        out.push_str("\njoints (body -> owner of the coordinates it uses, or ground)\n");
        table(&mut out, &rows);

        // Elements per kind, kinds in order of first appearance.
        let mut kinds: Vec<(&str, Vec<Vec<String>>)> = Vec::new();
        let mut last: Option<usize> = None;
        for e in self.element_edges() {
            let Edge::Element { index, name, kind } = e.weight() else {
                continue;
            };
            let ends = format!(
                "{} - {}",
                shown_name(self.graph[e.source()].name()),
                shown_name(self.graph[e.target()].name())
            );
            let pos = match kinds.iter().position(|(k, _)| k == kind) {
                Some(pos) => pos,
                None => {
                    kinds.push((kind, Vec::new()));
                    kinds.len() - 1
                }
            };
            let rows = &mut kinds[pos].1;
            // An element on more than two bodies has several edges: one row.
            match rows.last_mut() {
                Some(row) if last == Some(*index) => {
                    row[1].push_str(&format!(", {ends}"));
                }
                _ => rows.push(vec![shown_name(name).into_owned(), ends]),
            }
            last = Some(*index);
        }
        let n_elements = kinds.iter().map(|(_, r)| r.len()).sum::<usize>();
        out.push_str("\nelements\n");
        for (kind, rows) in &kinds {
            let _ = writeln!(out, "  {kind} ({})", rows.len());
            let mut t = String::new();
            table(&mut t, rows);
            for line in t.lines() {
                let _ = writeln!(out, "  {line}");
            }
        }
        let g = self.gravity;
        let _ = writeln!(
            out,
            "  gravity on every body, g = [{}, {}, {}] m/s^2 (no edge)",
            g[0], g[1], g[2]
        );

        // Summary.
        let joint_edges = self.joint_edges().count();
        let _ = writeln!(
            out,
            "\nsummary: {} bodies, {} joints ({} joint edges), {} elements, {} loops ({} kinematic), {}",
            self.n_bodies(),
            self.n_bodies(),
            joint_edges,
            n_elements,
            self.loops(),
            self.kinematic_loops(),
            if self.is_tree() {
                "joints form a tree"
            } else {
                "joints do not form a tree"
            }
        );
        if let Err(e) = self.connected_to_ground() {
            let _ = writeln!(out, "error: {e}");
        }
        out
    }

    /// Coordinate names for DOT, in full.
    fn full_names(&self, coordinates: &[usize]) -> String {
        let names: Vec<&str> = coordinates
            .iter()
            .filter_map(|&c| self.coordinates.get(c))
            .map(String::as_str)
            .collect();
        names.join(", ")
    }

    /// Coordinate names for the text listing, long ones elided.
    fn names(&self, coordinates: &[usize]) -> String {
        let names: Vec<_> = coordinates
            .iter()
            .filter_map(|&c| self.coordinates.get(c))
            .map(|c| shown_name(c))
            .collect();
        names.join(", ")
    }
}

/// Connected components over the edges `keep` selects (all nodes counted).
fn components(t: &Topology, keep: impl Fn(&Edge) -> bool) -> usize {
    let nodes = t.graph.node_count();
    let mut uf = UnionFind::new(nodes);
    for e in t.graph.edge_references().filter(|e| keep(e.weight())) {
        uf.union(e.source().index(), e.target().index());
    }
    (0..nodes).filter(|&i| uf.find(i) == i).count()
}

fn cyclomatic(edges: usize, nodes: usize, components: usize) -> usize {
    (edges + components).saturating_sub(nodes)
}

fn or_dash(s: String) -> String {
    if s.is_empty() { "-".to_string() } else { s }
}

/// Left-aligned columns, two spaces apart, indented by two.
fn table(out: &mut String, rows: &[Vec<String>]) {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..cols)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    for r in rows {
        let mut line = String::from(" ");
        for (c, cell) in r.iter().enumerate() {
            // Padding written out: `{cell:<w$}` panics for widths above 65 535.
            line.push(' ');
            line.push_str(&pad_right(cell, widths[c]));
            line.push(' ');
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
}

fn dot_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(text: &str) -> Model {
        let loaded = ferrovia_model::load_str("test.yaml", text)
            .map_err(|r| r.render())
            .expect("parses");
        ferrovia_model::compile(&loaded, &[])
            .map_err(|r| r.render())
            .expect("valid")
            .0
    }

    /// Two masses in series on springs: a chain, one loop per spring.
    const CHAIN: &str = r#"
version: 1
name: chain
coordinates: [z1, z2]
bodies:
  - { name: a, mass: 1, joint: { kind: map, z: z1 } }
  - { name: b, mass: 2, joint: { kind: map, z: z2 } }
elements:
  - { name: lower, kind: spring_damper, first: a, second: ground, stiffness: [0, 0, 1] }
  - { name: upper, kind: spring_damper, first: b, second: a, stiffness: [0, 0, 1] }
"#;

    #[test]
    fn chain_is_a_tree_with_one_loop_per_element() {
        let t = Topology::new(&model(CHAIN));
        assert_eq!(t.graph().node_count(), 3);
        assert_eq!(t.joint_edges().count(), 2);
        assert_eq!(t.element_edges().count(), 2);
        assert!(t.is_tree());
        assert_eq!(t.kinematic_loops(), 0);
        assert_eq!(t.loops(), 2);
        assert_eq!(t.connected_to_ground(), Ok(()));
        // Both joints go to ground: each body uses only its own coordinate.
        for e in t.joint_edges() {
            assert_eq!(e.target(), t.ground());
        }
        assert_eq!(t.owner(0), Some(0));
        assert_eq!(t.owner(1), Some(1));
    }

    #[test]
    fn a_body_without_elements_is_disconnected() {
        let text = CHAIN.replace(
            "  - { name: upper, kind: spring_damper, first: b, second: a, stiffness: [0, 0, 1] }\n",
            "",
        );
        let t = Topology::new(&model(&text));
        assert_eq!(t.disconnected(), [1]);
        let err = t.connected_to_ground().expect_err("b floats");
        assert_eq!(err.bodies, ["b"]);
        assert!(
            err.to_string()
                .starts_with("body `b` is not connected to ground"),
            "{err}"
        );
        assert!(t.to_text().contains("error: body `b` is not connected"));
    }

    #[test]
    fn a_fixed_body_is_connected_and_a_coupled_body_follows_its_owner() {
        let text = r#"
version: 1
name: coupled
coordinates: [x, z]
bodies:
  - { name: base, mass: 1, joint: { kind: fixed } }
  - { name: cart, mass: 1, joint: { kind: map, x: x } }
  - { name: rider, mass: 1, joint: { kind: map, x: x, z: z } }
elements:
  - { name: spring, kind: spring_damper, first: cart, second: base, stiffness: [1, 0, 0] }
"#;
        let t = Topology::new(&model(text));
        // base -> ground (no coordinates), cart -> ground (x), rider -> cart (x).
        let joints: Vec<(usize, usize, Vec<usize>)> = t
            .joint_edges()
            .map(|e| match e.weight() {
                Edge::Joint { coordinates, .. } => {
                    (e.source().index(), e.target().index(), coordinates.clone())
                }
                Edge::Element { .. } => unreachable!(),
            })
            .collect();
        assert_eq!(joints, [(1, 0, vec![]), (2, 0, vec![0]), (3, 2, vec![0])]);
        assert!(t.is_tree());
        // rider's own z is free, but it moves with cart: connected.
        assert!(t.disconnected().is_empty());
        assert_eq!(t.loops(), 1);
    }

    #[test]
    fn a_map_using_two_bodies_closes_a_kinematic_loop() {
        let text = r#"
version: 1
name: closure
coordinates: [x, z]
bodies:
  - { name: a, mass: 1, joint: { kind: map, x: x } }
  - { name: b, mass: 1, joint: { kind: map, z: z, x: x } }
  - { name: c, mass: 1, joint: { kind: map, z: z - x } }
elements:
  - { name: s, kind: spring_damper, first: a, second: ground, stiffness: [1, 0, 1] }
"#;
        let t = Topology::new(&model(text));
        assert!(!t.is_tree());
        assert_eq!(t.joint_edges().count(), 4);
        assert_eq!(t.kinematic_loops(), 1);
        assert_eq!(t.loops(), 2);
    }

    #[test]
    fn labels() {
        let t = Topology::new(&model(CHAIN));
        let labels: Vec<String> = t.graph().edge_weights().map(ToString::to_string).collect();
        assert_eq!(
            labels,
            [
                "joint: map",
                "joint: map",
                "spring_damper lower",
                "spring_damper upper"
            ]
        );
        let dot = t.to_dot();
        assert!(dot.starts_with("digraph {"), "{dot}");
        assert!(dot.contains("label = \"ground\" shape = box"), "{dot}");
        assert!(dot.contains("label = \"joint: map\\nz1\""), "{dot}");
    }

    #[test]
    fn dot_escapes_quotes() {
        assert_eq!(dot_escape("a\"b\\c\nd"), "a\\\"b\\\\c\\nd");
    }
}

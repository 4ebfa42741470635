//! Compiled expressions: a hash-consed arena of nodes in topological order
//! (children before parents, root last). Topological order lets
//! differentiation and several queries run as plain loops, and hash-consing
//! keeps derivatives compact by sharing common subexpressions.

use std::collections::HashMap;
use std::fmt;

use crate::ast::{Ast, AstKind, AstNode, BinOp};
use crate::builtins::{self, BUILTIN_FUNCTIONS, Builtin, Fn1, Fn2};
use crate::{MAX_USER_ARITY, ResolveError, ResolveErrorKind, Span};

/// Index of a node inside an arena.
pub(crate) type Id = u32;

/// What a name means when an [`Ast`] is compiled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Symbol {
    /// A value known at compile time (a model parameter); folded in.
    Const(f64),
    /// A runtime slot, e.g. a generalized coordinate index or time:
    /// `vars[slot]` in [`Expr::eval`].
    Var(usize),
}

/// What a user function name means: a callback id, how many times it may
/// be differentiated, and its number of arguments (1, or 2 for tables such
/// as `mu(p, v)`; 2-argument functions are evaluated but not
/// differentiated).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct UserFn {
    /// Passed back to the `user` callback of [`Expr::eval`].
    pub id: usize,
    /// Highest derivative order the callback can evaluate.
    pub max_order: u8,
    /// Number of arguments, 1 ..= [`MAX_USER_ARITY`].
    pub arity: usize,
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Node {
    Const(f64),
    Var(usize),
    Neg(Id),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Pow(Id, Id),
    F1(Fn1, Id),
    F2(Fn2, Id, Id),
    /// `if c >= 0 { p } else { n }` (NaN if `c` is NaN). Needed for the
    /// derivatives of piecewise functions such as `min` and `clamp`.
    Select(Id, Id, Id),
    /// Derivative `order` of user function `id`; `args[1]` is unused for
    /// one argument.
    User {
        id: usize,
        order: u8,
        max_order: u8,
        arity: u8,
        args: [Id; 2],
    },
}

impl Node {
    /// Exact identity key (constants by bit pattern) for hash-consing.
    fn key(&self) -> [u64; 5] {
        let i = |x: Id| u64::from(x);
        match *self {
            Node::Const(v) if v.is_nan() => [0, f64::NAN.to_bits(), 0, 0, 0],
            Node::Const(v) => [0, v.to_bits(), 0, 0, 0],
            Node::Var(s) => [1, s as u64, 0, 0, 0],
            Node::Neg(a) => [2, i(a), 0, 0, 0],
            Node::Add(a, b) => [3, i(a), i(b), 0, 0],
            Node::Sub(a, b) => [4, i(a), i(b), 0, 0],
            Node::Mul(a, b) => [5, i(a), i(b), 0, 0],
            Node::Div(a, b) => [6, i(a), i(b), 0, 0],
            Node::Pow(a, b) => [7, i(a), i(b), 0, 0],
            Node::F1(f, a) => [8, f as u64, i(a), 0, 0],
            Node::F2(f, a, b) => [9, f as u64, i(a), i(b), 0],
            Node::Select(c, p, n) => [10, i(c), i(p), i(n), 0],
            Node::User {
                id,
                order,
                max_order,
                arity,
                args,
            } => [
                11,
                id as u64,
                u64::from(order) | u64::from(max_order) << 8 | u64::from(arity) << 16,
                i(args[0]),
                i(args[1]),
            ],
        }
    }

    /// Child ids (up to three) and how many there are.
    pub(crate) fn children(&self) -> ([Id; 3], usize) {
        match *self {
            Node::Const(_) | Node::Var(_) => ([0; 3], 0),
            Node::Neg(a) | Node::F1(_, a) => ([a, 0, 0], 1),
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Pow(a, b)
            | Node::F2(_, a, b) => ([a, b, 0], 2),
            Node::Select(c, p, n) => ([c, p, n], 3),
            Node::User { arity, args, .. } => ([args[0], args[1], 0], usize::from(arity)),
        }
    }

    /// Same node with every child id mapped.
    pub(crate) fn map_children(&self, f: impl Fn(Id) -> Id) -> Node {
        match *self {
            n @ (Node::Const(_) | Node::Var(_)) => n,
            Node::Neg(a) => Node::Neg(f(a)),
            Node::Add(a, b) => Node::Add(f(a), f(b)),
            Node::Sub(a, b) => Node::Sub(f(a), f(b)),
            Node::Mul(a, b) => Node::Mul(f(a), f(b)),
            Node::Div(a, b) => Node::Div(f(a), f(b)),
            Node::Pow(a, b) => Node::Pow(f(a), f(b)),
            Node::F1(g, a) => Node::F1(g, f(a)),
            Node::F2(g, a, b) => Node::F2(g, f(a), f(b)),
            Node::Select(c, p, n) => Node::Select(f(c), f(p), f(n)),
            Node::User {
                id,
                order,
                max_order,
                arity,
                args,
            } => Node::User {
                id,
                order,
                max_order,
                arity,
                args: [f(args[0]), f(args[1])],
            },
        }
    }
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}

impl Eq for Node {}

impl std::hash::Hash for Node {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

/// Compiled expression: immutable, cheap to evaluate, differentiable.
///
/// Equality compares structure only (not the names kept for display).
#[derive(Clone, Debug)]
pub struct Expr {
    /// Topological order, root last, every node reachable from the root.
    pub(crate) nodes: Vec<Node>,
    /// Source names of slots, sorted by slot, for display and errors.
    pub(crate) var_names: Vec<(usize, Box<str>)>,
    /// Source names of user functions, sorted by id.
    pub(crate) fn_names: Vec<(usize, Box<str>)>,
}

impl PartialEq for Expr {
    /// Structural equality, independent of the order of nodes in the arenas.
    fn eq(&self, other: &Self) -> bool {
        self.nodes.len() == other.nodes.len()
            && same_tree(self, other, self.root(), other.root(), &mut HashMap::new())
    }
}

/// Whether node `a` of `x` and node `b` of `y` are equal trees. Both arenas
/// are hash-consed, so equal subtrees correspond one to one: `map` remembers
/// the correspondence and keeps the comparison linear.
fn same_tree(x: &Expr, y: &Expr, a: Id, b: Id, map: &mut HashMap<Id, Id>) -> bool {
    if let Some(&m) = map.get(&a) {
        return m == b;
    }
    let (na, nb) = (x.nodes[a as usize], y.nodes[b as usize]);
    if na.map_children(|_| 0) != nb.map_children(|_| 0) {
        return false;
    }
    let ((ca, k), (cb, _)) = (na.children(), nb.children());
    for j in 0..k {
        if !same_tree(x, y, ca[j], cb[j], map) {
            return false;
        }
    }
    map.insert(a, b);
    true
}

/// Arena under construction; all simplification happens in its
/// constructors, so every expression built through it is folded.
pub(crate) struct Builder {
    nodes: Vec<Node>,
    /// Hash-consing: every node built is looked up here. A model of 1000
    /// wagons interns millions of nodes, and SipHash was a fifth of its
    /// start-up; foldhash is several times cheaper and still seeded per
    /// process.
    map: HashMap<Node, Id, foldhash::fast::RandomState>,
}

impl Builder {
    pub(crate) fn new() -> Self {
        Builder {
            nodes: Vec::new(),
            map: HashMap::default(),
        }
    }

    /// Builder pre-filled with `e`'s nodes, at the same ids; returns the
    /// id of `e`'s root.
    pub(crate) fn from_expr(e: &Expr) -> (Self, Id) {
        let mut b = Builder::new();
        let root = b.import(e);
        (b, root)
    }

    /// Copies `e` into this arena; returns the id of its root.
    pub(crate) fn import(&mut self, e: &Expr) -> Id {
        let mut ids: Vec<Id> = Vec::with_capacity(e.nodes.len());
        for n in &e.nodes {
            let mapped = n.map_children(|c| ids[c as usize]);
            ids.push(self.intern(mapped));
        }
        *ids.last().expect("an Expr has at least one node")
    }

    /// Copies `e` into this arena with each `Var(slot)` replaced by
    /// `vars(slot)` (a `Var` left as is where it gives None).
    pub(crate) fn import_with(&mut self, e: &Expr, vars: &dyn Fn(usize) -> Option<Id>) -> Id {
        let mut ids: Vec<Id> = Vec::with_capacity(e.nodes.len());
        for n in &e.nodes {
            let id = match *n {
                Node::Var(s) => match vars(s) {
                    Some(id) => id,
                    None => self.intern(*n),
                },
                _ => {
                    let mapped = n.map_children(|c| ids[c as usize]);
                    self.intern(mapped)
                }
            };
            ids.push(id);
        }
        *ids.last().expect("an Expr has at least one node")
    }

    pub(crate) fn node(&self, id: Id) -> Node {
        self.nodes[id as usize]
    }

    /// The arena in topological order (children before parents).
    pub(crate) fn into_nodes(self) -> Vec<Node> {
        self.nodes
    }

    fn intern(&mut self, n: Node) -> Id {
        if let Some(&id) = self.map.get(&n) {
            return id;
        }
        let id = Id::try_from(self.nodes.len()).expect("expression arena exceeds u32 nodes");
        self.nodes.push(n);
        self.map.insert(n, id);
        id
    }

    pub(crate) fn value(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(v) => Some(v),
            _ => None,
        }
    }

    pub(crate) fn is(&self, id: Id, v: f64) -> bool {
        self.value(id) == Some(v)
    }

    pub(crate) fn konst(&mut self, v: f64) -> Id {
        // One NaN, whatever its payload, so NaN constants compare equal.
        let v = if v.is_nan() { f64::NAN } else { v };
        self.intern(Node::Const(v))
    }

    pub(crate) fn var(&mut self, slot: usize) -> Id {
        self.intern(Node::Var(slot))
    }

    pub(crate) fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(v) => self.konst(-v),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            Node::Mul(c, x) if self.value(c).is_some() => {
                let c = -self.value(c).unwrap_or_default();
                let c = self.konst(c);
                self.mul(c, x)
            }
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub(crate) fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.konst(x + y),
            _ if self.is(a, 0.0) => b,
            _ if self.is(b, 0.0) => a,
            _ if a == b => {
                let two = self.konst(2.0);
                self.mul(two, a)
            }
            (Node::Neg(x), _) => self.sub(b, x),
            (_, Node::Neg(y)) => self.sub(a, y),
            _ => self.intern(Node::Add(a, b)),
        }
    }

    pub(crate) fn sub(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.konst(x - y),
            _ if self.is(b, 0.0) => a,
            _ if self.is(a, 0.0) => self.neg(b),
            _ if a == b => self.konst(0.0),
            (_, Node::Neg(y)) => self.add(a, y),
            (Node::Neg(x), _) => {
                let s = self.add(x, b);
                self.neg(s)
            }
            _ => self.intern(Node::Sub(a, b)),
        }
    }

    pub(crate) fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.konst(x * y),
            _ if self.is(a, 0.0) || self.is(b, 0.0) => self.konst(0.0),
            _ if self.is(a, 1.0) => b,
            _ if self.is(b, 1.0) => a,
            _ if self.is(a, -1.0) => self.neg(b),
            _ if self.is(b, -1.0) => self.neg(a),
            // Constants go left, so that c1 * (c2 * x) folds to (c1 c2) * x.
            (_, Node::Const(_)) => self.mul(b, a),
            (Node::Const(x), Node::Mul(c, y)) if self.value(c).is_some() => {
                let k = self.konst(x * self.value(c).unwrap_or_default());
                self.mul(k, y)
            }
            (Node::Const(x), Node::Neg(y)) => {
                let k = self.konst(-x);
                self.mul(k, y)
            }
            (Node::Const(_), _) => self.intern(Node::Mul(a, b)),
            // Coefficients float to the front: x * (c * y) -> c * (x * y).
            (Node::Mul(c, x), _) if self.value(c).is_some() => {
                let m = self.mul(x, b);
                self.mul(c, m)
            }
            (_, Node::Mul(c, y)) if self.value(c).is_some() => {
                let m = self.mul(a, y);
                self.mul(c, m)
            }
            (Node::Neg(x), _) => {
                let m = self.mul(x, b);
                self.neg(m)
            }
            (_, Node::Neg(y)) => {
                let m = self.mul(a, y);
                self.neg(m)
            }
            _ => self.intern(Node::Mul(a, b)),
        }
    }

    pub(crate) fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.konst(x / y),
            _ if self.is(a, 0.0) => self.konst(0.0),
            _ if self.is(b, 1.0) => a,
            _ if self.is(b, -1.0) => self.neg(a),
            (Node::Neg(x), _) => {
                let d = self.div(x, b);
                self.neg(d)
            }
            (_, Node::Neg(y)) => {
                let d = self.div(a, y);
                self.neg(d)
            }
            _ => self.intern(Node::Div(a, b)),
        }
    }

    pub(crate) fn pow(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.konst(x.powf(y)),
            _ if self.is(b, 0.0) => self.konst(1.0),
            _ if self.is(b, 1.0) => a,
            _ if self.is(a, 1.0) => self.konst(1.0),
            _ => self.intern(Node::Pow(a, b)),
        }
    }

    pub(crate) fn powi(&mut self, a: Id, n: i32) -> Id {
        let n = self.konst(f64::from(n));
        self.pow(a, n)
    }

    pub(crate) fn f1(&mut self, f: Fn1, a: Id) -> Id {
        match self.node(a) {
            Node::Const(x) => self.konst(f.eval(x)),
            Node::Neg(x) if f == Fn1::Abs => self.f1(Fn1::Abs, x),
            Node::F1(Fn1::Abs, _) if f == Fn1::Abs => a,
            _ => self.intern(Node::F1(f, a)),
        }
    }

    pub(crate) fn f2(&mut self, f: Fn2, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.konst(f.eval(x, y)),
            _ if a == b && matches!(f, Fn2::Min | Fn2::Max) => a,
            _ => self.intern(Node::F2(f, a, b)),
        }
    }

    pub(crate) fn select(&mut self, c: Id, p: Id, n: Id) -> Id {
        match self.node(c) {
            Node::Const(v) if v >= 0.0 => p,
            Node::Const(v) if v < 0.0 => n,
            Node::Const(_) => self.konst(f64::NAN),
            _ if p == n => p,
            _ => self.intern(Node::Select(c, p, n)),
        }
    }

    pub(crate) fn user(&mut self, f: UserFn, order: u8, args: [Id; 2]) -> Id {
        self.intern(Node::User {
            id: f.id,
            order,
            max_order: f.max_order,
            arity: u8::try_from(f.arity).unwrap_or(u8::MAX),
            args,
        })
    }

    /// Keeps only the nodes reachable from `root` (in their topological
    /// order) and the names they still use.
    pub(crate) fn finish(
        self,
        root: Id,
        var_names: &[(usize, Box<str>)],
        fn_names: &[(usize, Box<str>)],
    ) -> Expr {
        let root = root as usize;
        let mut live = vec![false; root + 1];
        live[root] = true;
        for i in (0..=root).rev() {
            if live[i] {
                let (ch, n) = self.nodes[i].children();
                for &c in &ch[..n] {
                    live[c as usize] = true;
                }
            }
        }
        let mut new_id = vec![0 as Id; root + 1];
        let mut nodes = Vec::with_capacity(live.iter().filter(|l| **l).count());
        for i in 0..=root {
            if live[i] {
                new_id[i] = nodes.len() as Id;
                nodes.push(self.nodes[i].map_children(|c| new_id[c as usize]));
            }
        }
        let mut slots = Vec::new();
        let mut fns = Vec::new();
        for n in &nodes {
            match *n {
                Node::Var(s) => slots.push(s),
                Node::User { id, .. } => fns.push(id),
                _ => {}
            }
        }
        let keep = |names: &[(usize, Box<str>)], used: &[usize]| {
            let mut v: Vec<(usize, Box<str>)> = names
                .iter()
                .filter(|(k, _)| used.contains(k))
                .cloned()
                .collect();
            v.sort_by_key(|(k, _)| *k);
            v.dedup_by_key(|(k, _)| *k);
            v
        };
        Expr {
            var_names: keep(var_names, &slots),
            fn_names: keep(fn_names, &fns),
            nodes,
        }
    }
}

fn pop(vals: &mut Vec<Id>) -> Id {
    vals.pop().expect("compile stack underflow")
}

/// Resolution state while compiling an [`Ast`].
struct Compiler<'r> {
    b: Builder,
    errors: Vec<ResolveError>,
    var_names: Vec<(usize, Box<str>)>,
    fn_names: Vec<(usize, Box<str>)>,
    resolve_var: &'r dyn Fn(&str) -> Option<Symbol>,
    resolve_fn: &'r dyn Fn(&str) -> Option<UserFn>,
}

impl Compiler<'_> {
    fn error(
        &mut self,
        kind: ResolveErrorKind,
        name: &str,
        span: Span,
        message: String,
        hint: Option<String>,
    ) -> Id {
        self.errors.push(ResolveError {
            message,
            span,
            hint,
            kind,
            name: name.to_owned(),
        });
        // Placeholder so compilation can go on and report further errors.
        self.b.konst(f64::NAN)
    }

    /// Post-order walk with explicit stacks, so compiling uses little call
    /// stack whatever the shape of the tree.
    fn compile_tree(&mut self, root: &AstNode) -> Id {
        enum Task<'a> {
            Visit(&'a AstNode),
            Build(&'a AstNode),
        }
        let mut tasks = vec![Task::Visit(root)];
        let mut vals: Vec<Id> = Vec::new();
        while let Some(task) = tasks.pop() {
            match task {
                Task::Visit(n) => match &n.kind {
                    AstKind::Num(v) => vals.push(self.b.konst(*v)),
                    AstKind::Var(name) => {
                        let id = self.variable(name, n.span);
                        vals.push(id);
                    }
                    AstKind::Neg(a) => {
                        tasks.push(Task::Build(n));
                        tasks.push(Task::Visit(a));
                    }
                    AstKind::Bin(_, l, r) => {
                        tasks.push(Task::Build(n));
                        tasks.push(Task::Visit(r));
                        tasks.push(Task::Visit(l));
                    }
                    AstKind::Call { args, .. } => {
                        tasks.push(Task::Build(n));
                        tasks.extend(args.iter().rev().map(Task::Visit));
                    }
                },
                Task::Build(n) => {
                    let id = match &n.kind {
                        AstKind::Neg(_) => {
                            let a = pop(&mut vals);
                            self.b.neg(a)
                        }
                        AstKind::Bin(op, _, _) => {
                            let r = pop(&mut vals);
                            let l = pop(&mut vals);
                            match op {
                                BinOp::Add => self.b.add(l, r),
                                BinOp::Sub => self.b.sub(l, r),
                                BinOp::Mul => self.b.mul(l, r),
                                BinOp::Div => self.b.div(l, r),
                                BinOp::Pow => self.b.pow(l, r),
                            }
                        }
                        AstKind::Call {
                            name,
                            name_span,
                            args,
                        } => {
                            let ids = vals.split_off(vals.len() - args.len());
                            self.call(name, *name_span, &ids)
                        }
                        AstKind::Num(_) | AstKind::Var(_) => unreachable!("leaves are not built"),
                    };
                    vals.push(id);
                }
            }
        }
        pop(&mut vals)
    }

    fn variable(&mut self, name: &str, span: Span) -> Id {
        match (self.resolve_var)(name) {
            Some(Symbol::Const(v)) => self.b.konst(v),
            Some(Symbol::Var(slot)) => {
                if !self.var_names.iter().any(|(s, _)| *s == slot) {
                    self.var_names.push((slot, name.into()));
                }
                self.b.var(slot)
            }
            None if name == "pi" => self.b.konst(std::f64::consts::PI),
            None => {
                let is_fn = builtins::lookup(name).is_some() || (self.resolve_fn)(name).is_some();
                let hint = is_fn.then(|| format!("'{name}' is a function: call it as {name}(...)"));
                self.error(
                    ResolveErrorKind::UnknownVariable,
                    name,
                    span,
                    format!("unknown name '{name}'"),
                    hint,
                )
            }
        }
    }

    fn call(&mut self, name: &str, span: Span, args: &[Id]) -> Id {
        let n = args.len();
        let plural = |k: usize| if k == 1 { "argument" } else { "arguments" };
        // User functions first, so a model may define e.g. its own `step`.
        if let Some(f) = (self.resolve_fn)(name) {
            if f.arity == 0 || f.arity > MAX_USER_ARITY {
                return self.error(
                    ResolveErrorKind::Unsupported,
                    name,
                    span,
                    format!(
                        "user function '{name}' is declared with {} {}, \
                         but only 1 to {MAX_USER_ARITY} are supported",
                        f.arity,
                        plural(f.arity)
                    ),
                    None,
                );
            }
            if n != f.arity {
                return self.error(
                    ResolveErrorKind::WrongArity,
                    name,
                    span,
                    format!(
                        "function '{name}' takes {} {}, but {n} {} given",
                        f.arity,
                        plural(f.arity),
                        if n == 1 { "was" } else { "were" }
                    ),
                    None,
                );
            }
            if !self.fn_names.iter().any(|(id, _)| *id == f.id) {
                self.fn_names.push((f.id, name.into()));
            }
            let a = [args[0], args.get(1).copied().unwrap_or(args[0])];
            return self.b.user(f, 0, a);
        }
        let Some((builtin, usage)) = builtins::lookup(name) else {
            let hint = if (self.resolve_var)(name).is_some() {
                Some(format!(
                    "'{name}' is a variable, not a function; \
                     write '{name}*(...)' to multiply"
                ))
            } else if let Some(h) = builtins::alias_hint(name) {
                Some(h.to_owned())
            } else {
                let close = builtins::suggest(name, BUILTIN_FUNCTIONS.iter().copied());
                Some(if close.is_empty() {
                    format!("built-in functions are: {}", BUILTIN_FUNCTIONS.join(", "))
                } else {
                    let list: Vec<String> = close.iter().map(|c| format!("'{c}'")).collect();
                    format!("did you mean {}?", list.join(" or "))
                })
            };
            return self.error(
                ResolveErrorKind::UnknownFunction,
                name,
                span,
                format!("unknown function '{name}'"),
                hint,
            );
        };
        let (lo, hi) = builtin.arity();
        if n < lo || n > hi {
            let expected = if lo == hi {
                format!("{lo} {}", plural(lo))
            } else {
                format!("at least {lo} arguments")
            };
            return self.error(
                ResolveErrorKind::WrongArity,
                name,
                span,
                format!(
                    "function '{name}' takes {expected}, but {n} {} given",
                    if n == 1 { "was" } else { "were" }
                ),
                Some(format!("usage: {usage}")),
            );
        }
        match builtin {
            Builtin::F1(f) => self.b.f1(f, args[0]),
            Builtin::F2(f) => self.b.f2(f, args[0], args[1]),
            Builtin::Variadic(f) => self.balanced(f, args),
            Builtin::Clamp => {
                let lower = self.b.f2(Fn2::Max, args[0], args[1]);
                self.b.f2(Fn2::Min, lower, args[2])
            }
        }
    }

    /// `min(a, b, c, d)` as `min(min(a, b), min(c, d))`: logarithmic depth,
    /// so long argument lists cannot deepen recursion much.
    fn balanced(&mut self, f: Fn2, args: &[Id]) -> Id {
        match args {
            [a] => *a,
            _ => {
                let (l, r) = args.split_at(args.len() / 2);
                let l = self.balanced(f, l);
                let r = self.balanced(f, r);
                self.b.f2(f, l, r)
            }
        }
    }
}

impl Expr {
    /// Resolves names and folds constants.
    ///
    /// For each identifier used as a value `resolve_var` is asked first; the
    /// built-in constant `pi` applies only if it answers `None`. For each
    /// called name `resolve_fn` is asked first, then the built-ins. All
    /// errors are collected, not just the first.
    pub fn compile(
        ast: &Ast,
        resolve_var: &dyn Fn(&str) -> Option<Symbol>,
        resolve_fn: &dyn Fn(&str) -> Option<UserFn>,
    ) -> Result<Expr, Vec<ResolveError>> {
        let mut c = Compiler {
            b: Builder::new(),
            errors: Vec::new(),
            var_names: Vec::new(),
            fn_names: Vec::new(),
            resolve_var,
            resolve_fn,
        };
        let root = c.compile_tree(&ast.root);
        if !c.errors.is_empty() {
            return Err(c.errors);
        }
        Ok(c.b.finish(root, &c.var_names, &c.fn_names))
    }

    /// The constant `v`.
    pub fn constant(v: f64) -> Expr {
        Expr {
            nodes: vec![Node::Const(v)],
            var_names: Vec::new(),
            fn_names: Vec::new(),
        }
    }

    /// The runtime slot `slot` (displayed as `$slot`).
    pub fn var(slot: usize) -> Expr {
        Expr {
            nodes: vec![Node::Var(slot)],
            var_names: Vec::new(),
            fn_names: Vec::new(),
        }
    }

    /// Same as [`Expr::var`] but displayed as `name`.
    pub fn named_var(slot: usize, name: &str) -> Expr {
        Expr {
            nodes: vec![Node::Var(slot)],
            var_names: vec![(slot, name.into())],
            fn_names: Vec::new(),
        }
    }

    pub(crate) fn root(&self) -> Id {
        (self.nodes.len() - 1) as Id
    }

    /// The value if the expression folded to a constant.
    pub fn as_constant(&self) -> Option<f64> {
        match self.nodes[..] {
            [Node::Const(v)] => Some(v),
            _ => None,
        }
    }

    /// The same expression over other slots: `Var(s)` becomes
    /// `Var(slot(s))`, e.g. an expression of t alone (slot 0) moved into a
    /// tape over [q, t]. `slot` must be one-to-one on the slots used.
    ///
    /// ```
    /// use ferrovia_expr::{parse, Expr, Symbol};
    ///
    /// let vars = |n: &str| (n == "t").then_some(Symbol::Var(0));
    /// let e = Expr::compile(&parse("2*t + 1").unwrap(), &vars, &|_| None).unwrap();
    /// let moved = e.with_slots(|s| s + 3);
    /// assert_eq!(moved.slots(), vec![3]);
    /// assert_eq!(moved.eval(&[0.0, 0.0, 0.0, 2.0], &|_, _, _| 0.0), 5.0);
    /// ```
    pub fn with_slots(&self, slot: impl Fn(usize) -> usize) -> Expr {
        let nodes = self
            .nodes
            .iter()
            .map(|n| match *n {
                Node::Var(s) => Node::Var(slot(s)),
                other => other,
            })
            .collect();
        let mut var_names: Vec<(usize, Box<str>)> = self
            .var_names
            .iter()
            .map(|(s, n)| (slot(*s), n.clone()))
            .collect();
        var_names.sort_by_key(|(s, _)| *s);
        Expr {
            nodes,
            var_names,
            fn_names: self.fn_names.clone(),
        }
    }

    /// Whether `Var(slot)` occurs.
    pub fn depends_on(&self, slot: usize) -> bool {
        self.nodes
            .iter()
            .any(|n| matches!(n, Node::Var(s) if *s == slot))
    }

    /// The `Var` slots that occur, sorted, without duplicates.
    pub fn slots(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .nodes
            .iter()
            .filter_map(|n| match n {
                Node::Var(s) => Some(*s),
                _ => None,
            })
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Ids of the user functions that are called, sorted, without
    /// duplicates.
    pub fn user_functions(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .nodes
            .iter()
            .filter_map(|n| match n {
                Node::User { id, .. } => Some(*id),
                _ => None,
            })
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Number of distinct nodes (a size measure; shared subexpressions
    /// count once). Also the buffer length [`Expr::eval_with_buffer`] needs.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Height of the expression tree (a leaf is 1): the recursion depth of
    /// [`Expr::eval`]. Parsed expressions are at most
    /// [`MAX_DEPTH`](crate::MAX_DEPTH) deep; each derivative adds a few
    /// levels per level. [`Expr::eval_with_buffer`] does not recurse.
    pub fn depth(&self) -> usize {
        let mut h = vec![0usize; self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            let (ch, k) = n.children();
            h[i] = 1 + ch[..k].iter().map(|&c| h[c as usize]).max().unwrap_or(0);
        }
        h.last().copied().unwrap_or(0)
    }

    /// Evaluates the expression. `vars[slot]` is the value of each `Var`;
    /// `user(id, order, args)` must return derivative `order` of user
    /// function `id` at `args`. Does not allocate, so it is safe in a
    /// real-time loop.
    ///
    /// # Panics
    /// If a slot is out of range of `vars`.
    pub fn eval(&self, vars: &[f64], user: &dyn Fn(usize, u8, &[f64]) -> f64) -> f64 {
        self.eval_node(self.root(), vars, user)
    }

    // Recursion depth is the depth of the tree; kept free of closures and
    // large locals so that each level costs little stack even unoptimized.
    fn eval_node(&self, id: Id, vars: &[f64], user: &dyn Fn(usize, u8, &[f64]) -> f64) -> f64 {
        match self.nodes[id as usize] {
            Node::Const(v) => v,
            Node::Var(s) => vars[s],
            Node::Neg(a) => -self.eval_node(a, vars, user),
            Node::Add(a, b) => self.eval_node(a, vars, user) + self.eval_node(b, vars, user),
            Node::Sub(a, b) => self.eval_node(a, vars, user) - self.eval_node(b, vars, user),
            Node::Mul(a, b) => self.eval_node(a, vars, user) * self.eval_node(b, vars, user),
            Node::Div(a, b) => self.eval_node(a, vars, user) / self.eval_node(b, vars, user),
            Node::Pow(a, b) => self
                .eval_node(a, vars, user)
                .powf(self.eval_node(b, vars, user)),
            Node::F1(f, a) => f.eval(self.eval_node(a, vars, user)),
            Node::F2(f, a, b) => {
                f.eval(self.eval_node(a, vars, user), self.eval_node(b, vars, user))
            }
            Node::Select(c, p, n) => {
                let c = self.eval_node(c, vars, user);
                if c >= 0.0 {
                    self.eval_node(p, vars, user)
                } else if c < 0.0 {
                    self.eval_node(n, vars, user)
                } else {
                    f64::NAN
                }
            }
            Node::User {
                id,
                order,
                arity,
                args,
                ..
            } => {
                let x0 = self.eval_node(args[0], vars, user);
                let x1 = if arity > 1 {
                    self.eval_node(args[1], vars, user)
                } else {
                    0.0
                };
                user(id, order, &[x0, x1][..usize::from(arity)])
            }
        }
    }

    /// Evaluates every node once, in order, into `buf` (length at least
    /// [`Expr::node_count`]): faster than [`Expr::eval`] when derivatives
    /// share many subexpressions. Does not allocate.
    ///
    /// Unlike `eval`, both branches of piecewise functions are evaluated
    /// (results are the same).
    ///
    /// # Panics
    /// If `buf` is too short or a slot is out of range of `vars`.
    pub fn eval_with_buffer(
        &self,
        vars: &[f64],
        user: &dyn Fn(usize, u8, &[f64]) -> f64,
        buf: &mut [f64],
    ) -> f64 {
        let buf = &mut buf[..self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            let v = |c: Id| buf[c as usize];
            let r = match *n {
                Node::Const(x) => x,
                Node::Var(s) => vars[s],
                Node::Neg(a) => -v(a),
                Node::Add(a, b) => v(a) + v(b),
                Node::Sub(a, b) => v(a) - v(b),
                Node::Mul(a, b) => v(a) * v(b),
                Node::Div(a, b) => v(a) / v(b),
                Node::Pow(a, b) => v(a).powf(v(b)),
                Node::F1(f, a) => f.eval(v(a)),
                Node::F2(f, a, b) => f.eval(v(a), v(b)),
                Node::Select(c, p, n) => {
                    let c = v(c);
                    if c >= 0.0 {
                        v(p)
                    } else if c < 0.0 {
                        v(n)
                    } else {
                        f64::NAN
                    }
                }
                Node::User {
                    id,
                    order,
                    arity,
                    args,
                    ..
                } => {
                    let x = [v(args[0]), if arity > 1 { v(args[1]) } else { 0.0 }];
                    user(id, order, &x[..usize::from(arity)])
                }
            };
            buf[i] = r;
        }
        buf[buf.len() - 1]
    }

    /// The value of an expression without `Var`s and user functions (a
    /// parameter expression); `None` otherwise.
    pub fn eval_const(&self) -> Option<f64> {
        if self
            .nodes
            .iter()
            .any(|n| matches!(n, Node::Var(_) | Node::User { .. }))
        {
            return None;
        }
        Some(self.eval(&[], &|_, _, _| f64::NAN))
    }

    pub(crate) fn fn_name(&self, id: usize) -> String {
        match self.fn_names.binary_search_by_key(&id, |(k, _)| *k) {
            Ok(i) => self.fn_names[i].1.to_string(),
            Err(_) => format!("$f{id}"),
        }
    }

    fn var_name(&self, slot: usize) -> Option<&str> {
        self.var_names
            .binary_search_by_key(&slot, |(k, _)| *k)
            .ok()
            .map(|i| &*self.var_names[i].1)
    }

    /// Writes the tree with an explicit stack: derivatives can be deep, and
    /// debug output must not be what overflows the call stack.
    fn write(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        enum Task {
            Node(Id, bool),
            Text(&'static str),
        }
        use Task::{Node as N, Text as T};
        let mut stack = vec![N(self.root(), true)];
        while let Some(task) = stack.pop() {
            let (id, top) = match task {
                T(s) => {
                    f.write_str(s)?;
                    continue;
                }
                N(id, top) => (id, top),
            };
            let mut bin = |stack: &mut Vec<Task>, a: Id, op: &'static str, b: Id| {
                if !top {
                    stack.push(T(")"));
                }
                stack.extend([N(b, false), T(op), N(a, false)]);
                if top { Ok(()) } else { f.write_str("(") }
            };
            match self.nodes[id as usize] {
                Node::Const(v) => fmt_num(v, top, f)?,
                Node::Var(s) => match self.var_name(s) {
                    Some(name) => f.write_str(name)?,
                    None => write!(f, "${s}")?,
                },
                Node::Neg(a) => {
                    f.write_str(if top { "-" } else { "(-" })?;
                    if !top {
                        stack.push(T(")"));
                    }
                    stack.push(N(a, false));
                }
                Node::Add(a, b) => bin(&mut stack, a, " + ", b)?,
                Node::Sub(a, b) => bin(&mut stack, a, " - ", b)?,
                Node::Mul(a, b) => bin(&mut stack, a, " * ", b)?,
                Node::Div(a, b) => bin(&mut stack, a, " / ", b)?,
                Node::Pow(a, b) => bin(&mut stack, a, " ^ ", b)?,
                Node::F1(g, a) => {
                    write!(f, "{}(", g.name())?;
                    stack.extend([T(")"), N(a, true)]);
                }
                Node::F2(g, a, b) => {
                    write!(f, "{}(", g.name())?;
                    stack.extend([T(")"), N(b, true), T(", "), N(a, true)]);
                }
                Node::Select(c, p, n) => {
                    f.write_str("select(")?;
                    stack.extend([
                        T(")"),
                        N(n, true),
                        T(", "),
                        N(p, true),
                        T(" >= 0, "),
                        N(c, true),
                    ]);
                }
                Node::User {
                    id,
                    order,
                    arity,
                    args,
                    ..
                } => {
                    f.write_str(&self.fn_name(id))?;
                    for _ in 0..order {
                        f.write_str("'")?;
                    }
                    f.write_str("(")?;
                    stack.push(T(")"));
                    if arity > 1 {
                        stack.extend([N(args[1], true), T(", ")]);
                    }
                    stack.push(N(args[0], true));
                }
            }
        }
        Ok(())
    }
}

/// Formats a number so that it re-parses to the same `f64`: shortest
/// round-trip digits, exponent form for very large or small magnitudes,
/// parentheses around negative values unless at the top, and `0 / 0`,
/// `1 / 0` for NaN and infinity (results of folding, e.g. `ln(0)`).
pub(crate) fn fmt_num(v: f64, top: bool, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    let special = match v {
        _ if v.is_nan() => Some("0 / 0"),
        f64::INFINITY => Some("1 / 0"),
        f64::NEG_INFINITY => Some("-1 / 0"),
        _ => None,
    };
    let neg = v.is_sign_negative() && !v.is_nan();
    let wrap = !top && (neg || special.is_some());
    if wrap {
        f.write_str("(")?;
    }
    if let Some(s) = special {
        f.write_str(s)?;
    } else {
        if neg {
            f.write_str("-")?;
        }
        let a = v.abs();
        if a != 0.0 && !(1e-5..1e16).contains(&a) {
            write!(f, "{a:e}")?;
        } else {
            write!(f, "{a}")?;
        }
    }
    if wrap {
        f.write_str(")")?;
    }
    Ok(())
}

/// Readable, stable form: binary operations parenthesized except at the top
/// level and in call arguments (`x * 2`, `sin(x + 1) * 2`); slots without a
/// source name print as `$slot`, user functions as `name'(..)` with one
/// prime per derivative order, and internal conditionals as
/// `select(c >= 0, a, b)`.
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write(f)
    }
}

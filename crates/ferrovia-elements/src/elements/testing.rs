//! Helpers shared by the element tests: a stage of bodies with given
//! states, and the independent check that an element's recorded law (its
//! `trace`, evaluated as a tape) is its numeric `apply`.

use ferrovia_expr::{Graph, Scalar, Sym, trace};

use crate::functions::Functions;
use crate::laws::sign::SignRegularisation;
use crate::{Context, ForceElement, Kinematics, Wrenches};

/// A stage for element tests: `n` bodies with given states.
pub struct Stage {
    pub u: Vec<[f64; 6]>,
    pub v: Vec<[f64; 6]>,
    pub w: Vec<[f64; 6]>,
    pub functions: Functions,
}

impl Stage {
    pub fn new(n: usize) -> Stage {
        Stage {
            u: vec![[0.0; 6]; n],
            v: vec![[0.0; 6]; n],
            w: vec![[0.0; 6]; n],
            functions: Functions::default(),
        }
    }

    pub fn run(&mut self, t: f64, e: &dyn crate::ForceElement) -> Vec<f64> {
        let mut out = vec![0.0; e.quantities().len()];
        for w in &mut self.w {
            *w = [0.0; 6];
        }
        let cx = Context {
            t,
            kin: Kinematics {
                u: &self.u,
                v: &self.v,
            },
            functions: &self.functions,
            signals: &[],
        };
        e.apply(&cx, &mut Wrenches { w: &mut self.w }, &mut out);
        out
    }
}

/// One evaluation point: time, body displacements and twists, and the
/// normal reaction handed to `finish` (ignored by non-reaction elements).
#[derive(Debug, Clone)]
pub struct State {
    pub t: f64,
    pub u: Vec<[f64; 6]>,
    pub v: Vec<[f64; 6]>,
    pub normal: f64,
}

/// A small seeded generator (SplitMix64): reproducible states without a
/// dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-a, a).
    pub fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.unit() - 1.0)
    }

    /// `n` bodies with displacements in [-du, du) and twists in [-dv, dv).
    pub fn state(&mut self, n: usize, du: f64, dv: f64) -> State {
        let mut six = |a: f64| -> Vec<[f64; 6]> {
            (0..n)
                .map(|_| std::array::from_fn(|_| self.sym(a)))
                .collect()
        };
        let u = six(du);
        let v = six(dv);
        State {
            t: 10.0 * self.unit(),
            u,
            v,
            normal: 1e5 * self.unit(),
        }
    }
}

/// The recorded wrenches and outputs of one element, and their graph.
pub struct Traced {
    pub graph: Graph,
    pub wrenches: Vec<[Sym; 6]>,
    pub out: Vec<Sym>,
}

/// Variable slots of a trace over `n` bodies: t, then u (6 per body), then
/// v, then the normal reaction.
fn slots(n: usize) -> (usize, usize, usize) {
    (1, 1 + 6 * n, 1 + 12 * n)
}

/// Traces `e` (and `trace_finish` for a reaction element) over `n` bodies
/// whose every state entry, the time and the normal reaction are variables.
///
/// # Panics
/// If the element refuses to be traced.
pub fn trace_element(e: &dyn ForceElement, n: usize, functions: &Functions) -> Traced {
    let (u0, v0, nr) = slots(n);
    let ((wrenches, out), graph) = trace(|| {
        let var6 = |base: usize, b: usize| std::array::from_fn(|i| Sym::var(base + 6 * b + i));
        let u: Vec<[Sym; 6]> = (0..n).map(|b| var6(u0, b)).collect();
        let v: Vec<[Sym; 6]> = (0..n).map(|b| var6(v0, b)).collect();
        let mut w = vec![[Sym::c(0.0); 6]; n];
        let mut out = vec![Sym::c(0.0); e.quantities().len()];
        let cx = Context {
            t: Sym::var(0),
            kin: Kinematics { u: &u, v: &v },
            functions,
            signals: &[],
        };
        e.trace(&cx, &mut Wrenches { w: &mut w }, &mut out)
            .expect("the element traces");
        e.trace_finish(Sym::var(nr), &mut out)
            .expect("the element's finish traces");
        (w, out)
    });
    Traced {
        graph,
        wrenches,
        out,
    }
}

#[track_caller]
fn assert_same(what: &str, traced: f64, numeric: f64) {
    let ok = traced == numeric
        || (traced.is_nan() && numeric.is_nan())
        || (traced - numeric).abs() <= 1e-13 * traced.abs().max(numeric.abs());
    assert!(ok, "{what}: traced {traced:e} != apply {numeric:e}");
}

/// The independent check of a traced law: `e` is traced once (every branch
/// recorded as a select), the graph is evaluated as a tape at each of
/// `states`, and its wrenches and outputs must equal `apply` (then `finish`)
/// at the same numbers to 1e-13 relative. Returns the outputs of `apply`
/// per state, so that a test can assert which branches its states reached.
#[track_caller]
pub fn assert_trace_matches(
    e: &dyn ForceElement,
    functions: &Functions,
    states: &[State],
) -> Vec<Vec<f64>> {
    assert!(!states.is_empty(), "no state to check");
    let n = states[0].u.len();
    let traced = trace_element(e, n, functions);
    let roots: Vec<Sym> = traced
        .wrenches
        .iter()
        .flatten()
        .chain(traced.out.iter())
        .copied()
        .collect();
    let tape = traced.graph.tape(&roots);
    let mut buf = tape.buffer::<f64>();
    let mut outs = Vec::with_capacity(states.len());
    for (k, s) in states.iter().enumerate() {
        let mut vars = vec![s.t];
        vars.extend(s.u.iter().flatten());
        vars.extend(s.v.iter().flatten());
        vars.push(s.normal);
        tape.eval(&vars, functions, &mut buf);

        let mut stage = Stage::new(n);
        stage.u.clone_from(&s.u);
        stage.v.clone_from(&s.v);
        stage.functions = functions.clone();
        let mut out = stage.run(s.t, e);
        if e.reaction().is_some() {
            e.finish(s.normal, &mut out);
        }
        for (i, &num) in stage.w.iter().flatten().enumerate() {
            let what = format!("state {k} ({s:?}): wrench {} of body {}", i % 6, i / 6);
            assert_same(&what, buf[tape.root(i)], num);
        }
        for (j, &num) in out.iter().enumerate() {
            let what = format!("state {k} ({s:?}): output `{}`", e.quantities()[j]);
            assert_same(&what, buf[tape.root(6 * n + j)], num);
        }
        outs.push(out);
    }
    outs
}

/// A model with the given named functions only, and its [`Functions`].
pub fn functions(kinds: Vec<(&str, ferrovia_model::FunctionKind)>) -> Functions {
    let model = ferrovia_model::Model {
        name: "t".into(),
        source_name: "t".into(),
        parameters: Default::default(),
        gravity: [0.0, 0.0, -9.81],
        coordinates: vec![],
        functions: kinds
            .into_iter()
            .map(|(name, kind)| ferrovia_model::Function {
                name: name.into(),
                kind,
            })
            .collect(),
        bodies: vec![],
        elements: vec![],
        rails: vec![],
        rail_points: vec![],
    };
    Functions::from_model(&model).expect("functions")
}

/// The opaque calls (id, order, arity) that `roots` depend on.
pub fn opaque_calls(graph: &Graph, roots: &[Sym]) -> Vec<(usize, u8, u8)> {
    use ferrovia_expr::GraphNode as N;
    let mut seen = std::collections::HashSet::new();
    let mut stack = roots.to_vec();
    let mut calls = Vec::new();
    while let Some(s) = stack.pop() {
        if !seen.insert(s) {
            continue;
        }
        match graph.node(s) {
            N::Const(_) | N::Var(_) => {}
            N::Neg(a) | N::Call1(_, a) => stack.push(a),
            N::Add(a, b)
            | N::Sub(a, b)
            | N::Mul(a, b)
            | N::Div(a, b)
            | N::Pow(a, b)
            | N::Call2(_, a, b) => stack.extend([a, b]),
            N::Select(c, p, n) => stack.extend([c, p, n]),
            N::User {
                id,
                order,
                arity,
                args,
            } => {
                calls.push((id, order, arity));
                stack.extend(&args[..usize::from(arity)]);
            }
        }
    }
    calls
}

/// The model's regularisation for a law's: element tests build their defs
/// from the law-library values they check against.
pub fn model_sign(s: SignRegularisation) -> ferrovia_model::Regularisation {
    match s {
        SignRegularisation::Exact => ferrovia_model::Regularisation::Exact,
        SignRegularisation::Tanh { v_eps } => ferrovia_model::Regularisation::Tanh { v_eps },
        SignRegularisation::Linear { v_eps } => ferrovia_model::Regularisation::Linear { v_eps },
    }
}

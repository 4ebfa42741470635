//! Compiled body kinematics: each displacement component u_k(q, t) with its
//! symbolic first and second partial derivatives, so that the Jacobian
//! J = du/dq and the bias acceleration J'q' + (time terms) are exact.
//!
//! Coefficients that fold to constants (every linear map) are stored as
//! numbers, so a linear model costs a multiply-add per Jacobian entry.

use ferrovia_expr::{Expr, Scalar, Tape};
use ferrovia_model::Joint;

use crate::EomError;

/// A coefficient: a folded constant, or the value of an expression in the
/// system's [`ferrovia_expr::Tape`] (its slot in the tape's buffer).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Coef {
    Const(f64),
    Slot(usize),
}

impl Coef {
    /// A constant, or the next expression of `exprs` (its index until
    /// [`BodyKinematics::bind`] maps it to the tape slot).
    fn new(e: Expr, exprs: &mut Vec<Expr>) -> Coef {
        match e.as_constant() {
            Some(c) => Coef::Const(c),
            None => {
                exprs.push(e);
                Coef::Slot(exprs.len() - 1)
            }
        }
    }
}

/// One displacement component of a body.
#[derive(Debug, Clone)]
pub(crate) struct Component {
    /// u_k, or for an affine component its constant u_k(0).
    pub value: Coef,
    /// u_k = u_k(0) + sum of d_q q_j with constant d_q and no t (every
    /// linear map): evaluated from `d_q` with q, so it takes no tape slot.
    pub affine: bool,
    /// (local coordinate index, du/dq_j), non-zero only.
    pub d_q: Vec<(usize, Coef)>,
    pub d_t: Option<Coef>,
    /// (j, l, d2u/dq_j dq_l) over ordered pairs, non-zero only.
    pub d_qq: Vec<(usize, usize, Coef)>,
    /// (j, d2u/dq_j dt), non-zero only.
    pub d_qt: Vec<(usize, Coef)>,
    pub d_tt: Option<Coef>,
}

/// Kinematics of one body in its local coordinate pattern.
#[derive(Debug, Clone)]
pub(crate) struct BodyKinematics {
    /// Global indices of the coordinates the body moves with, ascending (m_b entries).
    pub coords: Vec<usize>,
    terms: Box<[Term]>,
}

/// Local coordinate indices of a [`Term`] are bytes (16-byte terms); the
/// model compiler refuses larger maps with a located diagnostic.
const MAX_BODY_COORDINATES: usize = ferrovia_model::limits::MAX_BODY_COORDINATES;
const _: () = assert!(MAX_BODY_COORDINATES <= 256);

/// What a [`Term`] contributes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Value,
    Dq,
    /// Of an affine component: adds to u as well as to v.
    DqAffine,
    Dt,
    Dqq,
    Dqt,
    Dtt,
}

/// One non-zero coefficient of a component, 16 bytes: `slot` is the tape
/// slot, or u32::MAX for the constant `c`.
#[derive(Debug, Clone, Copy)]
struct Term {
    c: f64,
    slot: u32,
    kind: Kind,
    k: u8,
    j: u8,
    l: u8,
}

/// A [`Term`]'s coefficient bits, slot, kind and indices.
type TermBits = (u64, u32, [u8; 4]);

impl Term {
    fn new(kind: Kind, k: usize, j: usize, l: usize, coef: Coef) -> Term {
        let (c, slot) = match coef {
            Coef::Const(c) => (c, u32::MAX),
            Coef::Slot(s) => (0.0, s as u32),
        };
        Term {
            c,
            slot,
            kind,
            k: k as u8,
            j: j as u8,
            l: l as u8,
        }
    }
    /// Everything the term holds, as a key for equal terms.
    fn bits(&self) -> TermBits {
        let kind = self.kind as u8;
        (self.c.to_bits(), self.slot, [kind, self.k, self.j, self.l])
    }

    #[inline]
    fn val<S: Scalar>(&self, buf: &[S]) -> S {
        if self.slot == u32::MAX {
            S::c(self.c)
        } else {
            buf[self.slot as usize]
        }
    }
}

/// The coefficient unless it folds to zero (then nothing is recorded).
fn nonzero(
    e: Result<Expr, ferrovia_expr::DiffError>,
    body: &str,
    exprs: &mut Vec<Expr>,
) -> Result<Option<Coef>, EomError> {
    let e = e.map_err(|err| EomError::Kinematics {
        body: body.to_string(),
        message: err.to_string(),
    })?;
    if e.as_constant() == Some(0.0) {
        return Ok(None);
    }
    Ok(Some(Coef::new(e, exprs)))
}

impl BodyKinematics {
    /// Compiles one body; every non-constant coefficient is appended to
    /// `exprs` for the system's tape (see [`BodyKinematics::bind`]).
    pub(crate) fn compile(
        joint: &Joint,
        body: &str,
        n: usize,
        exprs: &mut Vec<Expr>,
    ) -> Result<BodyKinematics, EomError> {
        let coords = joint.coordinates(n);
        if coords.len() > MAX_BODY_COORDINATES {
            return Err(EomError::Kinematics {
                body: body.into(),
                message: format!(
                    "the map depends on {} coordinates; a body may depend on at most {MAX_BODY_COORDINATES}",
                    coords.len()
                ),
            });
        }
        let local = |g: usize| coords.iter().position(|&c| c == g);
        let t = n;
        let mut comps: Vec<Component> = Vec::with_capacity(6);
        for u in &joint.u {
            let slots = u.slots();
            let mut d_q = Vec::new();
            let mut d_qq = Vec::new();
            let mut d_qt = Vec::new();
            for &s in slots.iter().filter(|&&s| s < n) {
                let Some(j) = local(s) else { continue };
                let d1 = u.derivative(s).map_err(|e| EomError::Kinematics {
                    body: body.into(),
                    message: e.to_string(),
                })?;
                for &s2 in d1.slots().iter() {
                    if s2 < n {
                        if let (Some(l), Some(c)) =
                            (local(s2), nonzero(d1.derivative(s2), body, exprs)?)
                        {
                            d_qq.push((j, l, c));
                        }
                    } else if s2 == t
                        && let Some(c) = nonzero(d1.derivative(t), body, exprs)?
                    {
                        d_qt.push((j, c));
                    }
                }
                if let Some(c) = nonzero(Ok(d1), body, exprs)? {
                    d_q.push((j, c));
                }
            }
            let (d_t, d_tt) = if slots.contains(&t) {
                let dt = u.derivative(t).map_err(|e| EomError::Kinematics {
                    body: body.into(),
                    message: e.to_string(),
                })?;
                let dtt = nonzero(dt.derivative(t), body, exprs)?;
                (nonzero(Ok(dt), body, exprs)?, dtt)
            } else {
                (None, None)
            };
            let affine = !slots.contains(&t)
                && d_q.iter().all(|(_, c)| matches!(c, Coef::Const(_)))
                && d_qq.is_empty();
            let at_zero = affine
                // Every slot read as the one zero (not an n + 1 vector per
                // component: that made building a large model quadratic).
                .then(|| u.with_slots(|_| 0).eval(&[0.0], &|_, _, _| f64::NAN))
                .filter(|u0| u0.is_finite());
            comps.push(Component {
                value: match at_zero {
                    Some(u0) => Coef::Const(u0),
                    None => Coef::new(u.clone(), exprs),
                },
                affine: at_zero.is_some(),
                d_q,
                d_t,
                d_qq,
                d_qt,
                d_tt,
            });
        }
        let comps: [Component; 6] = comps.try_into().map_err(|_| EomError::Kinematics {
            body: body.into(),
            message: "six components expected".into(),
        })?;
        let mut terms = Vec::new();
        for (k, c) in comps.iter().enumerate() {
            if !matches!(c.value, Coef::Const(x) if x == 0.0) {
                terms.push(Term::new(Kind::Value, k, 0, 0, c.value));
            }
            let dq = if c.affine { Kind::DqAffine } else { Kind::Dq };
            for &(j, d) in &c.d_q {
                terms.push(Term::new(dq, k, j, 0, d));
            }
            if let Some(d) = c.d_t {
                terms.push(Term::new(Kind::Dt, k, 0, 0, d));
            }
            for &(j, l, d) in &c.d_qq {
                terms.push(Term::new(Kind::Dqq, k, j, l, d));
            }
            for &(j, d) in &c.d_qt {
                terms.push(Term::new(Kind::Dqt, k, j, 0, d));
            }
            if let Some(d) = c.d_tt {
                terms.push(Term::new(Kind::Dtt, k, 0, 0, d));
            }
        }
        Ok(BodyKinematics {
            coords,
            terms: terms.into_boxed_slice(),
        })
    }

    /// Maps expression indices to the slots of `tape`, built from `exprs`,
    /// whose buffer starts at `offset` of the evaluation's tape buffer.
    pub(crate) fn bind(&mut self, tape: &Tape, offset: usize) {
        for t in self.terms.iter_mut() {
            if t.slot != u32::MAX {
                t.slot = (offset + tape.root(t.slot as usize)) as u32;
            }
        }
    }
}

/// The compiled kinematics of every body, packed into one array of terms
/// and one of coordinates that an evaluation reads in order: a body's own
/// `Vec`s were separate heap blocks, a cache line or more each, read from
/// memory once per evaluation in a model larger than the cache.
///
/// Bodies whose Jacobian is constant and equal (the same wagon, again and
/// again along a train) share its columns in the Jacobian array, and equal
/// term lists are stored once: in a model larger than the cache those stay
/// in it.
#[derive(Debug, Clone)]
pub(crate) struct Bodies {
    /// Every body's coordinates, one segment each.
    coords: Vec<usize>,
    terms: Vec<Term>,
    /// Per body, where its segments are (one read per body).
    spans: Vec<Span>,
    /// Columns of the Jacobian array (shared ones once).
    jac_len: usize,
}

/// Body b's segments of [`Bodies::coords`], of the Jacobian array and of
/// [`Bodies::terms`].
#[derive(Debug, Clone, Copy)]
struct Span {
    coords: (u32, u32),
    jac: (u32, u32),
    terms: (u32, u32),
    /// Whether the body has a bias acceleration (a map with second
    /// derivatives): the others' is zero, never written nor read.
    bias: bool,
}

impl Bodies {
    /// Packs the bodies, already bound to their tapes.
    pub(crate) fn new(bodies: &[BodyKinematics]) -> Bodies {
        let (mut coords, mut terms) = (Vec::new(), Vec::new());
        let mut spans = Vec::with_capacity(bodies.len());
        // Constant Jacobians met so far (their entries' bits) -> first column.
        let mut shared: std::collections::HashMap<Vec<u64>, u32> = Default::default();
        // Term lists met so far -> their segment: equal lists (a linear map
        // has no tape slots, the same wagon's are equal) are stored once.
        let mut lists: std::collections::HashMap<Vec<TermBits>, (u32, u32)> = Default::default();
        let mut jac_len = 0u32;
        for b in bodies {
            let c0 = coords.len() as u32;
            coords.extend_from_slice(&b.coords);
            let key = b.terms.iter().map(Term::bits).collect();
            let term_seg = *lists.entry(key).or_insert_with(|| {
                let t0 = terms.len() as u32;
                terms.extend_from_slice(&b.terms);
                (t0, terms.len() as u32)
            });
            let m = b.coords.len() as u32;
            let j0 = if constant_jacobian(&b.terms) {
                let key = constant_columns(&b.terms, b.coords.len())
                    .iter()
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect();
                *shared.entry(key).or_insert_with(|| {
                    jac_len += m;
                    jac_len - m
                })
            } else {
                jac_len += m;
                jac_len - m
            };
            spans.push(Span {
                coords: (c0, coords.len() as u32),
                jac: (j0, j0 + m),
                terms: term_seg,
                bias: b
                    .terms
                    .iter()
                    .any(|t| matches!(t.kind, Kind::Dqq | Kind::Dqt | Kind::Dtt)),
            });
        }
        Bodies {
            coords,
            terms,
            spans,
            jac_len: jac_len as usize,
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.spans.len()
    }

    /// Global indices of body b's coordinates, ascending.
    #[inline]
    pub(crate) fn coords(&self, b: usize) -> &[usize] {
        let (c0, c1) = self.spans[b].coords;
        &self.coords[c0 as usize..c1 as usize]
    }

    /// Body b's columns in the Jacobian array (see [`Bodies::initial_jacobian`]),
    /// one per coordinate; shared with the bodies of an equal constant Jacobian.
    #[inline]
    pub(crate) fn cols(&self, b: usize) -> std::ops::Range<usize> {
        let (j0, j1) = self.spans[b].jac;
        j0 as usize..j1 as usize
    }

    /// Whether body b's bias acceleration may be non-zero (see [`Bodies::eval`]).
    #[inline]
    pub(crate) fn has_bias(&self, b: usize) -> bool {
        self.spans[b].bias
    }

    fn terms(&self, b: usize) -> &[Term] {
        let (t0, t1) = self.spans[b].terms;
        &self.terms[t0 as usize..t1 as usize]
    }

    /// Whether every Jacobian entry of body b is a constant (then J^T M_b J is too).
    pub(crate) fn constant_jacobian(&self, b: usize) -> bool {
        constant_jacobian(self.terms(b))
    }

    /// The Jacobian array with its constant entries (zeros elsewhere),
    /// written once when a workspace is made; [`Bodies::eval`] writes only
    /// the others.
    pub(crate) fn initial_jacobian<S: Scalar>(&self) -> Vec<[S; 6]> {
        let mut jac = vec![[S::c(0.0); 6]; self.jac_len];
        for b in 0..self.len() {
            let constant = constant_columns(self.terms(b), self.cols(b).len());
            for (col, c) in jac[self.cols(b)].iter_mut().zip(constant) {
                *col = c.map(S::c);
            }
        }
        jac
    }

    /// Evaluates body b's u, twist v, bias a0 = d2u/dt2 at q'' = 0 (left
    /// alone, zero, without [`Bodies::has_bias`]), and
    /// its non-constant Jacobian entries jac[j][k] = du_k/dq_coords[j]
    /// (`jac` is the body's columns; the constant entries are in place
    /// since [`Bodies::initial_jacobian`]), from [q, t] and the evaluated
    /// tape buffer `buf`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval<S: Scalar>(
        &self,
        b: usize,
        q: &[S],
        buf: &[S],
        qd: &[S],
        u: &mut [S; 6],
        v: &mut [S; 6],
        bias: &mut [S; 6],
        jac: &mut [[S; 6]],
    ) {
        let zero = S::c(0.0);
        *u = [zero; 6];
        *v = [zero; 6];
        if self.has_bias(b) {
            *bias = [zero; 6];
        }
        let coords = self.coords(b);
        for t in self.terms(b) {
            let k = t.k as usize;
            match t.kind {
                Kind::Value => u[k] = t.val(buf),
                Kind::Dq => {
                    let x = if t.slot == u32::MAX {
                        S::c(t.c)
                    } else {
                        let x = buf[t.slot as usize];
                        jac[t.j as usize][k] = x;
                        x
                    };
                    v[k] += x * qd[coords[t.j as usize]];
                }
                Kind::DqAffine => {
                    let (c, j) = (S::c(t.c), coords[t.j as usize]);
                    u[k] += c * q[j];
                    v[k] += c * qd[j];
                }
                Kind::Dt => v[k] += t.val(buf),
                Kind::Dqq => {
                    bias[k] += t.val(buf) * qd[coords[t.j as usize]] * qd[coords[t.l as usize]]
                }
                Kind::Dqt => bias[k] += t.val(buf) * 2.0 * qd[coords[t.j as usize]],
                Kind::Dtt => bias[k] += t.val(buf),
            }
        }
    }
}

/// Whether no Jacobian entry of a body's terms comes from the tape.
fn constant_jacobian(terms: &[Term]) -> bool {
    terms
        .iter()
        .all(|t| t.kind != Kind::Dq || t.slot == u32::MAX)
}

/// The constant entries of a body's Jacobian columns (zeros elsewhere).
fn constant_columns(terms: &[Term], m: usize) -> Vec<[f64; 6]> {
    let mut cols = vec![[0.0; 6]; m];
    for t in terms {
        if matches!(t.kind, Kind::Dq | Kind::DqAffine) && t.slot == u32::MAX {
            cols[t.j as usize][t.k as usize] = t.c;
        }
    }
    cols
}

#[cfg(test)]
mod tests {
    use super::{Bodies, BodyKinematics};
    use ferrovia_expr::{Expr, Tape, UserFunctions};
    use ferrovia_model::{Joint, JointKind};

    struct NoUser;
    impl UserFunctions for NoUser {
        fn call(&self, _: usize, _: u8, _: &[f64]) -> f64 {
            f64::NAN
        }
    }

    /// u, v and the bias of a body whose map mixes an affine component with
    /// an offset (evaluated from its constant derivatives, no tape slot), a
    /// quadratic one and a time-dependent one, against the map's
    /// expressions and derivatives written out by hand.
    #[test]
    fn affine_components_are_their_offset_plus_the_jacobian_times_q() {
        let n = 2;
        let (q0, q1, t) = (Expr::var(0), Expr::var(1), Expr::var(n));
        let c = Expr::constant;
        let u = [
            &(&c(2.0) * &q0 - &q1) + &c(0.5),
            c(0.0),
            &q1 * &q1,
            c(0.0),
            &q0 + &(&c(0.1) * &t),
            c(-0.25),
        ];
        let joint = Joint {
            kind: JointKind::Map,
            u: u.clone(),
        };
        let mut exprs = Vec::new();
        let mut body = BodyKinematics::compile(&joint, "b", n, &mut exprs).expect("compiles");
        // The affine x and the constant component take no slot: q1^2 and
        // its derivative 2 q1 do (the second, 2, folds), and q0 + 0.1 t.
        assert_eq!(exprs.len(), 3, "{exprs:?}");
        let tape = Tape::new(&exprs.iter().collect::<Vec<_>>());
        body.bind(&tape, 0);
        let bodies = Bodies::new(&[body]);
        let (q, qd, time) = ([0.3, -1.2], [0.7, 0.4], 2.0);
        let vars = [q[0], q[1], time];
        let mut buf = tape.buffer();
        tape.eval(&vars, &NoUser, &mut buf);
        let (mut uu, mut v, mut bias) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        let mut jac = bodies.initial_jacobian::<f64>();
        bodies.eval(0, &vars, &buf, &qd, &mut uu, &mut v, &mut bias, &mut jac);
        for (k, e) in u.iter().enumerate() {
            let want = e.eval(&vars, &|_, _, _| f64::NAN);
            assert!((uu[k] - want).abs() < 1e-15, "u[{k}] = {} != {want}", uu[k]);
        }
        let v_want = [
            2.0 * qd[0] - qd[1],
            0.0,
            2.0 * q[1] * qd[1],
            0.0,
            qd[0] + 0.1,
            0.0,
        ];
        let bias_want = [0.0, 0.0, 2.0 * qd[1] * qd[1], 0.0, 0.0, 0.0];
        for k in 0..6 {
            assert!((v[k] - v_want[k]).abs() < 1e-15, "v[{k}]");
            assert!((bias[k] - bias_want[k]).abs() < 1e-15, "bias[{k}]");
        }
        assert_eq!(jac[0], [2.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        assert_eq!(jac[1], [-1.0, 0.0, 2.0 * q[1], 0.0, 0.0, 0.0]);
    }
}

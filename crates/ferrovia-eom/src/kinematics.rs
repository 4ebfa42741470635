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
    pub value: Coef,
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

/// Local coordinate indices of a [`Term`] are bytes (16-byte terms).
const MAX_BODY_COORDINATES: usize = 256;

/// What a [`Term`] contributes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Value,
    Dq,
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
            comps.push(Component {
                value: Coef::new(u.clone(), exprs),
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
            for &(j, d) in &c.d_q {
                terms.push(Term::new(Kind::Dq, k, j, 0, d));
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

    /// Whether every Jacobian entry is a constant (then J^T M_b J is too).
    pub(crate) fn constant_jacobian(&self) -> bool {
        self.terms
            .iter()
            .all(|t| t.kind != Kind::Dq || t.slot == u32::MAX)
    }

    /// Writes the constant Jacobian entries (zeros elsewhere) once, when a
    /// workspace is made; [`BodyKinematics::eval`] writes only the others.
    pub(crate) fn init_jacobian<S: Scalar>(&self, jac: &mut [[S; 6]]) {
        for col in jac.iter_mut() {
            *col = [S::c(0.0); 6];
        }
        for t in self.terms.iter() {
            if t.kind == Kind::Dq && t.slot == u32::MAX {
                jac[t.j as usize][t.k as usize] = S::c(t.c);
            }
        }
    }

    /// Evaluates u, twist v, bias a0 = d2u/dt2 at q'' = 0, and the
    /// non-constant Jacobian entries jac[j][k] = du_k/dq_coords[j] (the
    /// constant ones are in place since [`BodyKinematics::init_jacobian`]),
    /// from the evaluated tape buffer `buf`.
    #[inline]
    pub(crate) fn eval<S: Scalar>(
        &self,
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
        *bias = [zero; 6];
        for t in self.terms.iter() {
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
                    v[k] += x * qd[self.coords[t.j as usize]];
                }
                Kind::Dt => v[k] += t.val(buf),
                Kind::Dqq => {
                    bias[k] +=
                        t.val(buf) * qd[self.coords[t.j as usize]] * qd[self.coords[t.l as usize]]
                }
                Kind::Dqt => bias[k] += t.val(buf) * 2.0 * qd[self.coords[t.j as usize]],
                Kind::Dtt => bias[k] += t.val(buf),
            }
        }
    }
}

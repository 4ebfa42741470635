//! Compiled body kinematics: each displacement component u_k(q, t) with its
//! symbolic first and second partial derivatives, so that the Jacobian
//! J = du/dq and the bias acceleration J'q' + (time terms) are exact.
//!
//! Coefficients that fold to constants (every linear map) are stored as
//! numbers, so a linear model costs a multiply-add per Jacobian entry.

use ferrovia_expr::{Expr, Tape};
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

    #[inline]
    pub(crate) fn eval(&self, buf: &[f64]) -> f64 {
        match *self {
            Coef::Const(c) => c,
            Coef::Slot(s) => buf[s],
        }
    }

    fn bind(&mut self, tape: &Tape) {
        if let Coef::Slot(i) = self {
            *i = tape.root(*i);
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
    pub comps: [Component; 6],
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
        Ok(BodyKinematics { coords, comps })
    }

    /// Maps expression indices to the slots of `tape`, built from `exprs`.
    pub(crate) fn bind(&mut self, tape: &Tape) {
        for c in &mut self.comps {
            c.value.bind(tape);
            for (_, d) in &mut c.d_q {
                d.bind(tape);
            }
            for d in c.d_t.iter_mut().chain(c.d_tt.iter_mut()) {
                d.bind(tape);
            }
            for (_, _, d) in &mut c.d_qq {
                d.bind(tape);
            }
            for (_, d) in &mut c.d_qt {
                d.bind(tape);
            }
        }
    }

    /// Whether every Jacobian entry is a constant (then J^T M_b J is too).
    pub(crate) fn constant_jacobian(&self) -> bool {
        self.comps
            .iter()
            .all(|c| c.d_q.iter().all(|(_, d)| matches!(d, Coef::Const(_))))
    }

    /// Writes the constant Jacobian entries (zeros elsewhere) once, when a
    /// workspace is made; [`BodyKinematics::eval`] writes only the others.
    pub(crate) fn init_jacobian(&self, jac: &mut [[f64; 6]]) {
        for col in jac.iter_mut() {
            *col = [0.0; 6];
        }
        for (k, c) in self.comps.iter().enumerate() {
            for (j, d) in &c.d_q {
                if let Coef::Const(x) = *d {
                    jac[*j][k] = x;
                }
            }
        }
    }

    /// Evaluates u, twist v, bias a0 = d2u/dt2 at q'' = 0, and the
    /// non-constant Jacobian entries jac[j][k] = du_k/dq_coords[j] (the
    /// constant ones are in place since [`BodyKinematics::init_jacobian`]),
    /// from the evaluated tape buffer `buf`.
    #[inline]
    pub(crate) fn eval(
        &self,
        buf: &[f64],
        qd: &[f64],
        u: &mut [f64; 6],
        v: &mut [f64; 6],
        bias: &mut [f64; 6],
        jac: &mut [[f64; 6]],
    ) {
        for (k, c) in self.comps.iter().enumerate() {
            u[k] = c.value.eval(buf);
            let mut vel = 0.0;
            for (j, d) in &c.d_q {
                let x = match *d {
                    Coef::Const(x) => x,
                    Coef::Slot(s) => {
                        let x = buf[s];
                        jac[*j][k] = x;
                        x
                    }
                };
                vel += x * qd[self.coords[*j]];
            }
            if let Some(d) = &c.d_t {
                vel += d.eval(buf);
            }
            v[k] = vel;
            let mut a = 0.0;
            for (j, l, d) in &c.d_qq {
                a += d.eval(buf) * qd[self.coords[*j]] * qd[self.coords[*l]];
            }
            for (j, d) in &c.d_qt {
                a += 2.0 * d.eval(buf) * qd[self.coords[*j]];
            }
            if let Some(d) = &c.d_tt {
                a += d.eval(buf);
            }
            bias[k] = a;
        }
    }
}

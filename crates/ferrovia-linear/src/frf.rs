//! Frequency response of a linearised model: the transfer function
//! H(omega) = c(omega)^T (K + i omega C - omega^2 M)^-1 b from a unit
//! harmonic input to an output.
//!
//! - Input: a coordinate (b = e_i, a unit generalized force on it), or an
//!   element's axis ([`element_input`]: a unit force along the element's
//!   axis on its first point and the opposite force on its second, as the
//!   element's own force acts, b = J^T e with J the points' velocity
//!   Jacobian).
//! - Output: a coordinate (c = e_o, the receptance in m/N for
//!   translations), or an element quantity ([`element_output`]: its exact
//!   derivatives g_q, g_q', g_q'' through the same recorded evaluation and
//!   dual numbers as the linearisation, c = g_q + i omega g_q' - omega^2
//!   g_q'' for the harmonic motion; g_q'' matters for rigid-contact normal
//!   forces, which are reactions).
//!
//! Solved per frequency as the real 2n x 2n system
//! [[K - omega^2 M, -omega C], [omega C, K - omega^2 M]] [x_re; x_im] = [b; 0].

use ferrovia_eom::{Linearization, System};
use ferrovia_expr::{Dual, DualCalls};
use ferrovia_model::ElementDef;
use nalgebra::{DMatrix, DVector};

use crate::LinearError;

/// H at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfPoint {
    pub f_hz: f64,
    pub re: f64,
    pub im: f64,
}

impl FrfPoint {
    pub fn magnitude(&self) -> f64 {
        self.re.hypot(self.im)
    }
    /// Phase in degrees, (-180, 180].
    pub fn phase_deg(&self) -> f64 {
        self.im.atan2(self.re).to_degrees()
    }
}

/// H_output,input at each frequency of `f_hz`, between coordinates.
pub fn receptance(
    lin: &Linearization,
    input: usize,
    output: usize,
    f_hz: &[f64],
) -> Result<Vec<FrfPoint>, LinearError> {
    let n = lin.m.nrows();
    if input >= n || output >= n {
        return Err(LinearError::Input(format!(
            "coordinate index out of range: the model has {n} coordinates"
        )));
    }
    let mut b = vec![0.0; n];
    b[input] = 1.0;
    transfer(lin, &b, &OutputRow::coordinate(n, output), f_hz)
}

/// A linear output y = g_q . dq + g_qd . dq' + g_qdd . dq''.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputRow {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl OutputRow {
    /// Coordinate `i` itself.
    pub fn coordinate(n: usize, i: usize) -> Self {
        let mut q = vec![0.0; n];
        q[i] = 1.0;
        OutputRow {
            q,
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
        }
    }
}

/// The exact linearisation of the element quantity `element`.`quantity`
/// (a name of [`System::forces`]) at the state of `lin`: the recorded
/// evaluation's output over dual numbers, seeded in q, q' and q'' (at
/// q0'' = lin.qdd).
pub fn element_output(
    system: &System,
    lin: &Linearization,
    element: &str,
    quantity: &str,
) -> Result<OutputRow, LinearError> {
    let tr = system
        .trace()
        .map_err(|e| LinearError::Input(format!("cannot record the evaluation: {e}")))?;
    let k = tr
        .output_names
        .iter()
        .position(|(e, q)| e == element && q == quantity)
        .ok_or_else(|| {
            let names: Vec<&str> = tr.output_names.iter().map(|(e, _)| e.as_str()).collect();
            if names.contains(&element) {
                let qs: Vec<&str> = tr
                    .output_names
                    .iter()
                    .filter(|(e, _)| e == element)
                    .map(|(_, q)| q.as_str())
                    .collect();
                LinearError::Input(format!(
                    "element `{element}` has no quantity `{quantity}`; hint: its quantities are {}",
                    qs.join(", ")
                ))
            } else {
                LinearError::Input(format!(
                    "no element `{element}`; hint: the elements are {}",
                    element_names(system).join(", ")
                ))
            }
        })?;
    let n = tr.n;
    let tape = tr.graph.tape(&[tr.outputs[k]]);
    let mut buf = tape.buffer::<Dual<8>>();
    let mut vars = vec![Dual::<8>::constant(0.0); 3 * n + 1];
    for i in 0..n {
        vars[tr.q_slot(i)] = Dual::constant(lin.q[i]);
        vars[tr.qd_slot(i)] = Dual::constant(lin.qd[i]);
        vars[tr.qdd_slot(i)] = Dual::constant(lin.qdd[i]);
    }
    vars[tr.t_slot()] = Dual::constant(lin.t);
    let slots: Vec<usize> = (0..n)
        .map(|i| tr.q_slot(i))
        .chain((0..n).map(|i| tr.qd_slot(i)))
        .chain((0..n).map(|i| tr.qdd_slot(i)))
        .collect();
    let mut g = vec![0.0; 3 * n];
    for (pass, chunk) in slots.chunks(8).enumerate() {
        for (lane, &s) in chunk.iter().enumerate() {
            vars[s].d[lane] = 1.0;
        }
        tape.eval(&vars, &DualCalls(system.functions()), &mut buf);
        let d = buf[tape.root(0)].d;
        for (lane, &s) in chunk.iter().enumerate() {
            vars[s].d = [0.0; 8];
            let v = d[lane];
            if !v.is_finite() {
                return Err(LinearError::Input(format!(
                    "`{element}.{quantity}` has no derivative at this state (a table or an opaque function)"
                )));
            }
            g[pass * 8 + lane] = v;
        }
    }
    Ok(OutputRow {
        q: g[..n].to_vec(),
        qd: g[n..2 * n].to_vec(),
        qdd: g[2 * n..].to_vec(),
    })
}

fn element_names(system: &System) -> Vec<&str> {
    system
        .model()
        .elements
        .iter()
        .map(|e| e.name.as_str())
        .collect()
}

/// The generalized force b of a unit force along axis `axis` (0, 1, 2:
/// x, y, z; None: the element's own axis) on the first point of `element`
/// and the opposite force on its second point, at the state of `lin`:
/// b_j = e . (d v_first / d q'_j - d v_second / d q'_j), v a point's
/// velocity (linear in q'). Elements with an axis (`bilinear_damper`,
/// `coupler`, `unilateral`, `hertz`, `friction`, `clamp`) and
/// `spring_damper` (its one active axis, or `axis`) qualify.
pub fn element_input(
    system: &System,
    lin: &Linearization,
    element: &str,
    axis: Option<usize>,
) -> Result<Vec<f64>, LinearError> {
    let e = system
        .model()
        .elements
        .iter()
        .find(|e| e.name == element)
        .ok_or_else(|| {
            LinearError::Input(format!(
                "no element `{element}`; hint: the elements are {}",
                element_names(system).join(", ")
            ))
        })?;
    let (first, second, own) = match &e.def {
        ElementDef::SpringDamper(d) => {
            let active: Vec<usize> = (0..3)
                .filter(|&i| d.stiffness[i] != 0.0 || d.damping[i] != 0.0 || d.preload[i] != 0.0)
                .collect();
            (d.first, d.second, (active.len() == 1).then(|| active[0]))
        }
        ElementDef::BilinearDamper(d) => (d.first, d.second, Some(d.axis)),
        ElementDef::Coupler(d) => (d.first, d.second, Some(d.axis)),
        ElementDef::Unilateral(d) => (d.first, d.second, Some(d.axis)),
        ElementDef::Hertz(d) => (d.first, d.second, Some(d.axis)),
        ElementDef::Friction(d) => (d.first, d.second, Some(d.axis)),
        ElementDef::Clamp(d) => (d.first, d.second, Some(d.axis)),
        other => {
            return Err(LinearError::Input(format!(
                "element `{element}` ({}) has no axis to load; hint: an input is a coordinate or an element between two points along an axis (spring_damper, bilinear_damper, coupler, unilateral, hertz, friction, clamp)",
                other.kind_name()
            )));
        }
    };
    let axis = match axis.or(own) {
        Some(a) if a < 3 => a,
        _ => {
            return Err(LinearError::Input(format!(
                "element `{element}` acts along several axes; hint: name one, `{element}.x`, `.y` or `.z`"
            )));
        }
    };
    let n = lin.q.len();
    let mut ws = system.sparse_workspace();
    let velocity = |ws: &ferrovia_eom::Workspace, p: &ferrovia_model::Point| -> f64 {
        p.body.map_or(0.0, |b| {
            let v = &ws.v[b];
            let (w, r) = ([v[3], v[4], v[5]], p.offset);
            let cross = [
                w[1] * r[2] - w[2] * r[1],
                w[2] * r[0] - w[0] * r[2],
                w[0] * r[1] - w[1] * r[0],
            ];
            v[axis] + cross[axis]
        })
    };
    system.evaluate_sparse(&mut ws, lin.t, &lin.q, &lin.qd)?;
    let base = velocity(&ws, &first) - velocity(&ws, &second);
    let mut qd = lin.qd.clone();
    let mut b = vec![0.0; n];
    for j in 0..n {
        qd[j] = lin.qd[j] + 1.0;
        system.evaluate_sparse(&mut ws, lin.t, &lin.q, &qd)?;
        b[j] = velocity(&ws, &first) - velocity(&ws, &second) - base;
        qd[j] = lin.qd[j];
    }
    Ok(b)
}

/// H(omega) = c(omega)^T (K + i omega C - omega^2 M)^-1 b at each frequency
/// of `f_hz` (see the module documentation).
pub fn transfer(
    lin: &Linearization,
    input: &[f64],
    output: &OutputRow,
    f_hz: &[f64],
) -> Result<Vec<FrfPoint>, LinearError> {
    let n = lin.m.nrows();
    if input.len() != n || output.q.len() != n || output.qd.len() != n || output.qdd.len() != n {
        return Err(LinearError::Input(format!(
            "input and output must have one entry per coordinate ({n})"
        )));
    }
    let mut out = Vec::with_capacity(f_hz.len());
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    let mut b = DVector::zeros(2 * n);
    for (bi, v) in b.iter_mut().zip(input) {
        *bi = *v;
    }
    for &f in f_hz {
        let w = 2.0 * std::f64::consts::PI * f;
        for i in 0..n {
            for j in 0..n {
                let d = lin.k[(i, j)] - w * w * lin.m[(i, j)];
                let c = w * lin.c[(i, j)];
                a[(i, j)] = d;
                a[(n + i, n + j)] = d;
                a[(i, n + j)] = -c;
                a[(n + i, j)] = c;
            }
        }
        let x = a.clone().lu().solve(&b).ok_or_else(|| {
            LinearError::Input(format!(
                "K + i omega C - omega^2 M is singular at {f} Hz (an undamped resonance or a free coordinate)"
            ))
        })?;
        // y = (g_q + i w g_qd - w^2 g_qdd) . (x_re + i x_im)
        let (mut re, mut im) = (0.0, 0.0);
        for i in 0..n {
            let (cr, ci) = (output.q[i] - w * w * output.qdd[i], w * output.qd[i]);
            let (xr, xi) = (x[i], x[n + i]);
            re += cr * xr - ci * xi;
            im += cr * xi + ci * xr;
        }
        out.push(FrfPoint { f_hz: f, re, im });
    }
    Ok(out)
}

/// `count` frequencies from `f_min` to `f_max`, spaced logarithmically when
/// `f_min > 0`, linearly otherwise.
pub fn frequencies(f_min: f64, f_max: f64, count: usize) -> Vec<f64> {
    let count = count.max(2);
    (0..count)
        .map(|k| {
            let s = k as f64 / (count - 1) as f64;
            if f_min > 0.0 {
                f_min * (f_max / f_min).powf(s)
            } else {
                f_min + (f_max - f_min) * s
            }
        })
        .collect()
}

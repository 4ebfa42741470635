//! Eigenmodes of a linearised model.
//!
//! The eigenvalues lambda of A = [[0, I], [-M^-1 K, -M^-1 C]] (2n of them,
//! complex pairs for oscillatory modes) with right eigenvectors
//! x = [phi, lambda phi]: phi is the mode shape over the coordinates. One
//! mode is reported per conjugate pair (Im lambda > 0), every real
//! eigenvalue on its own (also the two of a pair whose |Im| is below 1e-9
//! |lambda|, a repeated real eigenvalue split by rounding). Natural frequency f = |Im lambda| / 2 pi (the
//! damped frequency), damping ratio zeta = -Re lambda / |lambda| (for a
//! single oscillator m, c, k: zeta = c / (2 sqrt(k m)) exactly).
//!
//! Participation is the share of the mode's kinetic energy: by coordinate,
//! Re(conj(phi_i) (M_s phi)_i) / phi^H M_s phi with M_s the symmetric part
//! of M (a share can be slightly negative where M couples coordinates); by
//! body, T_b / sum T with T_b = |J_b phi|^2 in the body's mass metric
//! diag(m, m, m, I), J_b phi the body twist the shape gives (exact and
//! non-negative).

use ferrovia_eom::{Linearization, System};
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::LinearError;

/// What a mode is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// A complex pair: the coordinates oscillate.
    Oscillatory,
    /// A real eigenvalue: overdamped or unstable without oscillation.
    Real,
    /// |lambda| vanishes (below 1e-7 of the largest, at least 1 rad/s):
    /// a free coordinate, or drift of a coordinate held by damping only.
    Rigid,
}

/// One mode (see the module documentation).
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// lambda = [Re, Im], 1/s.
    pub eigenvalue: [f64; 2],
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub kind: ModeKind,
    /// Kinetic-energy share by body, in the model's body order.
    #[serde(serialize_with = "as_map")]
    pub participation: Vec<(String, f64)>,
    /// Kinetic-energy share by coordinate, in the model's order.
    pub coordinate_participation: Vec<f64>,
    /// phi per coordinate, [re, im], scaled so that its largest entry is 1.
    pub shape: Vec<[f64; 2]>,
}

fn as_map<S: serde::Serializer>(v: &[(String, f64)], s: S) -> Result<S::Ok, S::Error> {
    let mut map = s.serialize_map(Some(v.len()))?;
    for (k, x) in v {
        map.serialize_entry(k, x)?;
    }
    map.end()
}

impl Mode {
    /// The bodies with the largest kinetic-energy shares, largest first,
    /// until `cover` of the energy is named (at least one).
    pub fn dominant_bodies(&self, cover: f64) -> Vec<&str> {
        let mut v: Vec<&(String, f64)> = self.participation.iter().collect();
        v.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut sum = 0.0;
        let mut out = Vec::new();
        for (name, share) in v {
            out.push(name.as_str());
            sum += share;
            if sum >= cover {
                break;
            }
        }
        out
    }
}

/// The modes of `lin` (a linearisation of `system`), sorted by frequency,
/// rigid modes first, real modes (frequency 0) by |lambda|.
pub fn modes(system: &System, lin: &Linearization) -> Result<Vec<Mode>, LinearError> {
    let n = lin.m.nrows();
    let a = lin.state_matrix()?;
    let fa = faer::Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| a[(i, j)]);
    let evd = fa
        .eigen()
        .map_err(|e| LinearError::Eigen(format!("{e:?}")))?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let lmax = (0..2 * n)
        .map(|k| s[k].re.hypot(s[k].im))
        .fold(1.0, f64::max);
    let ms = (&lin.m + lin.m.transpose()) * 0.5;
    let mut shapes = ShapeMetrics::new(system, lin.t, &lin.q, &lin.qd, 1e-7 * lmax)?;
    let mut out = Vec::new();
    for k in 0..2 * n {
        // One mode per oscillatory pair; a repeated real eigenvalue that the
        // solver returns as a pair with a rounding-size imaginary part is
        // two real modes (dropping the conjugate would lose a copy).
        let mag = s[k].re.hypot(s[k].im);
        if s[k].im < -1e-9 * mag {
            continue;
        }
        let phi: Vec<(f64, f64)> = (0..n).map(|i| (u[(i, k)].re, u[(i, k)].im)).collect();
        out.push(shapes.mode([s[k].re, s[k].im], phi, |p, i| {
            p.iter().enumerate().fold((0.0, 0.0), |(r, m), (j, x)| {
                (r + ms[(i, j)] * x.0, m + ms[(i, j)] * x.1)
            })
        })?);
    }
    sort_modes(&mut out);
    Ok(out)
}

/// Turns an eigenvalue and its displacement half phi into a [`Mode`]:
/// classification, scaling, kinetic-energy shares. Shared by the dense and
/// the sparse solvers.
pub(crate) struct ShapeMetrics<'s> {
    system: &'s System,
    t: f64,
    q: &'s [f64],
    qd0: &'s [f64],
    qd: Vec<f64>,
    ws: ferrovia_eom::Workspace,
    v0: Vec<[f64; 6]>,
    /// |lambda| at or below this is a rigid mode.
    rigid_tol: f64,
}

impl<'s> ShapeMetrics<'s> {
    pub(crate) fn new(
        system: &'s System,
        t: f64,
        q: &'s [f64],
        qd: &'s [f64],
        rigid_tol: f64,
    ) -> Result<Self, LinearError> {
        // The sparse path: no dense n x n buffers for a large model.
        let mut ws = system.sparse_workspace();
        system.evaluate_sparse(&mut ws, t, q, qd)?;
        let v0 = ws.v.clone();
        Ok(ShapeMetrics {
            system,
            t,
            q,
            qd0: qd,
            qd: qd.to_vec(),
            ws,
            v0,
            rigid_tol,
        })
    }

    /// `ms_row(phi, i)` is row i of the symmetric part of M times phi.
    pub(crate) fn mode(
        &mut self,
        eigenvalue: [f64; 2],
        mut phi: Vec<(f64, f64)>,
        ms_row: impl Fn(&[(f64, f64)], usize) -> (f64, f64),
    ) -> Result<Mode, LinearError> {
        let n = phi.len();
        let [re, im] = eigenvalue;
        let mag = re.hypot(im);
        let kind = if mag <= self.rigid_tol {
            ModeKind::Rigid
        } else if im <= 1e-9 * mag {
            ModeKind::Real
        } else {
            ModeKind::Oscillatory
        };
        // phi scaled by its largest entry.
        let big = phi
            .iter()
            .copied()
            .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
            .unwrap_or((1.0, 0.0));
        let d = big.0 * big.0 + big.1 * big.1;
        if d > 0.0 {
            for p in &mut phi {
                *p = (
                    (p.0 * big.0 + p.1 * big.1) / d,
                    (p.1 * big.0 - p.0 * big.1) / d,
                );
            }
        }
        // Coordinate shares: Re(conj(phi_i) (M_s phi)_i).
        let mut coord = vec![0.0; n];
        for (i, c) in coord.iter_mut().enumerate() {
            let (mr, mi) = ms_row(&phi, i);
            *c = phi[i].0 * mr + phi[i].1 * mi;
        }
        normalise(&mut coord);
        // Body shares: |J_b phi|^2 in diag(m, m, m, I), real and imaginary parts.
        let bodies = &self.system.model().bodies;
        let mut body = vec![0.0; bodies.len()];
        for part in 0..2 {
            for ((v, v0), p) in self.qd.iter_mut().zip(self.qd0).zip(&phi) {
                *v = v0 + if part == 0 { p.0 } else { p.1 };
            }
            self.system
                .evaluate_sparse(&mut self.ws, self.t, self.q, &self.qd)?;
            for (b, e) in body.iter_mut().enumerate() {
                let dv: Vec<f64> = (0..6).map(|c| self.ws.v[b][c] - self.v0[b][c]).collect();
                let inertia = &bodies[b].inertia;
                let mut rot = 0.0;
                for r in 0..3 {
                    for c in 0..3 {
                        rot += dv[3 + r] * inertia[r][c] * dv[3 + c];
                    }
                }
                *e += bodies[b].mass * (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]) + rot;
            }
        }
        normalise(&mut body);
        Ok(Mode {
            eigenvalue: [re, im],
            frequency_hz: if kind == ModeKind::Oscillatory {
                im / (2.0 * std::f64::consts::PI)
            } else {
                0.0
            },
            damping_ratio: if mag > 0.0 { -re / mag } else { 0.0 },
            kind,
            participation: bodies
                .iter()
                .zip(&body)
                .map(|(b, &e)| (b.name.clone(), e))
                .collect(),
            coordinate_participation: coord,
            shape: phi.iter().map(|p| [p.0, p.1]).collect(),
        })
    }
}

/// Rigid modes first, then real, then oscillatory; by frequency, then |lambda|.
pub(crate) fn sort_modes(out: &mut [Mode]) {
    let rank = |m: &Mode| match m.kind {
        ModeKind::Rigid => 0,
        ModeKind::Real => 1,
        ModeKind::Oscillatory => 2,
    };
    out.sort_by(|a, b| {
        rank(a)
            .cmp(&rank(b))
            .then(a.frequency_hz.total_cmp(&b.frequency_hz))
            .then(
                a.eigenvalue[0]
                    .hypot(a.eigenvalue[1])
                    .total_cmp(&b.eigenvalue[0].hypot(b.eigenvalue[1])),
            )
    });
}

/// Divides by the sum (left as is when the sum vanishes).
fn normalise(v: &mut [f64]) {
    let s: f64 = v.iter().sum();
    if s.abs() > 0.0 {
        for x in v {
            *x /= s;
        }
    }
}

/// The largest real part over the modes (the stability margin: negative
/// when every mode decays), rigid modes excluded.
pub fn max_real_part(modes: &[Mode]) -> Option<&Mode> {
    modes
        .iter()
        .filter(|m| m.kind != ModeKind::Rigid)
        .max_by(|a, b| a.eigenvalue[0].total_cmp(&b.eigenvalue[0]))
}

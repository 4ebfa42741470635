//! Flexible rails in the builder (shared/specs/ballasted-train.md, "Track"):
//! hinged Timoshenko beams by modal superposition with unit modal mass.
//!
//! Per rail and mode k, alpha_k = k pi / l_r, m_r = rho_r A_r (the spec's
//! equations, with F the generalized force of the elements):
//!
//! ```text
//! qz_k'' = -a_k qz_k + b_k wz_k + sum_p Fz_p Z_k(X_p)
//! wz_k'' = -c_k wz_k + b_k qz_k
//! a_k = kap G / rho alpha_k^2,  b_k = kap G A alpha_k / sqrt(m_r rho I),
//! c_k = kap G A / (rho I) + E / rho alpha_k^2
//! ```
//!
//! the same laterally (kap_ry, I_rz, Fy), and torsion
//! qt_k'' = -GK/(rho I_0) alpha_k^2 qt_k + sum_p Mx_p Phi_k(X_p). M is the
//! identity on the modal coordinates: constant, one entry per row, so a
//! rail of 1980 vertical modes adds 1980 diagonal entries to the pattern.
//!
//! Elements never see modes: they attach to *rail points*, massless bodies
//! of the model (`ferrovia_model::RailPoint`) whose state the builder writes
//! here, u = (0, y_r(X), z_r(X), phi_r(X), 0, 0) and v the material
//! velocity, and whose wrench it projects onto the modes once the point's
//! last element ran: F_z Z_k(X), F_y Z_k(X), M_x Phi_k(X) (F_x, M_y, M_z
//! do not load a rail). Shapes: Z_k = sqrt(2/(m_r l_r)) sin(alpha_k X),
//! Phi_k = sqrt(2/(rho_r I_r0 l_r)) sin(alpha_k X).
//!
//! Cost: each point reads and loads every mode of its rail, O(NM) per
//! point (dense per point); see ARCHITECTURE.md, "Flexible rails", for the
//! DST that uniform pads allow and is not built yet.

use ferrovia_expr::Scalar;
use ferrovia_model::{ModalRail, Model};

/// Steps of the sine recurrence of a moving point between exact restarts.
const RESTART: usize = 64;

/// One rail's modal data.
#[derive(Debug, Clone)]
struct RailModes {
    qz: Vec<usize>,
    wz: Vec<usize>,
    qy: Vec<usize>,
    wy: Vec<usize>,
    qt: Vec<usize>,
    /// a_k, b_k, c_k (vertical, then lateral), 1/s^2.
    az: Vec<f64>,
    bz: Vec<f64>,
    cz: Vec<f64>,
    ay: Vec<f64>,
    by: Vec<f64>,
    cy: Vec<f64>,
    /// GK/(rho I_0) alpha_k^2, 1/s^2.
    dt: Vec<f64>,
    /// sqrt(2/(m_r l_r)) and sqrt(2/(rho_r I_r0 l_r)).
    amp_zy: f64,
    amp_t: f64,
    /// pi / l_r, 1/m.
    alpha1: f64,
    /// The coordinates a point reads (qz, qy, qt), ascending.
    point_coords: Vec<usize>,
}

/// A point of a rail.
#[derive(Debug, Clone)]
struct RailPointModes {
    rail: usize,
    x0: f64,
    speed: f64,
    /// sin(alpha_k X), k = 1..max NM, for a fixed point (empty when moving).
    sines: Vec<f64>,
}

/// The rails of a model and their points.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rails {
    rails: Vec<RailModes>,
    points: Vec<RailPointModes>,
    /// Per body: its index in `points`, or u32::MAX.
    point_of_body: Vec<u32>,
}

/// Modal stiffnesses (a_k, b_k, c_k) of `n` bending modes of rail `r`
/// about the axis of `second_moment` with shear coefficient `kappa`.
fn timoshenko_modes(
    r: &ModalRail,
    n: usize,
    second_moment: f64,
    kappa: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (young, shear, density, area) = (r.young, r.shear, r.density, r.area);
    let alpha1 = std::f64::consts::PI / r.length;
    let m_r = density * area;
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..=n {
        let al = alpha1 * k as f64;
        a.push(kappa * shear / density * al * al);
        b.push(kappa * shear * area * al / (m_r * density * second_moment).sqrt());
        c.push(kappa * shear * area / (density * second_moment) + young / density * al * al);
    }
    (a, b, c)
}

impl Rails {
    pub(crate) fn new(model: &Model) -> Rails {
        let nb = model.bodies.len();
        let rails: Vec<RailModes> = model
            .rails
            .iter()
            .map(|r| {
                let alpha1 = std::f64::consts::PI / r.length;
                let (az, bz, cz) = timoshenko_modes(r, r.qz.len(), r.i_y, r.kappa_z);
                let (ay, by, cy) = timoshenko_modes(r, r.qy.len(), r.i_z, r.kappa_y);
                let dt = (1..=r.qt.len())
                    .map(|k| {
                        let al = alpha1 * k as f64;
                        r.torsion / (r.density * r.i_0) * al * al
                    })
                    .collect();
                RailModes {
                    qz: r.qz.clone(),
                    wz: r.wz.clone(),
                    qy: r.qy.clone(),
                    wy: r.wy.clone(),
                    qt: r.qt.clone(),
                    az,
                    bz,
                    cz,
                    ay,
                    by,
                    cy,
                    dt,
                    amp_zy: (2.0 / (r.line_mass() * r.length)).sqrt(),
                    amp_t: (2.0 / (r.density * r.i_0 * r.length)).sqrt(),
                    alpha1,
                    point_coords: r.point_coordinates(),
                }
            })
            .collect();
        let mut point_of_body = vec![u32::MAX; nb];
        let points = model
            .rail_points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                point_of_body[p.body] = i as u32;
                let r = &rails[p.rail];
                let n = r.qz.len().max(r.qy.len()).max(r.qt.len());
                let sines = match p.speed {
                    0.0 => (1..=n)
                        .map(|k| (r.alpha1 * k as f64 * p.x0).sin())
                        .collect(),
                    _ => Vec::new(),
                };
                RailPointModes {
                    rail: p.rail,
                    x0: p.x0,
                    speed: p.speed,
                    sines,
                }
            })
            .collect();
        Rails {
            rails,
            points,
            point_of_body,
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.rails.is_empty()
    }

    /// Every modal coordinate (the rows where M is the identity).
    pub(crate) fn coordinates(&self) -> impl Iterator<Item = usize> + '_ {
        self.rails
            .iter()
            .flat_map(|r| {
                r.qz.iter()
                    .chain(&r.wz)
                    .chain(&r.qy)
                    .chain(&r.wy)
                    .chain(&r.qt)
            })
            .copied()
    }

    /// Whether body b is a rail point.
    #[inline]
    pub(crate) fn is_point(&self, b: usize) -> bool {
        self.point_of_body.get(b).is_some_and(|&p| p != u32::MAX)
    }

    /// The coordinates body b's state depends on when it is a rail point
    /// (its rail's qz, qy, qt) or a rail (all its modes): None otherwise.
    pub(crate) fn body_coordinates(&self, b: usize) -> Option<&[usize]> {
        if let Some(&p) = self.point_of_body.get(b).filter(|&&p| p != u32::MAX) {
            return Some(&self.rails[self.points[p as usize].rail].point_coords);
        }
        None
    }

    /// The pairs (qz_k, wz_k), (qy_k, wy_k) the rails' own stiffness couples.
    pub(crate) fn internal_groups(&self) -> Vec<Vec<usize>> {
        let mut g = Vec::new();
        for r in &self.rails {
            for (q, w) in r.qz.iter().zip(&r.wz).chain(r.qy.iter().zip(&r.wy)) {
                g.push(vec![(*q).min(*w), (*q).max(*w)]);
            }
        }
        g
    }

    /// Writes rail point body b's displacement and velocity from q, q' at t.
    #[inline]
    pub(crate) fn eval_point<S: Scalar>(
        &self,
        b: usize,
        t: S,
        q: &[S],
        qd: &[S],
        u: &mut [S; 6],
        v: &mut [S; 6],
    ) {
        let p = &self.points[self.point_of_body[b] as usize];
        let r = &self.rails[p.rail];
        let zero = S::c(0.0);
        let (mut z, mut y, mut phi) = (zero, zero, zero);
        let (mut zv, mut yv, mut phiv) = (zero, zero, zero);
        let (nz, ny, nt) = (r.qz.len(), r.qy.len(), r.qt.len());
        self.for_each_sine(p, r, t, |k, s| {
            if k < nz {
                let c = r.qz[k];
                z += s * q[c];
                zv += s * qd[c];
            }
            if k < ny {
                let c = r.qy[k];
                y += s * q[c];
                yv += s * qd[c];
            }
            if k < nt {
                let c = r.qt[k];
                phi += s * q[c];
                phiv += s * qd[c];
            }
        });
        let (a, at) = (r.amp_zy, r.amp_t);
        *u = [zero, y * a, z * a, phi * at, zero, zero];
        *v = [zero, yv * a, zv * a, phiv * at, zero, zero];
    }

    /// Adds rail point body b's wrench w to the generalized forces of its
    /// rail's modes: sum_p F_p Z_k(X_p).
    #[inline]
    pub(crate) fn project_point<S: Scalar>(&self, b: usize, t: S, w: &[S; 6], f: &mut [S]) {
        let p = &self.points[self.point_of_body[b] as usize];
        let r = &self.rails[p.rail];
        let fz = w[2] * r.amp_zy;
        let fy = w[1] * r.amp_zy;
        let mx = w[3] * r.amp_t;
        let (nz, ny, nt) = (r.qz.len(), r.qy.len(), r.qt.len());
        let (lz, ly, lt) = (nonzero(fz), nonzero(fy), nonzero(mx));
        self.for_each_sine(p, r, t, |k, s| {
            if lz && k < nz {
                f[r.qz[k]] += s * fz;
            }
            if ly && k < ny {
                f[r.qy[k]] += s * fy;
            }
            if lt && k < nt {
                f[r.qt[k]] += s * mx;
            }
        });
    }

    /// Calls `each(k, sin(alpha_{k+1} X))` for k = 0..max NM: a fixed
    /// point's table, or for a moving point the recurrence
    /// sin((k+1)th) = 2 cos(th) sin(k th) - sin((k-1)th), restarted from
    /// the exact sine every [`RESTART`] modes.
    #[inline]
    fn for_each_sine<S: Scalar>(
        &self,
        p: &RailPointModes,
        r: &RailModes,
        t: S,
        mut each: impl FnMut(usize, S),
    ) {
        if p.speed == 0.0 {
            for (k, &s) in p.sines.iter().enumerate() {
                each(k, S::c(s));
            }
            return;
        }
        let n = r.qz.len().max(r.qy.len()).max(r.qt.len());
        let th = (t * p.speed + p.x0) * r.alpha1;
        let (s1, c1) = th.sin_cos();
        let two_c = c1 * 2.0;
        let (mut prev, mut cur) = (S::c(0.0), s1);
        for k in 0..n {
            if k > 0 && k % RESTART == 0 {
                let (sk, ck) = (th * (k as f64)).sin_cos();
                // sin(k th) = prev exactly; sin((k+1) th) = sin(k th) c1 + cos(k th) s1.
                prev = sk;
                cur = sk * c1 + ck * s1;
            }
            each(k, cur);
            let next = two_c * cur - prev;
            prev = cur;
            cur = next;
        }
    }

    /// Adds the rails' own elastic forces to F.
    pub(crate) fn internal_forces<S: Scalar>(&self, q: &[S], f: &mut [S]) {
        for r in &self.rails {
            for k in 0..r.qz.len() {
                let (iq, iw) = (r.qz[k], r.wz[k]);
                f[iq] += q[iw] * r.bz[k] - q[iq] * r.az[k];
                f[iw] += q[iq] * r.bz[k] - q[iw] * r.cz[k];
            }
            for k in 0..r.qy.len() {
                let (iq, iw) = (r.qy[k], r.wy[k]);
                f[iq] += q[iw] * r.by[k] - q[iq] * r.ay[k];
                f[iw] += q[iq] * r.by[k] - q[iw] * r.cy[k];
            }
            for k in 0..r.qt.len() {
                let i = r.qt[k];
                f[i] += q[i] * -r.dt[k];
            }
        }
    }

    /// Kinetic energy q'^T q' / 2 of the modes, J.
    pub(crate) fn kinetic_energy(&self, qd: &[f64]) -> f64 {
        self.coordinates().map(|c| 0.5 * qd[c] * qd[c]).sum()
    }

    /// Strain energy q^T K q / 2 of the rails alone, J.
    pub(crate) fn strain_energy(&self, q: &[f64]) -> f64 {
        let mut e = 0.0;
        for r in &self.rails {
            for k in 0..r.qz.len() {
                let (a, w) = (q[r.qz[k]], q[r.wz[k]]);
                e += 0.5 * (r.az[k] * a * a + r.cz[k] * w * w) - r.bz[k] * a * w;
            }
            for k in 0..r.qy.len() {
                let (a, w) = (q[r.qy[k]], q[r.wy[k]]);
                e += 0.5 * (r.ay[k] * a * a + r.cy[k] * w * w) - r.by[k] * a * w;
            }
            for k in 0..r.qt.len() {
                let a = q[r.qt[k]];
                e += 0.5 * r.dt[k] * a * a;
            }
        }
        e
    }
}

/// False only for a structural zero (a known 0.0): then its products are skipped.
#[inline]
fn nonzero<S: Scalar>(x: S) -> bool {
    x.value() != Some(0.0)
}

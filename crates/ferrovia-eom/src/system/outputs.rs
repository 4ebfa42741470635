//! What an evaluation reports beyond M and F: element quantities by name,
//! energies and powers.

use ferrovia_elements::{Context, Kinematics, Wrenches};

use super::{System, Workspace, mat3_vec};

impl System {
    /// Reported quantities of every element after the last solve:
    /// (element name, [(quantity, value)]).
    pub fn forces<'a>(
        &'a self,
        ws: &'a Workspace,
    ) -> impl Iterator<Item = (&'a str, Vec<(&'static str, f64)>)> + 'a {
        self.elements.iter().enumerate().map(move |(i, e)| {
            let vals = &ws.outputs[self.out(i)];
            (
                e.name(),
                e.quantities()
                    .iter()
                    .copied()
                    .zip(vals.iter().copied())
                    .collect(),
            )
        })
    }

    /// (element name, quantity) of every quantity the elements derive for a
    /// run's records ([`ForceElement::derived_quantities`]: a brake
    /// block's F_t, a rigid contact's slip), in element order: the order of
    /// [`System::derived`].
    ///
    /// [`ForceElement::derived_quantities`]: ferrovia_elements::ForceElement::derived_quantities
    pub fn derived_names(&self) -> impl Iterator<Item = (&str, &'static str)> + '_ {
        self.elements
            .iter()
            .flat_map(|e| e.derived_quantities().iter().map(move |q| (e.name(), *q)))
    }

    /// Appends the derived quantities at the last evaluation in `ws` to
    /// `out`, in the order of [`System::derived_names`]. For output states,
    /// not the hot path: it walks every element.
    pub fn derived(&self, ws: &Workspace, out: &mut Vec<f64>) {
        let cx = Context {
            t: ws.t,
            kin: Kinematics { u: &ws.u, v: &ws.v },
            functions: &self.functions,
            signals: &ws.tape_buf,
        };
        for e in &self.elements {
            let k = e.derived_quantities().len();
            if k > 0 {
                let start = out.len();
                out.resize(start + k, f64::NAN);
                e.derive(&cx, &mut out[start..]);
            }
        }
    }

    /// One reported quantity by element and quantity name.
    pub fn force(&self, ws: &Workspace, element: &str, quantity: &str) -> Option<f64> {
        let i = self.elements.iter().position(|e| e.name() == element)?;
        let k = self.elements[i]
            .quantities()
            .iter()
            .position(|q| *q == quantity)?;
        Some(ws.outputs[self.out(i).start + k])
    }

    /// Kinetic energy sum_b (m v.v + omega.I omega)/2 of the last evaluation.
    pub fn kinetic_energy(&self, ws: &Workspace) -> f64 {
        if let (Some(tree), Some(b)) = (&self.tree, &ws.tree) {
            return tree.kinetic_energy(b, &ws.vars[..self.n], &ws.qd);
        }
        let rails = self.rails.kinetic_energy(&ws.qd);
        rails
            + self
                .mass
                .iter()
                .zip(&ws.v)
                .map(|((m, i), v)| {
                    let om = [v[3], v[4], v[5]];
                    0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                        + 0.5 * ferrovia_elements::dot(om, mat3_vec(i, om))
                })
                .sum::<f64>()
    }

    /// Potential energy of all elements (gravity included) at the last evaluation.
    pub fn potential_energy(&self, ws: &Workspace) -> f64 {
        if let (Some(tree), Some(b)) = (&self.tree, &ws.tree) {
            return tree.potential_energy(b, &ws.vars[..self.n]);
        }
        let cx = Context {
            t: ws.t,
            kin: Kinematics { u: &ws.u, v: &ws.v },
            functions: &self.functions,
            signals: &ws.tape_buf,
        };
        let rails = self.rails.strain_energy(&ws.vars[..self.n]);
        rails
            + self
                .elements
                .iter()
                .map(|e| e.potential_energy(&cx))
                .sum::<f64>()
    }

    /// Power of each element's forces on the bodies (W) at the last
    /// evaluation; for reaction elements, per unit reaction times its N.
    /// Allocates: a diagnostic, not for the hot path.
    pub fn element_powers(&self, ws: &Workspace) -> Vec<(String, f64)> {
        if let Some(tree) = &self.tree {
            return tree.powers(&ws.qd);
        }
        let cx = Context {
            t: ws.t,
            kin: Kinematics { u: &ws.u, v: &ws.v },
            functions: &self.functions,
            signals: &ws.tape_buf,
        };
        let mut out = Vec::with_capacity(self.elements.len());
        let mut w = vec![[0.0; 6]; self.bodies.len()];
        for (i, e) in self.elements.iter().enumerate() {
            for x in w.iter_mut() {
                *x = [0.0; 6];
            }
            let mut o = vec![0.0; e.quantities().len()];
            e.apply(&cx, &mut Wrenches { w: &mut w }, &mut o);
            let scale = if e.reaction().is_some() {
                ws.outputs[self.out(i).start]
            } else {
                1.0
            };
            let p: f64 = w
                .iter()
                .zip(&ws.v)
                .map(|(wb, vb)| (0..6).map(|k| wb[k] * vb[k]).sum::<f64>())
                .sum();
            out.push((e.name().to_string(), p * scale));
        }
        out
    }
}

//! Checks on the compiled bodies and elements: plausibility warnings (unit
//! mistakes) and what the equations of motion cannot take (two rigid
//! contacts on one support).

use super::*;

impl Cx<'_> {
    /// Warnings for masses that look like a unit mistake (tonnes or grams
    /// written as kg): outside [`LIGHTEST_BODY`, `HEAVIEST_BODY`], or too light
    /// for the body's own inertia (radius of gyration above `MAX_GYRATION`).
    /// A body without rotational inertia is a lumped part (brake pad,
    /// caliper, lever: a few kg) and has the lower bound
    /// [`LIGHTEST_POINT_MASS`]: its tonnes mistake (5 kg written 0.005) is
    /// still caught, while the spec-defined 5 kg pad is not noise.
    pub(super) fn checks(&mut self, bodies: &[Body], flat: &[Flat<spec::BodySpec>]) {
        for (b, f) in bodies.iter().zip(flat) {
            let m = b.mass;
            // Robot links weigh grams to kilograms: the railway unit check does not apply.
            if !(m > 0.0 && m.is_finite()) || b.tree.is_some() {
                continue;
            }
            let i_max = symmetric_eigenvalues(&b.inertia)[2];
            let gyration = (i_max.max(0.0) / m).sqrt();
            let point_mass = b.inertia.iter().flatten().all(|x| *x == 0.0);
            let lightest = if point_mass {
                LIGHTEST_POINT_MASS
            } else {
                LIGHTEST_BODY
            };
            let why = if m > HEAVIEST_BODY {
                format!("heavier than any railway vehicle ({} t)", sig4(m / 1e3))
            } else if m < lightest && point_mass {
                format!(
                    "below {LIGHTEST_POINT_MASS} kg, lighter than any lumped part of a railway vehicle"
                )
            } else if m < lightest {
                format!(
                    "below {LIGHTEST_BODY} kg, lighter than any part of a railway vehicle usually modelled as a body"
                )
            } else if gyration > MAX_GYRATION {
                format!(
                    "too light for its inertia: the radius of gyration sqrt(I/m) is {} m",
                    sig4(gyration)
                )
            } else {
                continue;
            };
            let hint = if m > HEAVIEST_BODY {
                format!(
                    "ferrovia uses SI units: if this is in grams, write {} (kg)",
                    sig4(m / 1e3)
                )
            } else if m * 1e3 <= HEAVIEST_BODY {
                format!(
                    "ferrovia uses SI units: if you meant {} t, write {} (kg)",
                    sig4(m),
                    sig4(m * 1e3)
                )
            } else {
                "ferrovia uses SI units: mass in kg, inertia in kg m^2".to_string()
            };
            self.push(
                Diagnostic::warning(
                    format!("{}.mass", f.path),
                    format!(
                        "unit-suspicious mass of body `{}`: {} kg is {why}",
                        b.name,
                        sig4(m)
                    ),
                )
                .expected(format!(
                    "between {lightest} kg and {} t for a railway {}",
                    HEAVIEST_BODY / 1e3,
                    if point_mass { "point mass" } else { "body" }
                ))
                .hint(hint),
            );
        }
    }
}

impl Cx<'_> {
    /// A rigid contact's normal force N comes from its support's Newton
    /// equation, so no other rigid contact may load that support (its N
    /// would feed the first's): `ferrovia_eom::EomError::SharedSupport`,
    /// reported here once per pair, at the contact that comes second.
    pub(super) fn support_conflicts(
        &mut self,
        elements: &[Element],
        paths: &[String],
        bodies: &[Body],
    ) {
        let support = |e: &Element| match &e.def {
            ElementDef::RigidContact(d) => Some(d.support),
            _ => None,
        };
        for (j, other) in elements.iter().enumerate() {
            let Some(other_support) = support(other) else {
                continue;
            };
            let loads = other.def.bodies();
            let first = elements[..j].iter().enumerate().find_map(|(i, e)| {
                let s = support(e)?;
                let shared = loads.contains(&Some(s))
                    || elements[i].def.bodies().contains(&Some(other_support));
                shared.then_some((i, s))
            });
            let Some((i, s)) = first else { continue };
            let (element, key, body) = if loads.contains(&Some(s)) {
                let key = if other_support == s {
                    "support"
                } else {
                    "wheel"
                };
                (&elements[i].name, key, s)
            } else {
                (&other.name, "support", other_support)
            };
            let body = bodies.get(body).map_or("?", |b| b.name.as_str());
            let (a, b) = (&elements[i].name, &other.name);
            self.push(
                Diagnostic::error(
                    format!("{}.{key}", paths[j]),
                    format!("rigid contacts `{a}` and `{b}` both load body `{body}`, the support of `{element}`"),
                )
                .expected("a support body that carries one rigid contact")
                .hint(format!(
                    "the normal force of `{element}` comes from the Newton equation of `{body}`; a second contact on it would feed that force: give each rigid contact its own support body (a track mass under each wheel)"
                )),
            );
        }
    }
}

/// Lightest plausible railway body, kg (unit check: grams or tonnes?).
pub(super) const LIGHTEST_BODY: f64 = 50.0;
/// Lightest plausible lumped part without rotational inertia (pad, lever), kg.
pub(super) const LIGHTEST_POINT_MASS: f64 = 1.0;
/// Heaviest plausible railway body, kg.
pub(super) const HEAVIEST_BODY: f64 = 5.0e5;
/// Largest plausible radius of gyration sqrt(I/m) of a railway body, m.
pub(super) const MAX_GYRATION: f64 = 30.0;

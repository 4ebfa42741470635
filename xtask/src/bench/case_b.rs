//! Case b: the bundled stop-braking run end to end (RK4, dt = 5e-4 s, even
//! track) through `ferrovia_run::run` against a hand-written RK4 loop over
//! the closed form (`crates/ferrovia-run/benches/stop_braking.rs`).

use anyhow::{Context, Result};

use super::{Case, Estimates, Row};

const GROUP: &str = "stop_braking_case_b";

pub const CASE: Case = Case {
    bench_args: &["-p", "ferrovia-run", "--bench", "stop_braking"],
    description: "Case b: the bundled stop-braking scenario (`--integrator rk4 --dt 5e-4`, \
        `unevenness_scale = 0`) end to end through `ferrovia_run::run` as `ferrovia simulate` \
        runs it (System::new, equilibrium, the trace compiled to native code by the default \
        back end, integration, CSV to a temporary folder, summary.json, no plots; the \
        interpreted row is `--backend interpreted`, reported) \
        against a hand-written RK4 loop over the closed form with the same step, dense \
        output, sampling, CSV writer and standstill rule \
        (`crates/ferrovia-run/benches/stop_braking.rs`; both stop distances asserted equal \
        to 1e-6 relative before timing). Simulated seconds per wall second = stop time / \
        median.",
    rows,
    runs: 3,
};

fn rows(est: &Estimates) -> Result<Vec<Row>> {
    let median = est.median(GROUP, "builder_run")?;
    let interpreted = est.median(GROUP, "builder_run_interpreted")?;
    let reference = est.median(GROUP, "closed_form_run")?;
    let run = est.json(&est.criterion.join(GROUP).join("run.json"))?;
    let field = |k: &str| {
        run[k]
            .as_f64()
            .with_context(|| format!("no {k} in {GROUP}/run.json"))
    };
    let (t_stop, distance) = (field("stop_time_s")?, field("stop_distance_m")?);
    let per_wall = |ns: f64| t_stop / (ns * 1e-9);
    Ok(vec![
        Row {
            case: "b: stop braking, RK4 dt 5e-4, end to end".into(),
            median_ns: median,
            reference_ns: reference,
            target: Some(1.5),
            note: format!(
                "compiled back end (the default); stop {distance:.2} m at {t_stop:.2} s; \
                 {:.0} simulated s per wall s (closed form {:.0})",
                per_wall(median),
                per_wall(reference)
            ),
        },
        Row {
            case: "b: the same, `--backend interpreted`".into(),
            median_ns: interpreted,
            reference_ns: reference,
            target: None,
            note: format!(
                "interpreted back end, reported; {:.0} simulated s per wall s",
                per_wall(interpreted)
            ),
        },
    ])
}

//! Case a: the wagon's M and F (and q'') by the generic builder against a
//! hand-written closed form, by both back ends: interpreted
//! (`crates/ferrovia-eom/benches/wagon.rs`), generated code and the same
//! trace compiled at run time (`crates/ferrovia-codegen/benches/wagon_compiled.rs`).

use anyhow::Result;

use super::{Case, Estimates, Row};

const GROUP: &str = "wagon_case_a";
const GROUP_COMPILED: &str = "wagon_case_a_compiled";

pub const CASE: Case = Case {
    bench_args: &["-p", "ferrovia-eom", "--bench", "wagon"],
    description: "Case a: the two-axle wagon (`models/two-axle-wagon.yaml`, `zeta_amp = 0.002`) \
        at the spec's reference state S1, the generic builder against a hand-written \
        closed form of the same equations in Rust (`crates/ferrovia-eom/benches/wagon.rs`; \
        both give the same q'' to 1e-9 relative, asserted at start-up). \
        Ratio = builder median / closed-form median. The interpreted rows (`System::evaluate`, \
        any model loaded at run time) are reported without a target; the target applies to \
        the generated rows: the same builder's evaluation traced once and emitted as Rust by \
        `ferrovia codegen` (`crates/ferrovia-codegen/generated/two_axle_wagon.rs`, checked \
        against the interpreted builder and against the closed form in \
        `crates/ferrovia-codegen/tests/wagon.rs`), timed against the closed form in the same \
        benchmark run (`crates/ferrovia-codegen/benches/wagon_compiled.rs`).",
    rows,
    runs: 3,
};

pub const COMPILED: Case = Case {
    bench_args: &["-p", "ferrovia-codegen", "--bench", "wagon_compiled"],
    description: "",
    rows: rows_compiled,
    runs: 3,
};

fn rows(est: &Estimates) -> Result<Vec<Row>> {
    let row = |case: &str, id: &str, reference: &str| -> Result<Row> {
        Ok(Row {
            case: case.into(),
            median_ns: est.median(GROUP, id)?,
            reference_ns: est.median(GROUP, reference)?,
            target: None,
            note: "interpreted back end, reported".into(),
        })
    };
    Ok(vec![
        row(
            "a: wagon M and F (`evaluate`)",
            "builder_evaluate",
            "closed_form_evaluate",
        )?,
        row(
            "a: wagon M, F and solve (`accelerations`)",
            "builder_accelerations",
            "closed_form_accelerations",
        )?,
    ])
}

fn rows_compiled(est: &Estimates) -> Result<Vec<Row>> {
    let row = |case: &str, id: &str, reference: &str| -> Result<Row> {
        Ok(Row {
            case: case.into(),
            median_ns: est.median(GROUP_COMPILED, id)?,
            reference_ns: est.median(GROUP_COMPILED, reference)?,
            target: Some(1.2),
            note: "generated code".into(),
        })
    };
    let jit = |case: &str, id: &str, reference: &str| -> Result<Row> {
        Ok(Row {
            target: None,
            note: "compiled at run time (Cranelift), reported".into(),
            ..row(case, id, reference)?
        })
    };
    Ok(vec![
        row(
            "a: wagon M and F, generated (`ferrovia codegen`)",
            "generated_evaluate",
            "closed_form_evaluate",
        )?,
        row(
            "a: wagon M, F and solve, generated + the closed form's 7x7 LU",
            "generated_accelerations",
            "closed_form_accelerations",
        )?,
        jit(
            "a: wagon M and F, compiled at run time (`--backend compiled`)",
            "jit_evaluate",
            "closed_form_evaluate",
        )?,
        jit(
            "a: wagon M, F and solve, compiled at run time + `DenseLu`",
            "jit_accelerations",
            "closed_form_accelerations",
        )?,
    ])
}

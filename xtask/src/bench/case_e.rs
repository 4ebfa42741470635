//! Case e: the linear analysis (`crates/ferrovia-linear/benches/linear.rs`):
//! the wagon's exact linearisation against central finite differences over
//! its compiled evaluation, and the sparse modes of the 100-wagon train
//! against the dense eigensolver.

use anyhow::Result;

use super::{Case, Estimates, Row};

const WAGON: &str = "linear_wagon_case_e";
const TRAIN: &str = "modes_train_case_e";

pub const CASE: Case = Case {
    bench_args: &["-p", "ferrovia-linear", "--bench", "linear"],
    description: "Case e: linear analysis. The two-axle wagon's K and C at S1 by \
        `System::linearize` (forward-mode dual numbers through the recorded evaluation, exact) \
        against central finite differences of M q0'' - F over the trace compiled to native \
        code (`ferrovia_codegen::jit`; 4n evaluations and the LU for q0''), both asserted \
        equal to 1e-5 before timing. And `modes --below 5` on the freight train of 100 \
        wagons at rest (700 coordinates): the sparse linearisation plus shift-invert Arnoldi \
        over a sparse LU, never the 1400 x 1400 A, against the dense linearisation and faer's \
        eigensolver on A (all 1400 eigenvalues), reported.",
    rows,
    runs: 1,
};

fn rows(est: &Estimates) -> Result<Vec<Row>> {
    let dual = est.median(WAGON, "dual_exact")?;
    let fd = est.median(WAGON, "fd_compiled")?;
    let sparse = est.median(TRAIN, "sparse_100")?;
    let dense = est.median(TRAIN, "dense_100")?;
    Ok(vec![
        Row {
            case: "e: wagon linearisation, exact (dual numbers)".into(),
            median_ns: dual,
            reference_ns: fd,
            target: Some(1.0),
            note: "reference: central differences over the compiled evaluation".into(),
        },
        Row {
            case: "e: modes of the 100-wagon train, sparse, below 5 Hz".into(),
            median_ns: sparse,
            reference_ns: dense,
            target: None,
            note: format!(
                "{:.2} s; reference: dense A and faer's eigensolver, {:.2} s",
                sparse * 1e-9,
                dense * 1e-9
            ),
        },
    ])
}

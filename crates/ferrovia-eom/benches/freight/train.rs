//! The train of case c and its braking state, shared by the interpreted
//! (`ferrovia-eom/benches/train.rs`) and the compiled
//! (`ferrovia-codegen/benches/train_compiled.rs`) benchmarks.

use ferrovia_eom::System;

/// Wagons in the train, per case c size.
pub const SIZES: [usize; 4] = [1, 10, 100, 1000];

pub fn train(n_wagons: usize) -> System {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/freight-train.yaml");
    let (model, _) = ferrovia_model::load_model(&path, &[("n_wagons".into(), n_wagons as f64)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// Braking at about 20 m/s, wagons a few mm apart (couplers engaged),
/// small vertical motions.
pub fn state(system: &System) -> (Vec<f64>, Vec<f64>) {
    let n = system.n();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    for (i, c) in system.coordinates().iter().enumerate() {
        let w = i as f64 / 7.0;
        match c.rsplit('.').next() {
            Some("x") => {
                q[i] = 0.02 * (w * 1.7).sin();
                qd[i] = 20.0 + 0.1 * w.cos();
            }
            Some("phik1") => qd[i] = 19.9 / 0.46,
            Some("phik2") => qd[i] = 19.9 / 0.455,
            _ => {
                q[i] = 1e-4 * (w + i as f64).sin();
                qd[i] = 1e-3 * (w - i as f64).cos();
            }
        }
    }
    (q, qd)
}

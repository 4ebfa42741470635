//! Every model under `models/` loads without errors or warnings, with each
//! of its scenarios; the trailer car's optional brakes leave exactly the
//! spec's first 42 coordinates.

use std::path::{Path, PathBuf};

use ferrovia_model::{compile, compile_scenario, load_file};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn models() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    paths
}

#[test]
fn every_model_and_scenario_compiles_cleanly() {
    let paths = models();
    assert!(paths.len() >= 3, "{paths:?}");
    for path in paths {
        let loaded = load_file(&path).unwrap_or_else(|r| panic!("{}", r.render()));
        let (_, report) = compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
        assert!(report.diagnostics.is_empty(), "{}", report.render());
        for name in loaded.document.scenarios.keys() {
            let (_, _, report) = compile_scenario(&loaded, &[], Some(name))
                .unwrap_or_else(|r| panic!("{name}: {}", r.render()));
            assert!(report.diagnostics.is_empty(), "{name}: {}", report.render());
        }
    }
}

#[test]
fn trailer_car_without_brakes_keeps_the_first_42_coordinates() {
    let loaded = load_file(&root().join("models/trailer-car.yaml")).expect("loads");
    let (full, _) = compile(&loaded, &[]).expect("compiles");
    let (bare, report) = compile(&loaded, &[("brakes".into(), 0.0)]).expect("compiles");
    assert!(report.diagnostics.is_empty(), "{}", report.render());
    assert_eq!(full.coordinates.len(), 82);
    assert_eq!(bare.coordinates, full.coordinates[..42]);
    assert_eq!((bare.bodies.len(), bare.elements.len()), (7, 55));
    assert_eq!((full.bodies.len(), full.elements.len()), (31, 95));
    // Calipers and pads are gone from the static wheel load as well.
    let p0 = |m: &ferrovia_model::Model| m.parameters["P0"];
    assert!((p0(&full) - 69139.040625).abs() < 1e-9);
    assert!((p0(&bare) - 68746.640625).abs() < 1e-9);
    // The scenarios run without brakes too (their pad patterns set nothing).
    for name in ["unbraked", "braked"] {
        let (m, s, _) = compile_scenario(&loaded, &[("brakes".into(), 0.0)], Some(name))
            .unwrap_or_else(|r| panic!("{name}: {}", r.render()));
        assert_eq!(m.coordinates.len(), 42);
        assert!(s.q0.is_empty());
    }
    let (m, _, _) = compile_scenario(&loaded, &[], Some("unbraked")).expect("compiles");
    assert_eq!(m.parameters["F_B"], 0.0);
    let (m, _, _) = compile_scenario(&loaded, &[], Some("braked")).expect("compiles");
    assert_eq!(m.parameters["F_B"], 13e3);
}

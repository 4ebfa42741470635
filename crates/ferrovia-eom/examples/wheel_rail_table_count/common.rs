//! The two systems of the wheel-rail table bench and count (shared by
//! `benches/wheel_rail_table.rs` and this example).

use std::path::Path;

use ferrovia_eom::System;

/// `models/wheelset-s1002.yaml` on its profile table, or (`profiles` false)
/// the same model with both contacts on a cone of conicity 0.1 on a 0.3 m
/// rail head.
pub fn system(profiles: bool) -> System {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/wheelset-s1002.yaml");
    let mut text = std::fs::read_to_string(&path).expect("the model file");
    if !profiles {
        let block = "    geometry:\n      kind: profiles\n      wheel: ../crates/ferrovia-contact/data/MBench_S1002_v3.prw\n      rail: ../crates/ferrovia-contact/data/MBench_UIC60_v3.prr\n";
        assert_eq!(text.matches(block).count(), 2, "both contacts' geometry");
        text = text.replace(
            block,
            "    geometry: { kind: cone, conicity: 0.1, rail_head_radius: 0.3 }\n",
        );
    }
    let loaded = ferrovia_model::load_str(&path.display().to_string(), &text)
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

pub fn index(sys: &System, name: &str) -> usize {
    sys.coordinates()
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))
}

/// Running at the nominal spin with a little lateral speed: every creep
/// term is evaluated.
pub fn velocities(sys: &System) -> Vec<f64> {
    let mut qd = vec![0.0; sys.n()];
    qd[index(sys, "w.y")] = 0.01;
    qd[index(sys, "w.rz")] = 0.002;
    qd
}

/// 97 lateral displacements across +-5 mm (tread and flange root, one and
/// two points per wheel), not on the grid's nodes.
pub fn displacements() -> Vec<f64> {
    (0..97)
        .map(|k| -4.8e-3 + 0.1e-3 * k as f64 + 0.013e-3)
        .collect()
}

//! The trailer car's checks 2 and 3 (shared/specs/trailer-car.md) as runs of
//! its scenarios.
//!
//! Check 2: with irr_scale = 0 and a_k = 0 the car is symmetric, so lateral,
//! roll and yaw of carbody, bogies and wheelsets stay below 1e-9 (0.5 s of
//! each scenario, to keep CI short). Check 3: the braked steady state on
//! even track, means over 3-5 s, against the spec's closed forms
//! (f = (F_B - k_ret g0)/(1 + k_ret/k_y), F_f = mu_k f, T_dp = -r_f F_f,
//! hold = 16 r_f F_f / R0, H_z = m_cal g - hanger.fz = +-2 F_f) and its
//! reference values (b1.ry, Q, primary forces): a 5 s run (100,000 RK4 steps
//! on the compiled back end, about 5 s in the test profile).

use ferrovia_model::scenario::Statistics;
use ferrovia_run::{RunOptions, run};

fn even_track() -> Vec<(String, f64)> {
    ["irr_scale", "a_1", "a_2", "a_3", "a_6"]
        .iter()
        .map(|p| (p.to_string(), 0.0))
        .collect()
}

/// Runs `scenario` of the trailer car on even track until `t_end` and returns
/// the mean and max |x| of `channels` over `window`.
fn run_statistics(
    scenario: &str,
    t_end: f64,
    window: (f64, f64),
    channels: &[&str],
) -> Vec<(String, f64, f64)> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    let (model, mut sc, _) =
        ferrovia_model::compile_scenario(&loaded, &even_track(), Some(scenario))
            .map_err(|r| r.render())
            .expect("scenario compiles");
    let channels: Vec<String> = channels.iter().map(|c| c.to_string()).collect();
    sc.record = channels.clone();
    sc.statistics = Some(Statistics {
        window,
        channels: channels.clone(),
        spectra: Vec::new(),
        lines: Vec::new(),
        tolerance: 0.5,
        sums: Vec::new(),
    });
    let dir = std::env::temp_dir().join(format!(
        "ferrovia-trailer-{scenario}-{t_end}-{}",
        std::process::id()
    ));
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots: false,
        t_end: Some(t_end),
        ..RunOptions::default()
    };
    let summary = run(&model, &sc, &opts).expect("run");
    let _ = std::fs::remove_dir_all(&dir);
    let st = summary.statistics.expect("statistics");
    assert!(st.unmatched.is_empty(), "{:?}", st.unmatched);
    st.channels
        .iter()
        .map(|c| (c.channel.clone(), c.stats.mean, c.stats.max_abs))
        .collect()
}

const LATERAL: [&str; 9] = [
    "cb.y", "cb.rx", "cb.rz", "b*.y", "b*.rx", "b*.rz", "w*.y", "w*.rx", "w*.rz",
];

#[test]
fn check_2_symmetry_without_irregularity_or_thickness_variation() {
    for scenario in ["unbraked", "braked"] {
        let st = run_statistics(scenario, 0.5, (0.0, 0.5), &LATERAL);
        assert_eq!(st.len(), 3 + 6 + 12);
        for (c, _, max) in &st {
            assert!(*max < 1e-9, "{scenario}: max |{c}| = {max}");
        }
    }
}

#[test]
fn check_3_braked_steady_state_on_even_track() {
    let channels = [
        "pad_w1La.f",
        "pad_w1La.F_f",
        "pad_w1La.T_dp",
        "hold.force",
        "hanger_w*L.fz",
        "b1.ry",
        "contact_w1L.Q",
        "contact_w2L.Q",
        "prim_*_w1L.*",
        "prim_*_w2L.*",
    ];
    let st = run_statistics("braked", 5.0, (3.0, 5.0), &channels);
    let mean = |name: &str| {
        st.iter()
            .find(|(c, _, _)| c == name)
            .map(|(_, m, _)| *m)
            .unwrap_or_else(|| panic!("no channel {name}"))
    };
    for (c, m, _) in &st {
        println!("{c}: mean {m}");
    }
    let (f_b, k_ret, g0, k_y, mu_k, r_f, r0) = (13e3, 1.0e4, 5e-3, 5.0e7, 0.37, 0.25, 0.46);
    let (m_cal, g) = (40.0, 9.81);
    let f = (f_b - k_ret * g0) / (1.0 + k_ret / k_y);
    let ff = mu_k * f;
    let close = |what: &str, got: f64, expected: f64, rel: f64| {
        println!("{what}: {got} (expected {expected})");
        assert!(
            (got - expected).abs() <= rel * expected.abs(),
            "{what} = {got}, expected {expected}"
        );
    };
    // The closed forms, and the spec's printed values.
    close("f", mean("pad_w1La.f"), f, 1e-4);
    close("f (spec)", mean("pad_w1La.f"), 12947.4, 1e-4);
    close("F_f", mean("pad_w1La.F_f"), ff, 1e-4);
    close("F_f (spec)", mean("pad_w1La.F_f"), 4790.5, 1e-4);
    close("T_dp", mean("pad_w1La.T_dp"), -r_f * ff, 1e-4);
    close("T_dp (spec)", mean("pad_w1La.T_dp"), -1197.6, 1e-4);
    close("hold", mean("hold.force").abs(), 16.0 * r_f * ff / r0, 1e-3);
    close("hold (spec)", mean("hold.force").abs(), 41.66e3, 1e-3);
    for (i, sign) in [(1, 1.0), (2, -1.0), (3, 1.0), (4, -1.0)] {
        let h_z = m_cal * g - mean(&format!("hanger_w{i}L.fz"));
        close(&format!("H_z w{i}L"), h_z, sign * 2.0 * ff, 1e-3);
        close(&format!("H_z w{i}L (spec)"), h_z, sign * 9581.1, 1e-3);
    }
    close("b1.ry", mean("b1.ry"), -4.94e-3, 5e-3);
    close("Q w1L", mean("contact_w1L.Q"), 71.94e3, 1e-3);
    close("Q w2L", mean("contact_w2L.Q"), 67.31e3, 1e-3);
    let primary =
        |w: &str| mean(&format!("prim_spring_{w}.fz")) + mean(&format!("prim_vdamper_{w}.force"));
    close("primary z w1L", primary("w1L"), 53.28e3, 1e-3);
    close("primary z w2L", primary("w2L"), 67.81e3, 1e-3);
}

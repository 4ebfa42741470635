//! A scenario's `statistics:` block end to end: a free undamped oscillator
//! z = A cos(2 pi f t) (m = 1 kg, k = (2 pi f)^2, f = 10 Hz) gives, over
//! whole periods, max |z| = A, rms = A/sqrt(2), mean 0, a spectral line of
//! amplitude A at f and none at 2f, and z'' = -k z; the summary carries
//! them.

#[macro_use]
mod support;

use ferrovia_run::{Backend, RunOptions, run};

const MODEL: &str = concat!(
    oscillator!(),
    r#"scenarios:
  free:
    initial: { equilibrium: false, q: { z: A } }
    integrator: { kind: rk4, dt: 2.5e-4 }
    t_end: 2.5
    output_every: 5.0e-4
    record: [spring.force]
    statistics:
      window: [0.5, 2.5]
      channels: [z, "z''", "spring.*", "nothing*"]
      spectra: { channels: [z], lines: [f, 2*f], tolerance: 0.5 }
      sums:
        - { name: zero, channels: ["z''", z], gains: [1, k] }
        - { name: z_mean, channels: [z], sliding_mean: 1/f }
        - { name: velocity, channels: ["z'"] }
"#
);

#[test]
fn the_summary_carries_window_statistics_and_lines() {
    let loaded = ferrovia_model::load_str("oscillator.yaml", MODEL)
        .map_err(|r| r.render())
        .expect("model loads");
    let (model, sc, _) = ferrovia_model::compile_scenario(&loaded, &[], Some("free"))
        .map_err(|r| r.render())
        .expect("scenario compiles");
    let dir = std::env::temp_dir().join(format!("ferrovia-statistics-{}", std::process::id()));
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots: false,
        backend: Backend::Interpreted,
        ..RunOptions::default()
    };
    let summary = run(&model, &sc, &opts).expect("run");
    let st = summary
        .statistics
        .as_ref()
        .expect("statistics in the summary");
    // 0.5 .. 2.5 s every 0.5 ms: 4001 samples, 20 whole periods (+1 sample;
    // an end sample may fall out by the rounding of the output times).
    assert!((4000..=4001).contains(&st.samples), "{}", st.samples);
    assert_eq!(st.unmatched, vec!["nothing*".to_string()]);
    let a = 0.002;
    let z = st.channels.iter().find(|c| c.channel == "z").expect("z");
    assert!(
        (z.stats.max_abs - a).abs() < 1e-7 * a,
        "{}",
        z.stats.max_abs
    );
    assert!(
        (z.stats.rms - a / 2f64.sqrt()).abs() < 1e-3 * a,
        "{}",
        z.stats.rms
    );
    assert!(z.stats.mean.abs() < 1e-3 * a, "{}", z.stats.mean);
    // The spring force is -k z: its statistics follow (recorded although
    // `record` lists only spring.force).
    let k = (2.0 * std::f64::consts::PI * 10.0f64).powi(2);
    let fz = st
        .channels
        .iter()
        .find(|c| c.channel == "spring.force")
        .expect("spring.force");
    assert!((fz.stats.max_abs - k * a).abs() < 1e-6 * k * a);
    // The acceleration channel z'' (the solved q'') is -k z at every sample.
    let zdd = st
        .channels
        .iter()
        .find(|c| c.channel == "z''")
        .expect("z''");
    assert!(
        (zdd.stats.max_abs - k * a).abs() < 1e-6 * k * a,
        "{}",
        zdd.stats.max_abs
    );
    assert!((zdd.stats.rms - k * z.stats.rms).abs() < 1e-9 * k * a);
    // The sums: z'' + k z = 0 at every sample (the oscillator's law), and
    // the sliding mean of z over one period is 0 (to the RK4 error and the
    // one-sample rounding of n = 1/(f dt) = 200).
    let sum = |name: &str| {
        st.channels
            .iter()
            .find(|c| c.channel == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    assert!(
        sum("zero").stats.max_abs < 1e-9 * k * a,
        "{:?}",
        sum("zero")
    );
    assert!(
        sum("z_mean").stats.max_abs < 1e-6 * a,
        "{:?}",
        sum("z_mean")
    );
    // z' is recorded for its sum alone (neither `record` nor `channels`
    // lists it): max |z'| = 2 pi f A.
    let w = 2.0 * std::f64::consts::PI * 10.0;
    assert!(
        (sum("velocity").stats.max_abs - w * a).abs() < 1e-5 * w * a,
        "{:?}",
        sum("velocity")
    );
    let lines = &st.spectra[0].lines;
    assert_eq!(st.spectra[0].channel, "z");
    assert!(
        (lines[0].amplitude - a).abs() < 5e-3 * a,
        "{}",
        lines[0].amplitude
    );
    assert!((lines[0].frequency - 10.0).abs() < 0.25);
    assert!(lines[1].amplitude < 1e-3 * a, "{}", lines[1].amplitude);
    // And summary.json has them.
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(json["statistics"]["samples"], st.samples);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_empty_window_and_a_negative_line_are_located_errors() {
    let bad = MODEL
        .replace("window: [0.5, 2.5]", "window: [2.5, 0.5]")
        .replace("lines: [f, 2*f]", "lines: [f, -f]");
    let loaded = ferrovia_model::load_str("oscillator.yaml", &bad)
        .map_err(|r| r.render())
        .expect("model loads");
    let Err(report) = ferrovia_model::compile_scenario(&loaded, &[], Some("free")) else {
        panic!("the scenario is refused");
    };
    let text = report.render();
    assert!(text.contains("scenarios.free.statistics.window"), "{text}");
    assert!(text.contains("is empty"), "{text}");
    assert!(
        text.contains("scenarios.free.statistics.spectra.lines[1]"),
        "{text}"
    );
    // Located in the file: the window's line (counted in MODEL).
    let line = MODEL
        .lines()
        .position(|l| l.contains("window:"))
        .expect("window line")
        + 1;
    assert!(text.contains(&format!("oscillator.yaml:{line}:")), "{text}");
}

#[test]
fn bad_sums_are_located_errors() {
    let bad = MODEL
        .replace("gains: [1, k]", "gains: [1]")
        .replace("sliding_mean: 1/f", "sliding_mean: -1/f");
    let loaded = ferrovia_model::load_str("oscillator.yaml", &bad)
        .map_err(|r| r.render())
        .expect("model loads");
    let Err(report) = ferrovia_model::compile_scenario(&loaded, &[], Some("free")) else {
        panic!("the scenario is refused");
    };
    let text = report.render();
    assert!(
        text.contains("scenarios.free.statistics.sums[0].gains"),
        "{text}"
    );
    assert!(text.contains("1 gains for 2 channels"), "{text}");
    assert!(text.contains("one gain per channel"), "{text}");
    assert!(
        text.contains("scenarios.free.statistics.sums[1].sliding_mean"),
        "{text}"
    );
    let line = MODEL
        .lines()
        .position(|l| l.contains("name: zero"))
        .expect("sum line")
        + 1;
    assert!(text.contains(&format!("oscillator.yaml:{line}:")), "{text}");
    // An unknown key in a sum is refused by name.
    let unknown = MODEL.replace("sliding_mean: 1/f", "sliding_man: 1/f");
    let Err(report) = ferrovia_model::load_str("oscillator.yaml", &unknown)
        .and_then(|l| ferrovia_model::compile_scenario(&l, &[], Some("free")).map(|_| ()))
    else {
        panic!("the unknown key is refused");
    };
    assert!(
        report.render().contains("sliding_man"),
        "{}",
        report.render()
    );
}

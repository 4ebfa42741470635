//! The plots of a scenario's `statistics:` block: a free undamped
//! oscillator z = A cos(2 pi f t) (f = 10 Hz) with a spectrum of z and lines
//! at f and 2f. The PNGs must decode at the sizes drawn, carry more than a
//! blank canvas, and the spectrum must show the red line markers; the
//! markers are the block's lines, which for the trailer car are the spec's
//! k f_w = k V/(2 pi R0).

#[macro_use]
mod support;

use std::path::Path;

use ferrovia_run::{Backend, RunOptions, run};

const MODEL: &str = concat!(
    oscillator!(),
    r#"scenarios:
  free:
    initial: { equilibrium: false, q: { z: A } }
    integrator: { kind: rk4, dt: 2.5e-4 }
    t_end: 1.5
    output_every: 5.0e-4
    statistics:
      window: [0.5, 1.5]
      channels: [z]
      spectra: { channels: [z], lines: [f, 2*f], tolerance: 0.5 }
      plots: [z, "spring.*", "nothing*"]
"#
);

/// (width, height, RGB pixels) of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a PNG frame");
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    let px = buf[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

fn run_oscillator(plots: bool, tag: &str) -> (std::path::PathBuf, ferrovia_run::RunSummary) {
    let loaded = ferrovia_model::load_str("oscillator.yaml", MODEL)
        .map_err(|r| r.render())
        .expect("model loads");
    let (model, sc, _) = ferrovia_model::compile_scenario(&loaded, &[], Some("free"))
        .map_err(|r| r.render())
        .expect("scenario compiles");
    assert_eq!(sc.plots, vec!["z", "spring.*", "nothing*"]);
    let dir =
        std::env::temp_dir().join(format!("ferrovia-stat-plots-{tag}-{}", std::process::id()));
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots,
        backend: Backend::Interpreted,
        ..RunOptions::default()
    };
    let summary = run(&model, &sc, &opts).expect("run");
    (dir, summary)
}

#[test]
fn series_and_spectrum_plots_are_written_and_decode() {
    let (dir, summary) = run_oscillator(true, "on");
    let series = dir.join("statistics_series.png");
    let spectrum = dir.join("spectrum_z.png");
    for p in [&series, &spectrum] {
        assert!(
            summary.outputs.plots.contains(&p.display().to_string()),
            "{:?}",
            summary.outputs.plots
        );
    }
    // Two panels (`z`, `spring.*`; `nothing*` matches nothing), 320 px each.
    let (w, h, px) = decode(&series);
    assert_eq!((w, h), (1100, 640));
    let curve = px.iter().filter(|p| **p == [31, 119, 180]).count();
    assert!(curve > 1000, "too few curve pixels: {curve}");
    let (w, h, px) = decode(&spectrum);
    assert_eq!((w, h), (1100, 520));
    let blue = px.iter().filter(|p| **p == [31, 119, 180]).count();
    let red = px.iter().filter(|p| **p == [214, 39, 40]).count();
    assert!(blue > 50, "spectrum curve pixels: {blue}");
    // Two vertical markers across the plot area (~400 px each) and labels.
    assert!(red > 700, "marker pixels: {red}");
    // One marker column per line (f, 2f), both inside the 0 .. 2.5 f axis.
    let cols: Vec<usize> = (0..w as usize)
        .filter(|&x| {
            (0..h as usize)
                .filter(|&y| px[y * w as usize + x] == [214, 39, 40])
                .count()
                > 200
        })
        .collect();
    assert_eq!(cols.len(), 2, "{cols:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_plots_writes_none() {
    let (dir, summary) = run_oscillator(false, "off");
    assert!(summary.outputs.plots.is_empty());
    assert!(!dir.join("statistics_series.png").exists());
    assert!(!dir.join("spectrum_z.png").exists());
    assert!(summary.statistics.is_some());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_trailer_cars_markers_are_k_times_the_wheel_rotation_frequency() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    for scenario in ["unbraked", "braked"] {
        let (_, sc, _) = ferrovia_model::compile_scenario(&loaded, &[], Some(scenario))
            .map_err(|r| r.render())
            .expect("scenario compiles");
        let st = sc.statistics.as_ref().expect("statistics block");
        // Nyquist of the 0.5 ms sampling: 1000 Hz.
        let marks = ferrovia_run::stat_plots::marker_frequencies(st, 1000.0);
        // Spec: f_w = V/(2 pi R0), V = 300/3.6 m/s, R0 = 0.46 m: 28.83 Hz.
        let f_w = 300.0 / 3.6 / (2.0 * std::f64::consts::PI * 0.46);
        let want: Vec<f64> = [1.0, 2.0, 3.0, 6.0].iter().map(|k| k * f_w).collect();
        assert_eq!(marks.len(), want.len(), "{marks:?}");
        for (m, w) in marks.iter().zip(&want) {
            assert!((m - w).abs() < 1e-9 * w, "{scenario}: {m} against {w}");
        }
        assert!((want[3] - 172.99).abs() < 0.01);
        // Panels the spec asks for: b1.ry, contact Q and Y, hanger and pad.
        for p in ["b1.ry", "contact_w*.Q", "contact_w*.Y", "hanger_w*.fz"] {
            assert!(sc.plots.iter().any(|q| q == p), "{scenario}: {p}");
        }
    }
}

#[test]
fn an_empty_plot_pattern_is_a_located_error() {
    let bad = MODEL.replace(r#"plots: [z, "spring.*""#, r#"plots: [z, "  ""#);
    let loaded = ferrovia_model::load_str("oscillator.yaml", &bad)
        .map_err(|r| r.render())
        .expect("model loads");
    let Err(report) = ferrovia_model::compile_scenario(&loaded, &[], Some("free")) else {
        panic!("the scenario is refused");
    };
    let text = report.render();
    assert!(
        text.contains("scenarios.free.statistics.plots[1]"),
        "{text}"
    );
    assert!(text.contains("an empty channel pattern"), "{text}");
    let line = bad
        .lines()
        .position(|l| l.contains("plots:"))
        .expect("plots line")
        + 1;
    assert!(text.contains(&format!("oscillator.yaml:{line}:")), "{text}");
}

#[test]
fn file_names_from_patterns() {
    use ferrovia_run::stat_plots::file_part;
    assert_eq!(file_part("pad_w1La.F_f"), "pad_w1La.F_f");
    assert_eq!(file_part("contact_w*.Q"), "contact_wx.Q");
    assert_eq!(file_part("b1.z''"), "b1.zdd");
    assert_eq!(file_part("a/b c"), "a_b_c");
}

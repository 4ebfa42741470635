//! Statistical and accuracy properties of realisations, sampled profiles,
//! Welch estimates and CSV input.

use std::f64::consts::TAU;
use std::time::Instant;

use ferrovia_track::{
    ChineseComponent, ChineseHsrSpectrum, FraComponent, FraSpectrum, GermanComponent,
    GermanConstants, GermanLevel, GermanSpectrum, HarmonicSuperposition, MeasuredProfile, Profile,
    Spectrum, SplitMix64, TrackError, WavelengthBand, variance_in_band, welch,
};

fn band(lo: f64, hi: f64) -> WavelengthBand {
    WavelengthBand::new(lo, hi).unwrap()
}

fn trailer(spectrum: &dyn Spectrum, seed: u64) -> HarmonicSuperposition {
    HarmonicSuperposition::new(spectrum, band(1.0, 80.0), 2048, seed).unwrap()
}

/// rms of zeta, zeta', zeta'' of an untapered, unscaled realisation.
fn rms3(r: &HarmonicSuperposition) -> [f64; 3] {
    let mut v = [0.0; 3];
    for (&a, &om) in r.amplitudes().iter().zip(r.omegas()) {
        v[0] += 0.5 * a * a;
        v[1] += 0.5 * (a * om).powi(2);
        v[2] += 0.5 * (a * om * om).powi(2);
    }
    v.map(f64::sqrt)
}

/// Closed form of the German vertical / alignment variance on [lo, hi].
fn german_variance(a: f64, c: &GermanConstants, lo: f64, hi: f64) -> f64 {
    let prim = |o: f64| {
        a * c.omega_c.powi(2) / (c.omega_c.powi(2) - c.omega_r.powi(2))
            * ((o / c.omega_r).atan() / c.omega_r - (o / c.omega_c).atan() / c.omega_c)
    };
    prim(hi) - prim(lo)
}

#[test]
fn band_rms_of_the_trailer_spec() {
    // Trailer-car spec: 2.074 mm, 1.503 mm, 1.173 mrad, checked to the
    // spec's 4 significant digits (sums over the 2048 bands: 2.07382,
    // 1.50341, 1.17255 mm / mrad).
    let sig4 = |x: f64| {
        let e = x.abs().log10().floor();
        let f = 10f64.powf(3.0 - e);
        (x * f).round() / f
    };
    let cases: [(Box<dyn Spectrum>, f64); 3] = [
        (
            Box::new(GermanSpectrum::vertical(GermanLevel::Low)),
            2.074e-3,
        ),
        (
            Box::new(GermanSpectrum::alignment(GermanLevel::Low)),
            1.503e-3,
        ),
        (
            Box::new(GermanSpectrum::cross_level(GermanLevel::Low, 0.75).unwrap()),
            1.173e-3,
        ),
    ];
    for (spectrum, expected) in &cases {
        let r = trailer(spectrum.as_ref(), 1);
        let rms = r.rms();
        assert_eq!(sig4(rms), sig4(*expected), "{}: {rms}", spectrum.name());
        // The band rms does not depend on the seed.
        assert_eq!(trailer(spectrum.as_ref(), 2).rms(), rms);
    }
}

#[test]
fn band_variance_matches_the_analytic_integral() {
    let (lo, hi) = (TAU / 80.0, TAU);
    for level in [GermanLevel::Low, GermanLevel::High] {
        let c = GermanConstants::of(level);
        for (spec, a) in [
            (GermanSpectrum::vertical(level), c.a_v),
            (GermanSpectrum::alignment(level), c.a_a),
        ] {
            let exact = german_variance(a, &c, lo, hi);
            let sum = trailer(&spec, 1).band_variance();
            // Midpoint rule with 2048 bands: relative error ~ dOmega^2 S''/(24 S).
            assert!(
                (sum / exact - 1.0).abs() < 2e-4,
                "{}: {sum} vs {exact}",
                spec.name()
            );
            assert!((variance_in_band(&spec, lo, hi) / exact - 1.0).abs() < 1e-10);
        }
        let cl = GermanSpectrum::new(
            level,
            GermanComponent::CrossLevel {
                half_distance: 0.75,
            },
        )
        .unwrap();
        let num = variance_in_band(&cl, lo, hi);
        let sum = trailer(&cl, 1).band_variance();
        assert!((sum / num - 1.0).abs() < 2e-4, "{sum} vs {num}");
    }
}

#[test]
fn variance_of_a_long_realisation_matches_the_band_integral() {
    // 20 km sampled every 0.25 m; spatial mean of zeta^2 against the integral
    // of the PSD over the band, within 3 %.
    let (lo, hi) = (TAU / 80.0, TAU);
    let spectra: [Box<dyn Spectrum>; 3] = [
        Box::new(GermanSpectrum::vertical(GermanLevel::Low)),
        Box::new(GermanSpectrum::alignment(GermanLevel::High)),
        Box::new(GermanSpectrum::cross_level(GermanLevel::Low, 0.75).unwrap()),
    ];
    for (seed, spectrum) in (1u64..).zip(&spectra) {
        let r = trailer(spectrum.as_ref(), seed);
        let v = r.sample_values(0.0, 0.25, 80_001).unwrap();
        let mean_sq = v.iter().map(|x| x[0] * x[0]).sum::<f64>() / v.len() as f64;
        let integral = variance_in_band(spectrum.as_ref(), lo, hi);
        let rel = mean_sq / integral - 1.0;
        println!(
            "{}: spatial variance / integral - 1 = {rel:+.4}",
            spectrum.name()
        );
        assert!(rel.abs() < 0.03, "{}: {rel}", spectrum.name());
    }
}

#[test]
fn welch_recovers_the_input_spectrum() {
    // 20 km at 0.25 m, segments of 4096 samples (1024 m), 50 % overlap:
    // 38 segments. Over the inner band 1.25 m .. 40 m (away from the band
    // edges, where bins are only partly filled) the mean of ln(S_est/S) is
    // within 0.05 and its rms within 0.35; Parseval holds within 1 %.
    let spectrum = GermanSpectrum::vertical(GermanLevel::Low);
    let r = trailer(&spectrum, 3);
    let ds = 0.25;
    let x: Vec<f64> = r
        .sample_values(0.0, ds, 80_001)
        .unwrap()
        .iter()
        .map(|v| v[0])
        .collect();
    let est = welch(&x, ds, 4096).unwrap();
    assert_eq!(est.segments, 38);
    let logs: Vec<f64> = est
        .omega
        .iter()
        .zip(&est.density)
        .filter(|(o, _)| **o >= TAU / 40.0 && **o <= TAU / 1.25)
        .map(|(o, s)| (s / spectrum.density(*o)).ln())
        .collect();
    let n = logs.len() as f64;
    let mean = logs.iter().sum::<f64>() / n;
    let rms = (logs.iter().map(|l| l * l).sum::<f64>() / n).sqrt();
    println!(
        "Welch: {} bins, mean log ratio {mean:+.4}, rms {rms:.4}",
        logs.len()
    );
    assert!(mean.abs() < 0.05, "mean log ratio {mean}");
    assert!(rms < 0.35, "rms log ratio {rms}");
    // Parseval exactly: the integral of the estimate is the mean over the
    // segments of the window-weighted variance ...
    let w: Vec<f64> = (0..4096)
        .map(|n| 0.5 * (1.0 - (TAU * n as f64 / 4096.0).cos()))
        .collect();
    let w2: f64 = w.iter().map(|v| v * v).sum();
    let weighted: f64 = (0..est.segments)
        .map(|k| {
            let seg = &x[2048 * k..2048 * k + 4096];
            let m = seg.iter().sum::<f64>() / 4096.0;
            seg.iter()
                .zip(&w)
                .map(|(v, w)| (w * (v - m)).powi(2))
                .sum::<f64>()
                / w2
        })
        .sum::<f64>()
        / est.segments as f64;
    assert!((est.variance() / weighted - 1.0).abs() < 1e-10);
    // ... which estimates the variance of the signal (within 3 % here).
    let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    assert!(
        (est.variance() / var - 1.0).abs() < 0.03,
        "{} vs {var}",
        est.variance()
    );
}

#[test]
fn direct_derivatives_agree_with_finite_differences() {
    let spectrum = GermanSpectrum::vertical(GermanLevel::High);
    let r = trailer(&spectrum, 7);
    let rms = rms3(&r);
    let d = 1e-3;
    let mut rng = SplitMix64::new(11);
    for _ in 0..200 {
        let s = 1000.0 * rng.next_f64();
        let [_, z1, z2] = r.eval_direct(s);
        let (p, m) = (r.eval_direct(s + d), r.eval_direct(s - d));
        let fd1 = (p[0] - m[0]) / (2.0 * d);
        let fd2 = (p[1] - m[1]) / (2.0 * d);
        // Truncation (Omega d)^2/6 < 7e-6 of the top harmonic.
        assert!((fd1 - z1).abs() < 2e-5 * rms[1], "s = {s}: {fd1} vs {z1}");
        assert!((fd2 - z2).abs() < 2e-5 * rms[2], "s = {s}: {fd2} vs {z2}");
    }
}

#[test]
fn taper_derivatives_agree_with_finite_differences() {
    let spectrum = GermanSpectrum::alignment(GermanLevel::Low);
    let r = trailer(&spectrum, 2)
        .with_taper(20.0)
        .unwrap()
        .with_scale(0.7)
        .unwrap();
    let rms = rms3(&r);
    let d = 1e-3;
    // Inside (0, L), away from the kinks of w'' at 0 and L.
    for j in 1..200 {
        let s = 0.1 * j as f64 + 0.0123;
        if (s - 20.0).abs() < 2.0 * d {
            continue;
        }
        let [_, z1, z2] = r.eval_direct(s);
        let (p, m) = (r.eval_direct(s + d), r.eval_direct(s - d));
        let fd1 = (p[0] - m[0]) / (2.0 * d);
        let fd2 = (p[1] - m[1]) / (2.0 * d);
        assert!((fd1 - z1).abs() < 2e-5 * rms[1], "s = {s}: {fd1} vs {z1}");
        assert!((fd2 - z2).abs() < 2e-5 * rms[2], "s = {s}: {fd2} vs {z2}");
    }
    // Zero before the start, the untapered realisation times the scale after L.
    assert_eq!(r.eval_direct(-1e-9), [0.0; 3]);
    let after = r.eval_direct(25.0);
    let base = r.eval_untapered(25.0);
    for c in 0..3 {
        assert_eq!(after[c], 0.7 * base[c]);
    }
    // C1 at s = 0 and s = L: zeta and zeta' continuous.
    for s0 in [0.0, 20.0] {
        let (a, b) = (r.eval_direct(s0 - 1e-7), r.eval_direct(s0 + 1e-7));
        assert!((a[0] - b[0]).abs() < 1e-6 * rms[0]);
        assert!((a[1] - b[1]).abs() < 1e-5 * rms[1]);
    }
}

/// Max error of the sampled profile against direct summation at random
/// points, relative to the rms of each quantity.
fn sampled_errors(r: &HarmonicSuperposition, s_end: f64, points: usize) -> [f64; 3] {
    let p = r.sample(0.0, s_end).unwrap();
    let rms = rms3(r);
    let mut rng = SplitMix64::new(99);
    let mut worst = [0.0f64; 3];
    for _ in 0..points {
        let s = s_end * rng.next_f64();
        let (a, b) = (p.eval(s), r.eval_direct(s));
        for c in 0..3 {
            worst[c] = worst[c].max((a[c] - b[c]).abs() / rms[c]);
        }
    }
    worst
}

#[test]
fn sampled_profile_is_within_its_stated_bound() {
    // The bound stated on SampledProfile for h = lambda_min/32.
    const BOUND: [f64; 3] = [2e-9, 1e-7, 1e-5];
    let cases: Vec<(Box<dyn Spectrum>, WavelengthBand)> = vec![
        (
            Box::new(GermanSpectrum::vertical(GermanLevel::Low)),
            band(1.0, 80.0),
        ),
        (
            Box::new(GermanSpectrum::cross_level(GermanLevel::High, 0.75).unwrap()),
            band(1.0, 80.0),
        ),
        (
            Box::new(FraSpectrum::new(4, FraComponent::Alignment).unwrap()),
            band(1.5, 300.0),
        ),
        (
            Box::new(ChineseHsrSpectrum::new(ChineseComponent::Gauge)),
            band(2.0, 200.0),
        ),
    ];
    for (seed, (spectrum, b)) in (1u64..).zip(&cases) {
        let r = HarmonicSuperposition::new(spectrum.as_ref(), *b, 2048, seed).unwrap();
        let worst = sampled_errors(&r, 300.0, 3000);
        println!(
            "{}: max error / rms = {:.3e} {:.3e} {:.3e}",
            spectrum.name(),
            worst[0],
            worst[1],
            worst[2]
        );
        for c in 0..3 {
            assert!(worst[c] < BOUND[c], "{}: {worst:?}", spectrum.name());
        }
    }
    // With taper and scale the bound holds relative to the scaled rms.
    let spectrum = GermanSpectrum::vertical(GermanLevel::High);
    let r = trailer(&spectrum, 4)
        .with_taper(20.0)
        .unwrap()
        .with_scale(2.0)
        .unwrap();
    let p = r.sample(-5.0, 100.0).unwrap();
    let rms = rms3(&r).map(|x| 2.0 * x);
    let mut rng = SplitMix64::new(3);
    for _ in 0..2000 {
        let s = -5.0 + 105.0 * rng.next_f64();
        let (a, d) = (p.eval(s), r.eval_direct(s));
        for c in 0..3 {
            assert!((a[c] - d[c]).abs() < BOUND[c] * rms[c], "s = {s}, c = {c}");
        }
    }
    assert_eq!(p.eval(-3.0), [0.0; 3]);
}

#[test]
fn same_seed_gives_bit_identical_values() {
    // Recorded values: a change of RNG, amplitudes, phases, sin/cos or
    // summation order shows up here.
    let spectrum = GermanSpectrum::vertical(GermanLevel::Low);
    let r = trailer(&spectrum, 1).with_taper(20.0).unwrap();
    let again = trailer(&spectrum, 1).with_taper(20.0).unwrap();
    let p = r.sample(0.0, 100.0).unwrap();
    let points = [3.25, 17.0, 55.5, 99.9];
    let mut bits = Vec::new();
    for &s in &points {
        let d = r.eval_direct(s);
        assert_eq!(d.map(f64::to_bits), again.eval_direct(s).map(f64::to_bits));
        bits.push(d.map(f64::to_bits));
        bits.push(p.eval(s).map(f64::to_bits));
    }
    assert_eq!(bits, RECORDED, "new bits: {bits:#018x?}");
    assert_eq!(r.phases()[0].to_bits(), 0x400c_7a7e_617b_ba41);
}

/// [zeta, zeta', zeta''] bits at s = 3.25, 17, 55.5, 99.9 (German low
/// vertical, 2048 bands, seed 1, 20 m taper): eval_direct, then the sampled
/// profile, for each point.
const RECORDED: [[u64; 3]; 8] = [
    // s = 3.25, eval_direct
    [0xbf113ad5ff38db9f, 0x3edef3cb6f5fa3f0, 0x3f0a423d1f3c66d0],
    // s = 3.25, sampled
    [0xbf113ad5ff38db64, 0x3edef3cb6f5fa500, 0x3f0a423d1f3c6737],
    // s = 17.0, eval_direct
    [0x3f6178329622dab1, 0x3f57aef91ce0ad6d, 0xbf5aa5cb39efa98f],
    // s = 17.0, sampled
    [0x3f6178329622daa7, 0x3f57aef91ce0ad74, 0xbf5aa5cb39efa999],
    // s = 55.5, eval_direct
    [0xbf69a9c5f7ff396f, 0xbf47139f0688a6b7, 0xbf5daf9f7d06d251],
    // s = 55.5, sampled
    [0xbf69a9c5f7ff396a, 0xbf47139f0688a6be, 0xbf5daf9f7d06d1ef],
    // s = 99.9, eval_direct
    [0x3f367de746d5f2d8, 0x3f389b233420468a, 0x3f56145fb6b034ee],
    // s = 99.9, sampled
    [0x3f367de746d787f6, 0x3f389b2331e47d88, 0x3f56146001123b96],
];

#[test]
fn building_a_2_km_profile_is_fast() {
    // 2 km, 2048 bands, h = 1/32 m: 64001 nodes x 2048 harmonics.
    let spectrum = GermanSpectrum::vertical(GermanLevel::Low);
    let r = trailer(&spectrum, 1);
    let t = Instant::now();
    let p = r.sample(0.0, 2000.0).unwrap();
    let dt = t.elapsed();
    println!("built {} nodes in {dt:?}", p.nodes().len());
    assert_eq!(p.nodes().len(), 64_001);
    // Generous for an unoptimised test build; release takes well under 1 s.
    assert!(dt.as_secs_f64() < 20.0);
}

#[test]
fn measured_profile_from_csv_file() {
    let dir = std::env::temp_dir().join(format!("ferrovia-track-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("profile.csv");
    let mut text = String::from("# synthetic\ns,zeta\n");
    for i in 0..=400 {
        let s = 0.25 * i as f64;
        text.push_str(&format!("{s},{}\n", 1e-3 * (0.5 * s).sin()));
    }
    std::fs::write(&path, &text).unwrap();
    let p = MeasuredProfile::from_path(&path).unwrap();
    assert!(p.is_uniform());
    assert_eq!(p.range(), Some((0.0, 100.0)));
    for j in 0..1000 {
        let s = 10.0 + 80.0 * j as f64 / 1000.0;
        let e = p.eval(s);
        assert!((e[0] - 1e-3 * (0.5 * s).sin()).abs() < 1e-8);
        assert!((e[1] - 0.5e-3 * (0.5 * s).cos()).abs() < 1e-7);
        assert!((e[2] + 0.25e-3 * (0.5 * s).sin()).abs() < 1e-6);
    }
    std::fs::write(&path, "s,zeta\n0,0\n1,1\n1,2\n").unwrap();
    let e = MeasuredProfile::from_path(&path).unwrap_err();
    assert!(
        matches!(e, TrackError::NotIncreasing { line: 4, .. }),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

mod csv_props {
    use ferrovia_track::{MeasuredProfile, Profile};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Arbitrary input never panics: it parses or gives an error.
        #[test]
        fn arbitrary_text_never_panics(text in "[0-9a-z,;# .\\-\\n\\t]{0,200}") {
            let _ = MeasuredProfile::from_csv(text.as_bytes());
        }

        /// Valid rows round-trip and the spline interpolates them.
        #[test]
        fn valid_rows_round_trip(
            steps in proptest::collection::vec(0.01f64..10.0, 1..50),
            values in proptest::collection::vec(-1.0f64..1.0, 51),
        ) {
            let mut s = 0.0;
            let mut text = String::from("s,zeta\n");
            let mut expect = Vec::new();
            for (i, d) in std::iter::once(0.0).chain(steps.iter().copied()).enumerate() {
                s += d;
                text.push_str(&format!("{s:?},{:?}\n", values[i]));
                expect.push((s, values[i]));
            }
            let p = MeasuredProfile::from_csv(text.as_bytes()).unwrap();
            for (s, z) in expect {
                prop_assert!((p.eval(s)[0] - z).abs() < 1e-12);
            }
        }
    }
}

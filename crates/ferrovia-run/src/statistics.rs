//! Window statistics and amplitude spectra of recorded channels.
//!
//! Pure functions over one channel's samples in a time window, as the
//! trailer-car scenarios (`../shared/specs/trailer-car.md`, section
//! "Scenarios") and the track-engineering practice read them:
//! - [`WindowStats`]: max |x|, rms = sqrt(mean x^2) (the mean included, as the
//!   seed's pitch rms), mean, min, max;
//! - [`amplitude_spectrum`]: one Hann window over the whole window, mean
//!   removed, amplitude 2|X_k|/sum(w_n), so a sine of amplitude A at a bin
//!   frequency reads A;
//! - [`spectral_line`]: the largest amplitude within a tolerance of a
//!   frequency (a "line" at k f_w);
//! - [`sliding_mean`]: the trailing mean over a time span, for EN 14363's
//!   track-shift force (sum of Y of a wheelset, averaged over 2 m of track,
//!   2/V s) formed by a `sums:` entry from recorded channels.
//!
//! None of this is on the integration's hot path: it runs once after a run.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// Statistics of one channel over a window; all zero (and `count` 0) for an
/// empty window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WindowStats {
    /// Number of samples in the window.
    pub count: usize,
    /// max |x|.
    pub max_abs: f64,
    /// sqrt(mean x^2), the mean included.
    pub rms: f64,
    /// Arithmetic mean.
    pub mean: f64,
    /// Smallest sample.
    pub min: f64,
    /// Largest sample.
    pub max: f64,
}

impl WindowStats {
    /// Statistics of `x` (every sample counts once).
    pub fn of(x: &[f64]) -> WindowStats {
        if x.is_empty() {
            return WindowStats {
                count: 0,
                max_abs: 0.0,
                rms: 0.0,
                mean: 0.0,
                min: 0.0,
                max: 0.0,
            };
        }
        let n = x.len() as f64;
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in x {
            sum += v;
            sum_sq += v * v;
            min = min.min(v);
            max = max.max(v);
        }
        WindowStats {
            count: x.len(),
            max_abs: min.abs().max(max.abs()),
            rms: (sum_sq / n).sqrt(),
            mean: sum / n,
            min,
            max,
        }
    }
}

/// Indices of the samples with `t0 <= t <= t1` (times ascending): the first
/// and one past the last.
pub fn window_range(times: &[f64], t0: f64, t1: f64) -> std::ops::Range<usize> {
    let start = times.partition_point(|&t| t < t0);
    let end = times.partition_point(|&t| t <= t1);
    start..end.max(start)
}

/// One-sided amplitude spectrum of evenly sampled `x` (sample interval
/// `dt`): frequencies k/(n dt) for k = 0..=n/2 and amplitudes
/// 2|X_k|/sum(w_n) of the Hann-windowed signal with its mean removed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spectrum {
    /// Bin frequencies in Hz.
    pub frequency: Vec<f64>,
    /// Amplitudes in the channel's unit.
    pub amplitude: Vec<f64>,
}

/// The amplitude spectrum of `x` sampled every `dt` seconds (see
/// [`Spectrum`]). The Hann window is w_n = 0.5 (1 - cos(2 pi n/(N-1))),
/// symmetric over the N samples; fewer than two samples give an empty
/// spectrum.
pub fn amplitude_spectrum(x: &[f64], dt: f64) -> Spectrum {
    let n = x.len();
    if n < 2 || !dt.is_finite() || dt <= 0.0 {
        return Spectrum {
            frequency: Vec::new(),
            amplitude: Vec::new(),
        };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let denom = (n - 1) as f64;
    let mut sum_w = 0.0;
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let w = 0.5 * (1.0 - (2.0 * std::f64::consts::PI * i as f64 / denom).cos());
            sum_w += w;
            Complex::new((v - mean) * w, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let bins = n / 2 + 1;
    let df = 1.0 / (n as f64 * dt);
    Spectrum {
        frequency: (0..bins).map(|k| k as f64 * df).collect(),
        amplitude: buf[..bins].iter().map(|c| 2.0 * c.norm() / sum_w).collect(),
    }
}

/// The trailing sliding mean of `x` (sample interval `dt`) over `span`
/// seconds: y_i = mean of x_{i-n+1} ..= x_i with n = max(1, round(span/dt))
/// samples, so that n dt = span (the discrete form of (1/T) times the
/// integral over [t - T, t]). At the start of the series, where fewer than n
/// samples exist, the mean is over those there are (a statistics window that
/// starts at least `span` after the first sample never sees them).
pub fn sliding_mean(x: &[f64], dt: f64, span: f64) -> Vec<f64> {
    let n = if dt > 0.0 && span.is_finite() {
        ((span / dt).round() as usize).max(1)
    } else {
        1
    };
    let mut out = Vec::with_capacity(x.len());
    // A running sum, re-summed every n samples against drift.
    let mut sum = 0.0;
    for i in 0..x.len() {
        sum += x[i];
        if i >= n {
            sum -= x[i - n];
        }
        if i % n == n - 1 {
            sum = x[i + 1 - n..=i].iter().sum();
        }
        out.push(sum / (i + 1).min(n) as f64);
    }
    out
}

/// A spectral line: the largest amplitude found near a requested frequency.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Line {
    /// The frequency asked for, Hz.
    pub target: f64,
    /// The bin frequency of the largest amplitude, Hz.
    pub frequency: f64,
    /// That amplitude.
    pub amplitude: f64,
}

/// The largest amplitude of `spectrum` within `tolerance` Hz of `target`;
/// `None` when no bin lies in that band.
pub fn spectral_line(spectrum: &Spectrum, target: f64, tolerance: f64) -> Option<Line> {
    spectrum
        .frequency
        .iter()
        .zip(&spectrum.amplitude)
        .filter(|(f, _)| (**f - target).abs() <= tolerance)
        .fold(None, |best: Option<Line>, (&f, &a)| match best {
            Some(b) if b.amplitude >= a => Some(b),
            _ => Some(Line {
                target,
                frequency: f,
                amplitude: a,
            }),
        })
}

/// What a scenario's `statistics:` block asks for, values evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct StatisticsRequest {
    /// Window t0 <= t <= t1, s.
    pub window: (f64, f64),
    /// Channels for [`WindowStats`], by name or pattern with `*`.
    pub channels: Vec<String>,
    /// Channels for spectra, by name or pattern with `*`.
    pub spectra: Vec<String>,
    /// Frequencies of the lines to read in every spectrum, Hz.
    pub lines: Vec<f64>,
    /// Half width of the band a line is looked for in, Hz.
    pub tolerance: f64,
    /// Summed channels (weighted sums of recorded channels, optionally a
    /// [`sliding_mean`]); their statistics are appended to the channels'.
    pub sums: Vec<ferrovia_model::scenario::Sum>,
}

/// Statistics and spectral lines of one channel.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ChannelStatistics {
    pub channel: String,
    #[serde(flatten)]
    pub stats: WindowStats,
}

/// The lines of one channel's spectrum (a line outside the spectrum's range
/// is left out).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ChannelLines {
    pub channel: String,
    /// Bin width of the spectrum, Hz.
    pub resolution: f64,
    pub lines: Vec<Line>,
}

/// The summary's `statistics` section.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StatisticsReport {
    pub window: (f64, f64),
    /// Samples in the window.
    pub samples: usize,
    pub channels: Vec<ChannelStatistics>,
    pub spectra: Vec<ChannelLines>,
    /// Patterns (and summands of `sums`) that matched no channel (reported,
    /// not an error: a channel may be absent with `--set brakes=0`); a sum
    /// with a missing summand is left out.
    pub unmatched: Vec<String>,
}

/// Evaluates `request` on recorded columns: `names[k]` is column k,
/// `column(k)` its samples at `times` (ascending, evenly spaced for the
/// spectra; the first sample interval in the window is taken as dt).
pub fn summarise(
    request: &StatisticsRequest,
    names: &[String],
    times: &[f64],
    column: impl Fn(usize) -> Vec<f64>,
) -> StatisticsReport {
    let range = window_range(times, request.window.0, request.window.1);
    let dt = if range.len() >= 2 {
        times[range.start + 1] - times[range.start]
    } else {
        0.0
    };
    let mut unmatched = Vec::new();
    let mut select = |patterns: &[String]| {
        let mut picked: Vec<usize> = Vec::new();
        for p in patterns {
            let hits: Vec<usize> = (0..names.len())
                .filter(|&k| ferrovia_model::glob_match(p, &names[k]))
                .collect();
            if hits.is_empty() {
                unmatched.push(p.clone());
            }
            for k in hits {
                if !picked.contains(&k) {
                    picked.push(k);
                }
            }
        }
        picked
    };
    let stat_cols = select(&request.channels);
    let spec_cols = select(&request.spectra);
    let mut channels: Vec<ChannelStatistics> = stat_cols
        .iter()
        .map(|&k| ChannelStatistics {
            channel: names[k].clone(),
            stats: WindowStats::of(&column(k)[range.clone()]),
        })
        .collect();
    // The sums over the whole record (a sliding mean sees the samples before
    // the window), then cut to the window.
    let whole_dt = if times.len() >= 2 {
        times[1] - times[0]
    } else {
        0.0
    };
    for sum in &request.sums {
        let mut series = vec![0.0; times.len()];
        let mut complete = true;
        for (c, &g) in sum.channels.iter().zip(&sum.gains) {
            match names.iter().position(|n| n == c) {
                Some(k) => {
                    for (s, v) in series.iter_mut().zip(column(k)) {
                        *s += g * v;
                    }
                }
                None => {
                    unmatched.push(c.clone());
                    complete = false;
                }
            }
        }
        if !complete {
            continue;
        }
        if let Some(span) = sum.sliding_mean {
            series = sliding_mean(&series, whole_dt, span);
        }
        channels.push(ChannelStatistics {
            channel: sum.name.clone(),
            stats: WindowStats::of(&series[range.clone()]),
        });
    }
    let spectra = spec_cols
        .iter()
        .map(|&k| {
            let sp = amplitude_spectrum(&column(k)[range.clone()], dt);
            ChannelLines {
                channel: names[k].clone(),
                resolution: sp.frequency.get(1).copied().unwrap_or(0.0),
                lines: request
                    .lines
                    .iter()
                    .filter_map(|&f| spectral_line(&sp, f, request.tolerance))
                    .collect(),
            }
        })
        .collect();
    StatisticsReport {
        window: request.window,
        samples: range.len(),
        channels,
        spectra,
        unmatched,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(a: f64, f: f64, offset: f64, dt: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| offset + a * (2.0 * PI * f * i as f64 * dt).sin())
            .collect()
    }

    #[test]
    fn rms_of_a_sine_over_whole_periods_is_a_over_sqrt2() {
        // 10 whole periods of 5 Hz, 1000 samples: the discrete mean of sin^2
        // over whole periods is exactly 1/2.
        let x = sine(3.0, 5.0, 0.0, 2e-3, 1000);
        let s = WindowStats::of(&x);
        assert!((s.rms - 3.0 / 2f64.sqrt()).abs() < 1e-12, "{}", s.rms);
        assert!(s.mean.abs() < 1e-12);
        assert!((s.max_abs - 3.0).abs() < 1e-12);
        assert!((s.min + 3.0).abs() < 1e-12 && (s.max - 3.0).abs() < 1e-12);
    }

    #[test]
    fn mean_min_max_of_an_offset_sine() {
        let x = sine(2.0, 5.0, -7.0, 2e-3, 1000);
        let s = WindowStats::of(&x);
        assert!((s.mean + 7.0).abs() < 1e-12);
        assert!((s.min + 9.0).abs() < 1e-12 && (s.max + 5.0).abs() < 1e-12);
        assert!((s.max_abs - 9.0).abs() < 1e-12);
        // rms includes the mean: sqrt(7^2 + 2^2/2).
        assert!((s.rms - (49.0f64 + 2.0).sqrt()).abs() < 1e-12);
        assert_eq!(WindowStats::of(&[]).count, 0);
    }

    #[test]
    fn window_range_is_inclusive_at_both_ends() {
        let t: Vec<f64> = (0..11).map(|i| i as f64 * 0.5).collect();
        assert_eq!(window_range(&t, 1.0, 5.0), 2..11);
        assert_eq!(window_range(&t, 1.2, 1.4), 3..3);
        assert_eq!(window_range(&t, 6.0, 7.0), 11..11);
    }

    #[test]
    fn sine_at_a_bin_frequency_reads_its_amplitude() {
        // The spec's window: 8001 samples every 0.5 ms (bins of 0.25 Hz).
        // A long Hann window puts a bin-centred sine at A up to O(1/N).
        let (dt, n) = (5e-4, 8001);
        let f = 28.75; // an integer multiple of 1/(n dt) to within 1/n
        let x = sine(2.5, f, 4.0, dt, n);
        let sp = amplitude_spectrum(&x, dt);
        assert_eq!(sp.frequency.len(), n / 2 + 1);
        let line = spectral_line(&sp, f, 0.5).unwrap();
        assert!((line.frequency - f).abs() < 0.25, "{}", line.frequency);
        assert!(
            (line.amplitude - 2.5).abs() < 2.5 * 2e-3,
            "{}",
            line.amplitude
        );
        // The mean is removed: nothing at 0 Hz beyond leakage.
        assert!(sp.amplitude[0] < 1e-3);
    }

    #[test]
    fn exact_bin_sine_reads_exactly_its_amplitude() {
        // Periodic case: n samples, frequency k/(n dt); with the symmetric
        // window over n samples the result is A to O(1/n^2) relative.
        let (dt, n, k) = (1e-3, 4096, 200);
        let f = k as f64 / (n as f64 * dt);
        let x = sine(1.0, f, 0.0, dt, n);
        let sp = amplitude_spectrum(&x, dt);
        assert!((sp.frequency[k] - f).abs() < 1e-12);
        assert!((sp.amplitude[k] - 1.0).abs() < 1e-3, "{}", sp.amplitude[k]);
    }

    #[test]
    fn off_bin_sine_stays_within_the_hann_scalloping_bound() {
        // Half a bin off: the Hann window's scalloping loss is
        // sinc(1/2)/(1 - 1/4) = 0.8488 (-1.42 dB); the line is between that
        // and A.
        let (dt, n) = (1e-3, 4000);
        let df = 1.0 / (n as f64 * dt);
        let f = 50.5 * df;
        let sp = amplitude_spectrum(&sine(1.0, f, 0.0, dt, n), dt);
        let line = spectral_line(&sp, f, df).unwrap();
        let scallop = (2.0 / PI) / 0.75;
        assert!(line.amplitude > scallop - 2e-3, "{}", line.amplitude);
        assert!(line.amplitude < scallop + 2e-3, "{}", line.amplitude);
    }

    #[test]
    fn lines_are_found_where_they_are_and_absent_where_not() {
        let (dt, n) = (5e-4, 8001);
        let x: Vec<f64> = sine(1.0, 30.0, 0.0, dt, n)
            .iter()
            .zip(sine(0.2, 90.0, 0.0, dt, n))
            .map(|(a, b)| a + b)
            .collect();
        let sp = amplitude_spectrum(&x, dt);
        let l30 = spectral_line(&sp, 30.0, 0.5).unwrap().amplitude;
        let l90 = spectral_line(&sp, 90.0, 0.5).unwrap().amplitude;
        let l60 = spectral_line(&sp, 60.0, 0.5).unwrap().amplitude;
        assert!((l30 - 1.0).abs() < 2e-3 && (l90 - 0.2).abs() < 1e-3);
        assert!(l60 < 1e-4, "{l60}");
        // A band beyond the Nyquist frequency has no bin.
        assert!(spectral_line(&sp, 5000.0, 0.5).is_none());
    }

    #[test]
    fn sliding_mean_of_a_sine_is_the_attenuated_delayed_sine() {
        // Continuous: (1/T) int_{t-T}^{t} A sin(w s) ds
        //   = A sinc(w T/2) sin(w (t - T/2)), sinc(u) = sin(u)/u.
        // Discrete over n samples: A sin(n w dt/2)/(n sin(w dt/2)) *
        // sin(w (t - (n-1) dt/2)), exact to rounding; at 300 km/h and 2 m
        // (T = 0.024 s, n = 48 at dt = 0.5 ms) a 10 Hz wave is attenuated
        // to sinc(0.24 pi) = 0.90794.
        let (v, dt, a, f) = (300.0 / 3.6, 5e-4, 3.0, 10.0);
        let span = 2.0 / v;
        let w = 2.0 * PI * f;
        let x = sine(a, f, 0.0, dt, 4000);
        let y = sliding_mean(&x, dt, span);
        let n = (span / dt).round();
        assert_eq!(n, 48.0);
        let gain = (n * w * dt / 2.0).sin() / (n * (w * dt / 2.0).sin());
        for (i, &yi) in y.iter().enumerate().skip(47) {
            let t = i as f64 * dt;
            let exact = a * gain * (w * (t - (n - 1.0) * dt / 2.0)).sin();
            assert!((yi - exact).abs() < 1e-12, "{i}: {yi} {exact}");
        }
        // The continuous attenuation, to O((w dt)^2).
        let u = w * span / 2.0;
        assert!((gain - u.sin() / u).abs() < 1e-4, "{gain}");
        assert!((gain - 0.90794).abs() < 1e-4, "{gain}");
        // A wave of exactly the span's length averages to zero.
        let z = sliding_mean(&sine(1.0, v / 2.0, 0.0, dt, 2000), dt, span);
        assert!(z[100..].iter().all(|v| v.abs() < 1e-12));
        // Before n samples: the mean of those there are.
        assert_eq!(
            sliding_mean(&[2.0, 4.0, 9.0, 1.0], 1.0, 3.0),
            [2.0, 3.0, 5.0, 14.0 / 3.0]
        );
        // A span below one sample is the series itself.
        assert_eq!(sliding_mean(&[1.0, -2.0], 1.0, 0.2), [1.0, -2.0]);
    }

    #[test]
    fn a_sum_adds_weighted_channels_and_a_missing_summand_is_reported() {
        let dt = 1e-3;
        let times: Vec<f64> = (0..=1000).map(|i| i as f64 * dt).collect();
        let names: Vec<String> = ["t", "a", "b"].iter().map(|s| s.to_string()).collect();
        let cols = [
            times.clone(),
            sine(2.0, 50.0, 1.0, dt, 1001),
            sine(1.0, 50.0, 0.5, dt, 1001),
        ];
        let sum = |name: &str, channels: &[&str], gains: Vec<f64>, sliding: Option<f64>| {
            ferrovia_model::scenario::Sum {
                name: name.into(),
                channels: channels.iter().map(|c| c.to_string()).collect(),
                gains,
                sliding_mean: sliding,
            }
        };
        let req = StatisticsRequest {
            window: (0.2, 1.0),
            channels: Vec::new(),
            spectra: Vec::new(),
            lines: Vec::new(),
            tolerance: 0.5,
            sums: vec![
                // a - 2 b = 1 + 2 sin - 1 - 2 sin = 0.
                sum("zero", &["a", "b"], vec![1.0, -2.0], None),
                // a + b = 1.5 + 3 sin(2 pi 50 t); its 20 ms mean is 1.5.
                sum("mean", &["a", "b"], vec![1.0, 1.0], Some(0.02)),
                sum("missing", &["a", "c"], vec![1.0, 1.0], None),
            ],
        };
        let r = summarise(&req, &names, &times, |k| cols[k].clone());
        assert_eq!(r.unmatched, vec!["c".to_string()]);
        assert_eq!(r.channels.len(), 2);
        assert_eq!(r.channels[0].channel, "zero");
        assert!(r.channels[0].stats.max_abs < 1e-12);
        assert_eq!(r.channels[1].channel, "mean");
        assert!((r.channels[1].stats.max_abs - 1.5).abs() < 1e-12);
        assert!((r.channels[1].stats.min - 1.5).abs() < 1e-12);
        assert_eq!(r.channels[1].stats.count, 801);
    }

    #[test]
    fn summarise_reads_the_window_and_the_patterns() {
        // 0..5 s every 0.5 ms; a.f is 1 outside the window [1, 5] and a sine
        // of amplitude 2 at 30 Hz plus 3 inside; b.f a constant -4.
        let dt = 5e-4;
        let times: Vec<f64> = (0..=10_000).map(|i| i as f64 * dt).collect();
        let a: Vec<f64> = times
            .iter()
            .map(|&t| {
                if t < 1.0 - 1e-12 {
                    100.0
                } else {
                    3.0 + 2.0 * (2.0 * PI * 30.0 * t).sin()
                }
            })
            .collect();
        let names = vec!["t".to_string(), "a.f".to_string(), "b.f".to_string()];
        let cols = [times.clone(), a, vec![-4.0; times.len()]];
        let req = StatisticsRequest {
            window: (1.0, 5.0),
            channels: vec!["*.f".into(), "nothing.*".into()],
            spectra: vec!["a.f".into()],
            lines: vec![30.0, 60.0],
            tolerance: 0.5,
            sums: Vec::new(),
        };
        let r = summarise(&req, &names, &times, |k| cols[k].clone());
        assert_eq!(r.samples, 8001);
        assert_eq!(r.unmatched, vec!["nothing.*".to_string()]);
        assert_eq!(r.channels.len(), 2);
        let a = &r.channels[0];
        assert_eq!(a.channel, "a.f");
        // The 100 before the window is not seen.
        assert!((a.stats.max - 5.0).abs() < 1e-3 && (a.stats.min - 1.0).abs() < 1e-3);
        assert!((a.stats.mean - 3.0).abs() < 1e-3, "{}", a.stats.mean);
        assert!((a.stats.rms - (9.0f64 + 2.0).sqrt()).abs() < 1e-3);
        assert_eq!(r.channels[1].stats.rms, 4.0);
        let lines = &r.spectra[0].lines;
        assert!(
            (lines[0].amplitude - 2.0).abs() < 4e-3,
            "{}",
            lines[0].amplitude
        );
        assert!(lines[1].amplitude < 1e-3);
        assert!((r.spectra[0].resolution - 0.25).abs() < 1e-4);
    }
}

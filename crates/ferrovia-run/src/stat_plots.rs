//! PNG plots of a scenario's `statistics:` block: one time-series panel per
//! `statistics.plots` pattern (default: the spectra channels) and, per
//! spectrum channel, its amplitude spectrum with the requested lines marked.
//! The spectra are the ones the summary reads its lines from (same window,
//! same Hann window, same amplitude scaling).

use std::path::Path;

use ferrovia_model::scenario::Statistics;

use crate::RunError;
use crate::plot::{Panel, Series, panels, spectrum};
use crate::record::Recorder;
use crate::statistics::{amplitude_spectrum, spectral_line, window_range};

/// Most curves in one time-series panel (a pattern like `contact_w*.Q`
/// matching more draws its first ones; the legend says how many).
pub const MAX_CURVES: usize = 8;

/// Frequencies the spectrum plots mark, Hz: the block's lines, in order,
/// those outside (0, f_max] left out (`f_max` the spectrum's last bin).
pub fn marker_frequencies(st: &Statistics, f_max: f64) -> Vec<f64> {
    st.lines
        .iter()
        .copied()
        .filter(|&f| f > 0.0 && f <= f_max)
        .collect()
}

/// A file name part from a channel or pattern: `*` -> `x`, `'` -> `d`,
/// anything but letters, digits, `_`, `.`, `-` -> `_`.
pub fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| match c {
            '*' => 'x',
            '\'' => 'd',
            c if c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-') => c,
            _ => '_',
        })
        .collect()
}

/// Writes `statistics_series.png` (when a pattern matches) and
/// `spectrum_<channel>.png` per spectrum channel into `dir`; returns the
/// files written.
pub(crate) fn plots(
    dir: &Path,
    rec: &Recorder,
    st: &Statistics,
    patterns: &[String],
) -> Result<Vec<String>, RunError> {
    let names = &rec.channels.names;
    let t = rec.column("t").unwrap_or_default();
    let matches = |p: &str| -> Vec<usize> {
        (0..names.len())
            .filter(|&k| names[k] != "t" && ferrovia_model::glob_match(p, &names[k]))
            .collect()
    };
    let mut files = Vec::new();
    let mut time_panels = Vec::new();
    for p in patterns {
        let hits = matches(p);
        if hits.is_empty() {
            continue;
        }
        let shown = hits.len().min(MAX_CURVES);
        let series = hits[..shown]
            .iter()
            .map(|&k| Series {
                label: names[k].clone(),
                t: &t,
                y: rec.rows.iter().map(|r| r[k]).collect(),
            })
            .collect();
        let title = if shown < hits.len() {
            format!("{p}(t), {shown} of {}", hits.len())
        } else {
            format!("{p}(t)")
        };
        time_panels.push(Panel {
            title,
            x_label: "t [s]".into(),
            y_label: p.clone(),
            series,
        });
    }
    if !time_panels.is_empty() {
        let path = dir.join("statistics_series.png");
        panels(&path, &time_panels)?;
        files.push(path.display().to_string());
    }
    let range = window_range(&t, st.window.0, st.window.1);
    if range.len() < 2 {
        return Ok(files);
    }
    let dt = t[range.start + 1] - t[range.start];
    let mut done: Vec<usize> = Vec::new();
    for p in &st.spectra {
        for k in matches(p) {
            if done.contains(&k) {
                continue;
            }
            done.push(k);
            let x: Vec<f64> = rec.rows[range.clone()].iter().map(|r| r[k]).collect();
            let sp = amplitude_spectrum(&x, dt);
            let f_max = sp.frequency.last().copied().unwrap_or(0.0);
            let marks: Vec<(f64, Option<f64>)> = marker_frequencies(st, f_max)
                .into_iter()
                .map(|f| {
                    let line = spectral_line(&sp, f, st.tolerance);
                    (f, line.map(|l| l.amplitude))
                })
                .collect();
            let path = dir.join(format!("spectrum_{}.png", file_part(&names[k])));
            let title = format!(
                "Amplitude spectrum of {}, {} <= t <= {} s (Hann)",
                names[k], st.window.0, st.window.1
            );
            spectrum(&path, &title, &names[k], &sp, &marks)?;
            files.push(path.display().to_string());
        }
    }
    Ok(files)
}

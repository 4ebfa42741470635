//! PNG plots of time series (plotters, bitmap backend, bundled DejaVu Sans).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::RunError;

static FONT: Once = Once::new();

fn register() {
    FONT.call_once(|| {
        // A font bundled with the crate: plotters finds no system fonts with
        // its pure-Rust backend, and every caption would fail at run time.
        let _ = register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

/// One curve: label and (t, y) samples (t is the abscissa, time or otherwise).
pub struct Series<'a> {
    pub label: String,
    pub t: &'a [f64],
    pub y: Vec<f64>,
}

/// A panel: title, axis labels and its curves.
pub struct Panel<'a> {
    pub title: String,
    /// Abscissa label; `t [s]` for time series.
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series<'a>>,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draws panels stacked vertically into a PNG.
pub fn panels(path: &Path, panels: &[Panel<'_>]) -> Result<(), RunError> {
    register();
    let height = 320 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    let err = |e: String| RunError::Plot(format!("{}: {e}", path.display()));
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let (mut t0, mut t1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for s in &panel.series {
            for (&t, &y) in s.t.iter().zip(&s.y) {
                if t.is_finite() && y.is_finite() {
                    t0 = t0.min(t);
                    t1 = t1.max(t);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if !t0.is_finite() {
            (t0, t1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if t1 <= t0 {
            t1 = t0 + 1.0;
        }
        let pad = ((y1 - y0).abs() * 0.05).max(1e-9 * y1.abs().max(1.0));
        let (y0, y1) = (y0 - pad, y1 + pad);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for (k, s) in panel.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    s.t.iter()
                        .copied()
                        .zip(s.y.iter().copied())
                        .filter(|(_, y)| y.is_finite()),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(e.to_string()))?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Draws an amplitude spectrum on a logarithmic amplitude axis with vertical
/// markers at `marks` (frequency, the line's amplitude if one was found),
/// each labelled with its frequency; the abscissa runs to 1.25 times the
/// highest marker (the whole spectrum without markers).
pub fn spectrum(
    path: &Path,
    title: &str,
    channel: &str,
    sp: &crate::statistics::Spectrum,
    marks: &[(f64, Option<f64>)],
) -> Result<(), RunError> {
    register();
    let err = |e: String| RunError::Plot(format!("{}: {e}", path.display()));
    let f_last = sp.frequency.last().copied().unwrap_or(1.0).max(1e-9);
    let f1 = marks
        .iter()
        .map(|m| m.0 * 1.25)
        .fold(f64::NAN, f64::max)
        .min(f_last);
    let f1 = if f1.is_finite() && f1 > 0.0 {
        f1
    } else {
        f_last
    };
    let shown: Vec<(f64, f64)> = sp
        .frequency
        .iter()
        .copied()
        .zip(sp.amplitude.iter().copied())
        .filter(|&(f, a)| f > 0.0 && f <= f1 && a.is_finite())
        .collect();
    let a_max = shown
        .iter()
        .map(|p| p.1)
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    // Six decades below the largest amplitude: enough for lines of a few
    // newtons under a broadband content of kilonewtons.
    let floor = a_max * 1e-6;
    let root = BitMapBackend::new(path, (1100, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..f1, (floor..a_max * 3.0).log_scale())
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("f [Hz]")
        .y_desc(format!("amplitude of {channel}"))
        .y_label_formatter(&|a| format!("{a:.0e}"))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(LineSeries::new(
            shown.iter().map(|&(f, a)| (f, a.max(floor))),
            COLOURS[0].stroke_width(1),
        ))
        .map_err(|e| err(e.to_string()))?;
    let red = COLOURS[3];
    for &(f, a) in marks {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(f, floor), (f, a_max * 3.0)],
                red.stroke_width(1),
            )))
            .map_err(|e| err(e.to_string()))?;
        let label = match a {
            Some(a) => format!("{f:.2} Hz: {a:.3e}"),
            None => format!("{f:.2} Hz"),
        };
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (f, a_max * 1.5),
                ("sans-serif", 13).into_font().color(&red),
            )))
            .map_err(|e| err(e.to_string()))?;
        if let Some(a) = a {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (f, a.max(floor)),
                    4,
                    red.filled(),
                )))
                .map_err(|e| err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

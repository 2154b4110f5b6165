//! The SVG plot of a run: the position errors above, the applied torques below, against
//! time, one line per coordinate. Text is left to the SVG viewer's fonts (plotters' SVG
//! backend writes `<text>` elements), so no font files are needed.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One panel of the plot.
pub struct Panel<'a> {
    /// Caption above the panel.
    pub title: String,
    /// One (t, value) line per signal.
    pub series: &'a [Vec<(f64, f64)>],
    /// The legend entry of each line.
    pub names: &'a [String],
}

/// Line colours (Tableau 10), cycled.
const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

const WIDTH: u32 = 860;
const HEIGHT: u32 = 600;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Writes the two panels, under `caption`, to `path`.
pub fn write_svg(
    path: &Path,
    caption: &str,
    t_end: f64,
    panels: &[Panel<'_>],
) -> Result<(), String> {
    // Each panel past the first two adds half the base height.
    let height = HEIGHT + HEIGHT / 2 * (panels.len().saturating_sub(2) as u32);
    let root = SVGBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(caption, ("sans-serif", 20).into_font())
        .map_err(err)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel, t_end)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The value range of the lines, padded by 5 %; [−1, 1] when every value is zero.
fn range(series: &[Vec<(f64, f64)>]) -> (f64, f64) {
    let (lo, hi) = series
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// A tick label for an axis spanning `span`: enough decimals to tell ticks apart, trailing
/// zeros dropped; exponent notation for very small or large values.
fn tick(v: f64, span: f64) -> String {
    // Key points computed as multiples of the tick step can miss 0 by a rounding error.
    if v.abs() <= 1e-9 * span.abs() {
        return "0".into();
    }
    let mag = span.abs().max(v.abs());
    if !(1e-3..1e5).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = (1.0 - (span / 10.0).log10().floor()).clamp(0.0, 8.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    panel: &Panel<'_>,
    t_end: f64,
) -> Result<(), String> {
    let names = panel.names;
    let (lo, hi) = range(panel.series);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16).into_font())
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(76)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(err)?;
    let y_fmt = |v: &f64| tick(*v, hi - lo);
    let x_fmt = |v: &f64| tick(*v, t_end);
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .max_light_lines(0)
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
        .draw()
        .map_err(err)?;
    for (i, (line, name)) in panel.series.iter().zip(names).enumerate() {
        let style = COLORS[i % COLORS.len()].stroke_width(2);
        chart
            .draw_series(LineSeries::new(line.iter().copied(), style))
            .map_err(err)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .draw()
        .map_err(err)?;
    Ok(())
}

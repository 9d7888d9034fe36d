//! SVG plots: trajectories (one panel per data set, stacked, one line per signal),
//! singular values over frequency, pole maps, and sweeps of a design over constraint
//! bounds.

use plotters::prelude::*;
use std::path::Path;

/// One panel: a title and named lines of `(t, value)` points.
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// Draws the legend of `chart` in a framed, lightly transparent box.
fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
}

/// Writes the panels, stacked vertically, to an SVG file.
pub fn write_svg(path: &Path, panels: &[Panel], x_label: &str) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let height = 300 * panels.len().max(1) as u32;
    let root = SVGBackend::new(path, (900, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(areas) {
        let all = || panel.lines.iter().flat_map(|(_, pts)| pts.iter());
        let (x0, x1) = range(all().map(|p| p.0));
        let (y0, y1) = range(all().map(|p| p.1));
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(&panel.y_label)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, (name, pts)) in panel.lines.iter().enumerate() {
            // Envelope bounds dashed, the upper one dark red and the lower one dark green;
            // signals solid, in colour.
            let bound = match name.as_str() {
                "upper" => Some(RGBColor(140, 20, 20)),
                "lower" => Some(RGBColor(20, 110, 40)),
                _ => None,
            };
            let color = bound.unwrap_or(COLORS[i % COLORS.len()]);
            let style = color.stroke_width(2);
            let drawn = match bound {
                Some(_) => chart.draw_series(DashedLineSeries::new(pts.iter().copied(), 8, 5, style)),
                None => chart.draw_series(LineSeries::new(pts.iter().copied(), style)),
            };
            let dashed = bound.is_some();
            drawn.map_err(|e| err(&e))?.label(name).legend(move |(x, y)| {
                let gap = if dashed { 7 } else { 18 };
                PathElement::new(vec![(x, y), (x + gap, y)], style)
            });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

/// A singular-value plot: `sigma_max` against frequency on logarithmic axes, named curves,
/// the bound (grey) over its band and markers at the frequencies kept in the tangent
/// program.
pub struct SigmaPlot {
    pub title: String,
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
    pub bound: Vec<(f64, f64)>,
    pub markers: Vec<(f64, f64)>,
}

/// Writes a [`SigmaPlot`] to an SVG file.
pub fn write_sigma_svg(path: &Path, plot: &SigmaPlot) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let positive = || {
        plot.lines
            .iter()
            .flat_map(|(_, p)| p.iter())
            .chain(&plot.bound)
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
    };
    let (x0, x1) = positive().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = positive().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    if !(x1 > x0 && y1 > 0.0) {
        return Err(err(&"nothing to plot"));
    }
    let (y0, y1) = ((y0 / 2.0).max(y1 * 1e-8), y1 * 2.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(&plot.title, ("sans-serif", 18))
        .margin(12)
        .margin_right(40)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("frequency (rad/s)")
        .y_desc("largest singular value")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| err(&e))?;
    let clip = |p: &(f64, f64)| (p.0, p.1.max(y0));
    for (i, (name, pts)) in plot.lines.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().map(clip), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    let grey = RGBColor(110, 110, 110);
    if !plot.bound.is_empty() {
        chart
            .draw_series(LineSeries::new(plot.bound.iter().copied(), grey.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label("bound")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(2)));
    }
    if !plot.markers.is_empty() {
        let red = COLORS[1];
        chart
            .draw_series(
                plot.markers
                    .iter()
                    .map(|p| Circle::new(clip(p), 5, red.stroke_width(2))),
            )
            .map_err(|e| err(&e))?
            .label("kept frequencies (final)")
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, red.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// Writes a pole map: named sets of `(re, im)` points and a vertical line at `bound`.
pub fn write_poles_svg(
    path: &Path,
    title: &str,
    sets: &[(String, Vec<(f64, f64)>)],
    bound: f64,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = SVGBackend::new(path, (700, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let all = || sets.iter().flat_map(|(_, p)| p.iter());
    let (x0, x1) = range(all().map(|p| p.0).chain([bound, 0.0]));
    let (y0, y1) = range(all().map(|p| p.1).chain([-1.0, 1.0]));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("real part (1/s)")
        .y_desc("imaginary part (rad/s)")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| err(&e))?;
    let grey = RGBColor(110, 110, 110);
    chart
        .draw_series(LineSeries::new([(bound, y0), (bound, y1)], grey.stroke_width(2)))
        .map_err(|e| err(&e))?
        .label(format!("abscissa bound {bound}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(2)));
    for (i, (name, pts)) in sets.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        if i == 0 {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.stroke_width(2))))
                .map_err(|e| err(&e))?
                .label(name)
                .legend(move |(x, y)| Circle::new((x + 9, y), 5, color.stroke_width(2)));
        } else {
            chart
                .draw_series(pts.iter().map(|&p| Cross::new(p, 5, color.stroke_width(2))))
                .map_err(|e| err(&e))?
                .label(name)
                .legend(move |(x, y)| Cross::new((x + 9, y), 5, color.stroke_width(2)));
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// A tick label with at most three significant digits: `4e-5`, `1.25e2`.
fn short(v: f64) -> String {
    let s = format!("{v:.2e}");
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
    if exponent == "0" {
        mantissa.to_owned()
    } else {
        format!("{mantissa}e{exponent}")
    }
}

/// One curve of a sweep plot: the best value per cell, every start's value, and a
/// reference to compare with (each as `(x, value)` points).
pub struct SweepSeries {
    pub label: String,
    pub best: Vec<(f64, f64)>,
    pub starts: Vec<(f64, f64)>,
    pub reference: Vec<(f64, f64)>,
}

/// Writes a sweep plot: per series, the best value as a solid line with dots, the other
/// starts as small crosses and the reference dashed, in the same colour.
pub fn write_sweep_svg(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    reference_label: &str,
    series: &[SweepSeries],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let all = || {
        series
            .iter()
            .flat_map(|s| s.best.iter().chain(&s.starts).chain(&s.reference))
    };
    let (x0, x1) = range(all().map(|p| p.0));
    let (y0, y1) = range(all().map(|p| p.1).chain([0.0]));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0.max(0.0)..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_label_formatter(&|v| short(*v))
        .x_desc(labels.0)
        .y_desc(labels.1)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, s) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(s.best.iter().copied(), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(&s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        chart
            .draw_series(s.best.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                s.starts
                    .iter()
                    .map(|&p| Cross::new(p, 3, color.mix(0.6).stroke_width(1))),
            )
            .map_err(|e| err(&e))?;
        if !s.reference.is_empty() {
            chart
                .draw_series(DashedLineSeries::new(
                    s.reference.iter().copied(),
                    6,
                    4,
                    color.stroke_width(2),
                ))
                .map_err(|e| err(&e))?
                .label(format!("{} ({reference_label})", s.label))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], color.stroke_width(2)));
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    #[test]
    fn short_tick_labels() {
        let labels: Vec<String> = [3.9999999999999996e-5, 1e-4, 125.0, 2.0, 0.0]
            .iter()
            .map(|&v| super::short(v))
            .collect();
        assert_eq!(labels, ["4e-5", "1e-4", "1.25e2", "2", "0"]);
    }
}

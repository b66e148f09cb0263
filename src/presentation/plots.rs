//! The study's figures, drawn with plotters into image buffers: for each tessellation
//! sweep, the highlight error against the sweep's reference by vertex count (log axes), and
//! the same error against GPU time (what the answers rank by) and against lighting
//! evaluations, each series with its own colour and its own Pareto front (different series
//! are different scenes, whose costs do not compete).

use std::sync::Once;

use image::RgbImage;
use plotters::prelude::*;

use crate::presentation::words::show;
use crate::report::{CaseSummary, SummaryReport, SweepSummary, TimingsReport};
use crate::study::parameter_name;

/// One figure, ready to encode.
pub struct Plot {
    /// File name, e.g. `icosphere-level-pareto.png`.
    pub file: String,
    /// The picture.
    pub image: RgbImage,
}

const SIZE: (u32, u32) = (1000, 500);
/// The smallest text in a plot (ticks, axis labels, legend), image pixels: the page shows
/// plots at their own size, so this is what a reader sees at 100 %.
pub const TEXT_PX: u32 = 15;
/// Width of the chart; the legend takes the rest, beside it rather than over the data.
const CHART_WIDTH: u32 = 700;
const SERIES_COLORS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];
/// The metric both figures plot, named the same in title, axis and legend.
const METRIC: &str = "highlight error";
/// Errors below this many levels are drawn at it: log axes cannot show 0.
const FLOOR_LEVELS: f64 = 0.1;

fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("DejaVu Sans parses"));
    });
}

/// A log axis's tick label as a reader scans it: `100`, `1k`, `10k`, `1M`; between
/// powers of ten, two significant digits.
pub fn tick(value: f64) -> String {
    let (scaled, suffix) = match value.abs() {
        v if v >= 1e9 => (value / 1e9, "G"),
        v if v >= 1e6 => (value / 1e6, "M"),
        v if v >= 1e3 => (value / 1e3, "k"),
        _ => (value, ""),
    };
    let digits = if scaled.abs() >= 10.0 || scaled.fract().abs() < 1e-9 {
        0
    } else if scaled.abs() >= 1.0 {
        1
    } else {
        (-scaled.abs().log10().floor()) as usize + 1
    };
    let text = format!("{scaled:.digits$}");
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_owned() } else { text };
    format!("{text}{suffix}")
}

/// Figures for every sweep whose cases differ in vertex count (tessellation sweeps).
pub fn plots(summary: &SummaryReport, timings: &TimingsReport) -> Vec<Plot> {
    register_font();
    let mut out = Vec::new();
    for sweep in &summary.sweeps {
        let cases: Vec<&CaseSummary> = summary.cases.iter().filter(|c| c.sweep == sweep.name && c.ran()).collect();
        let vertices: Vec<u32> = cases.iter().map(|c| c.result().map_or(0, |r| r.vertices)).collect();
        if cases.len() < 2 || vertices.iter().all(|&v| v == vertices[0]) {
            continue;
        }
        let limit = summary.budget.highlight_max * 255.0;
        if let Some(image) = draw(|root| error_vs_vertices(root, sweep, &cases, limit)) {
            out.push(Plot { file: format!("{}-error-vs-vertices.png", sweep.name), image });
        }
        // GPU time of each configuration's pass, ranked as the answers rank it.
        let time = |c: &CaseSummary, gouraud: bool| {
            let passes = timings.cases.iter().find(|t| t.id == c.id).map(|t| t.passes.as_slice()).unwrap_or(&[]);
            let pass = passes.get(if gouraud { 0 } else { 1 });
            pass.and_then(|p| p.gpu_time_ms.as_ref()).map_or(f64::NAN, |t| crate::study::RANKED_STATISTIC.value(t))
        };
        let evaluations = |c: &CaseSummary, gouraud: bool| {
            let e = &c.result().expect("cases that ran").evaluations;
            (if gouraud { e.gouraud } else { e.phong }).max(1) as f64
        };
        if let Some(image) = draw(|root| pareto(root, sweep, &cases, limit, "GPU time, ms", &time)) {
            out.push(Plot { file: format!("{}-pareto.png", sweep.name), image });
        }
        if let Some(image) = draw(|root| pareto(root, sweep, &cases, limit, "lighting evaluations", &evaluations)) {
            out.push(Plot { file: format!("{}-pareto-evaluations.png", sweep.name), image });
        }
    }
    out
}

/// Plotting errors as text: they only decide whether a figure is written.
fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

type Root<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// One legend line: its text, colour, marker (filled for Gouraud, hollow for Phong) and
/// line (dashed or solid), each optional.
struct Entry {
    label: String,
    color: RGBColor,
    marker: Option<bool>,
    dashed: Option<bool>,
}

fn draw(f: impl FnOnce(&Root) -> Result<Vec<Entry>, String>) -> Option<RgbImage> {
    let mut buffer = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
        root.fill(&WHITE).ok()?;
        let (chart, legend) = root.split_horizontally(CHART_WIDTH);
        let entries = f(&chart).ok()?;
        draw_legend(&legend, &entries).ok()?;
        root.present().ok()?;
    }
    RgbImage::from_raw(SIZE.0, SIZE.1, buffer)
}

fn draw_legend(area: &Root, entries: &[Entry]) -> Result<(), String> {
    let style = ("sans-serif", TEXT_PX).into_font().color(&BLACK);
    for (k, e) in entries.iter().enumerate() {
        let y = 50 + 24 * k as i32;
        let line = e.color.stroke_width(if e.marker == Some(true) { 2 } else { 1 });
        match e.dashed {
            Some(true) => area
                .draw(&plotters::element::DashedPathElement::new(vec![(8, y), (34, y)], 5, 3, line))
                .map_err(text)?,
            Some(false) => area.draw(&PathElement::new(vec![(8, y), (34, y)], line)).map_err(text)?,
            None => {}
        }
        if let Some(gouraud) = e.marker {
            area.draw(&Circle::new((21, y), 4, marker_style(gouraud, e.color))).map_err(text)?;
        }
        area.draw(&Text::new(e.label.clone(), (42, y - 7), style.clone())).map_err(text)?;
    }
    Ok(())
}

fn series_label(case: &CaseSummary) -> Option<String> {
    match (&case.series_parameter, case.series_value) {
        (Some(p), Some(v)) => Some(format!("{} {}", parameter_name(p), show(v))),
        _ => None,
    }
}

fn reference_name(sweep: &SweepSummary) -> String {
    let parameter = sweep.parameter.as_deref().map_or("", parameter_name);
    match sweep.reference_value {
        Some(v) => format!("Phong at {parameter} {}", show(v)),
        None => "Phong at each value".to_owned(),
    }
}

/// (legend label, colour index, Gouraud?, x, error in levels) of every configuration.
fn points(cases: &[&CaseSummary], x: impl Fn(&CaseSummary, bool) -> f64) -> Vec<(String, usize, bool, f64, f64)> {
    let mut series: Vec<Option<String>> = Vec::new();
    let mut out = Vec::new();
    for case in cases {
        let Some(r) = case.result() else { continue };
        let label = series_label(case);
        if !series.contains(&label) {
            series.push(label.clone());
        }
        let k = series.iter().position(|s| *s == label).unwrap_or(0);
        for (gouraud, measured) in [(true, &r.against_reference.gouraud), (false, &r.against_reference.phong)] {
            let name = match &label {
                Some(l) => format!("{}, {l}", if gouraud { "Gouraud" } else { "Phong" }),
                None => (if gouraud { "Gouraud" } else { "Phong" }).to_owned(),
            };
            // Without series the two models get their own colours.
            let colour = if label.is_none() && !gouraud { 1 } else { k };
            out.push((name, colour, gouraud, x(case, gouraud), (measured.highlight_max * 255.0).max(FLOOR_LEVELS)));
        }
    }
    out
}

fn range(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

/// Gouraud's markers are filled, Phong's hollow.
fn marker_style(gouraud: bool, color: RGBColor) -> ShapeStyle {
    if gouraud {
        color.filled()
    } else {
        color.stroke_width(2)
    }
}

fn error_vs_vertices(
    root: &Root,
    sweep: &SweepSummary,
    cases: &[&CaseSummary],
    limit: f64,
) -> Result<Vec<Entry>, String> {
    let points = points(cases, |c, _| f64::from(c.result().map_or(1, |r| r.vertices)));
    let (x_min, x_max) = range(points.iter().map(|p| p.3));
    let (_, y_max) = range(points.iter().map(|p| p.4));
    let caption = format!("{}: {METRIC} against {}", sweep.name, reference_name(sweep));
    let mut chart = log_log_chart(root, &caption, "vertices", (x_min, x_max), y_max.max(limit))?;
    let mut entries = vec![budget_line(&mut chart, x_min * 0.8, x_max * 1.25, limit)?];
    let mut labels: Vec<(String, usize, bool)> = Vec::new();
    for p in &points {
        if !labels.iter().any(|l| l.0 == p.0) {
            labels.push((p.0.clone(), p.1, p.2));
        }
    }
    for (label, k, gouraud) in labels {
        let color = SERIES_COLORS[k % SERIES_COLORS.len()];
        let line: Vec<(f64, f64)> = points.iter().filter(|p| p.0 == label).map(|p| (p.3, p.4)).collect();
        let style = color.stroke_width(if gouraud { 2 } else { 1 });
        if gouraud {
            chart.draw_series(LineSeries::new(line.clone(), style)).map_err(text)?;
        } else {
            chart.draw_series(DashedLineSeries::new(line.clone(), 6, 4, style)).map_err(text)?;
        }
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, marker_style(gouraud, color)))).map_err(text)?;
        entries.push(Entry {
            label: format!("{METRIC}: {label}"),
            color,
            marker: Some(gouraud),
            dashed: Some(!gouraud),
        });
    }
    Ok(entries)
}

type LogLog<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::combinators::LogCoord<f64>, plotters::coord::combinators::LogCoord<f64>>,
>;

/// A chart with log axes over `x` (padded) and errors up to `y_max` (from the floor), its
/// y axis the metric in levels and its ticks as a reader scans them.
fn log_log_chart<'a, 'b>(
    root: &'a Root<'b>,
    caption: &str,
    x_desc: &str,
    (x_min, x_max): (f64, f64),
    y_max: f64,
) -> Result<LogLog<'a, 'b>, String> {
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", TEXT_PX + 4))
        .margin(12)
        .x_label_area_size(46)
        .y_label_area_size(70)
        .build_cartesian_2d((x_min * 0.8..x_max * 1.25).log_scale(), (FLOOR_LEVELS * 0.8..y_max * 1.5).log_scale())
        .map_err(text)?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TEXT_PX))
        .axis_desc_style(("sans-serif", TEXT_PX))
        .x_desc(x_desc)
        .y_desc(format!("{METRIC}, levels of 255"))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(text)?;
    Ok(chart)
}

/// The budget's highlight limit as a dashed horizontal line, and its legend entry.
fn budget_line<DB: DrawingBackend, X: Ranged<ValueType = f64>, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<DB, Cartesian2d<X, Y>>,
    x_min: f64,
    x_max: f64,
    limit: f64,
) -> Result<Entry, String>
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(DashedLineSeries::new(vec![(x_min, limit), (x_max, limit)], 4, 4, BLACK.stroke_width(1)))
        .map_err(text)?;
    Ok(Entry {
        label: format!("{METRIC}: budget, {} levels", tick(limit)),
        color: BLACK,
        marker: None,
        dashed: Some(true),
    })
}

fn pareto(
    root: &Root,
    sweep: &SweepSummary,
    cases: &[&CaseSummary],
    limit: f64,
    cost: &str,
    x: &dyn Fn(&CaseSummary, bool) -> f64,
) -> Result<Vec<Entry>, String> {
    let points: Vec<_> = points(cases, x).into_iter().filter(|p| p.3.is_finite() && p.3 > 0.0).collect();
    if points.is_empty() {
        return Err("no costs to plot".into());
    }
    let (x_min, x_max) = range(points.iter().map(|p| p.3));
    let (_, y_max) = range(points.iter().map(|p| p.4));
    let caption = format!("{}: {METRIC} against {} vs {cost}", sweep.name, reference_name(sweep));
    let mut chart = log_log_chart(root, &caption, cost, (x_min, x_max), y_max.max(limit))?;
    let mut entries = vec![budget_line(&mut chart, x_min * 0.8, x_max * 1.25, limit)?];
    // One front per series: the points of that series no other of it beats on both cost
    // and error. Without series the two models share the one front (one scene).
    let series_of = |label: &str| label.split_once(", ").map_or(String::new(), |s| s.1.to_owned());
    let mut series: Vec<String> = Vec::new();
    for p in &points {
        if !series.contains(&series_of(&p.0)) {
            series.push(series_of(&p.0));
        }
    }
    for name in series {
        let own: Vec<_> = points.iter().filter(|p| series_of(&p.0) == name).collect();
        let front_color = if name.is_empty() { BLACK } else { SERIES_COLORS[own[0].1 % SERIES_COLORS.len()] };
        let mut front: Vec<(f64, f64)> = own
            .iter()
            .filter(|a| !own.iter().any(|b| (b.3 <= a.3 && b.4 < a.4) || (b.3 < a.3 && b.4 <= a.4)))
            .map(|p| (p.3, p.4))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart.draw_series(LineSeries::new(front, front_color.stroke_width(1))).map_err(text)?;
        for gouraud in [true, false] {
            let mine: Vec<_> = own.iter().filter(|p| p.2 == gouraud).collect();
            let Some(first) = mine.first() else { continue };
            let color = SERIES_COLORS[first.1 % SERIES_COLORS.len()];
            chart
                .draw_series(mine.iter().map(|p| Circle::new((p.3, p.4), 4, marker_style(gouraud, color))))
                .map_err(text)?;
            entries.push(Entry { label: format!("{METRIC}: {}", first.0), color, marker: Some(gouraud), dashed: None });
        }
        let label = if name.is_empty() { "Pareto front".to_owned() } else { format!("Pareto front, {name}") };
        entries.push(Entry { label, color: front_color, marker: None, dashed: Some(false) });
    }
    Ok(entries)
}

/// One curve of a cost-per-light figure: what one pipeline costs on one mesh at each
/// number of lights.
pub struct CostCurve {
    /// The mesh, as its panel is captioned.
    pub mesh: String,
    /// Gouraud (filled markers, solid line) or Phong (hollow, dashed).
    pub gouraud: bool,
    /// (lights, cost) at each measured count.
    pub points: Vec<(f64, f64)>,
}

/// Cost against the number of lights: one panel per mesh (their costs are thousands of
/// times apart), linear axes from zero so a reader sees how each grows, one colour per
/// model.
pub fn cost_per_light(cost: &str, curves: &[CostCurve]) -> Option<RgbImage> {
    register_font();
    let mut meshes: Vec<&str> = Vec::new();
    for curve in curves {
        if !meshes.contains(&curve.mesh.as_str()) {
            meshes.push(&curve.mesh);
        }
    }
    draw(|root| {
        let panels = root.split_evenly((1, meshes.len().max(1)));
        for (panel, mesh) in panels.iter().zip(&meshes) {
            let own: Vec<&CostCurve> = curves.iter().filter(|c| c.mesh == *mesh).collect();
            let all = || own.iter().flat_map(|c| c.points.iter().copied());
            let (x_min, x_max) = range(all().map(|p| p.0));
            let (_, y_max) = range(all().map(|p| p.1));
            let mut chart = ChartBuilder::on(panel)
                .caption(*mesh, ("sans-serif", TEXT_PX + 2))
                .margin(10)
                .x_label_area_size(46)
                .y_label_area_size(70)
                .build_cartesian_2d(x_min - 0.3..x_max + 0.3, 0.0..y_max * 1.1)
                .map_err(text)?;
            chart
                .configure_mesh()
                .label_style(("sans-serif", TEXT_PX))
                .axis_desc_style(("sans-serif", TEXT_PX))
                .x_desc("lights")
                .y_desc(cost)
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()
                .map_err(text)?;
            for curve in own {
                let color = SERIES_COLORS[usize::from(!curve.gouraud)];
                let style = color.stroke_width(if curve.gouraud { 2 } else { 1 });
                let line = curve.points.clone();
                if curve.gouraud {
                    chart.draw_series(LineSeries::new(line.clone(), style)).map_err(text)?;
                } else {
                    chart.draw_series(DashedLineSeries::new(line.clone(), 6, 4, style)).map_err(text)?;
                }
                chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 4, marker_style(curve.gouraud, color))))
                    .map_err(text)?;
            }
        }
        Ok([true, false]
            .map(|gouraud| Entry {
                label: (if gouraud { "Gouraud" } else { "Phong" }).to_owned(),
                color: SERIES_COLORS[usize::from(!gouraud)],
                marker: Some(gouraud),
                dashed: Some(!gouraud),
            })
            .into())
    })
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn log_axis_ticks_read_as_a_person_writes_them() {
        let cases = [
            (100.0, "100"),
            (1000.0, "1k"),
            (10_000.0, "10k"),
            (2500.0, "2.5k"),
            (1e6, "1M"),
            (3e9, "3G"),
            (1.0, "1"),
            (20.0, "20"),
            (0.1, "0.1"),
            (0.05, "0.05"),
            (0.25, "0.25"),
        ];
        for (value, expected) in cases {
            assert_eq!(tick(value), expected, "tick({value})");
        }
    }
}

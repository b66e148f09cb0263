//! The study's figures, drawn with plotters into image buffers: error against vertex count
//! per series (log axes), and the error/cost Pareto front of both models.

use std::sync::Once;

use image::RgbImage;
use plotters::prelude::*;

use crate::report::{CaseSummary, SummaryReport};

/// One figure, ready to encode.
pub struct Plot {
    /// File name, e.g. `icosphere-level-pareto.png`.
    pub file: String,
    /// The picture.
    pub image: RgbImage,
}

const SIZE: (u32, u32) = (720, 480);
const SERIES_COLORS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("DejaVu Sans parses"));
    });
}

/// Figures for every sweep whose cases differ in vertex count (tessellation sweeps).
pub fn plots(summary: &SummaryReport) -> Vec<Plot> {
    register_font();
    let mut out = Vec::new();
    for sweep in &summary.sweeps {
        let cases: Vec<&CaseSummary> =
            summary.cases.iter().filter(|c| c.sweep == sweep.name && c.result.is_some()).collect();
        let vertices: Vec<u32> = cases.iter().map(|c| c.result.as_ref().map_or(0, |r| r.vertices)).collect();
        if cases.len() < 2 || vertices.iter().all(|&v| v == vertices[0]) {
            continue;
        }
        if let Some(image) = draw(|root| error_vs_vertices(root, &sweep.name, &cases)) {
            out.push(Plot { file: format!("{}-error-vs-vertices.png", sweep.name), image });
        }
        if let Some(image) = draw(|root| pareto(root, &sweep.name, &cases)) {
            out.push(Plot { file: format!("{}-pareto.png", sweep.name), image });
        }
    }
    out
}

/// Plotting errors as text: they only decide whether a figure is written.
fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

type Root<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw(f: impl FnOnce(&Root) -> Result<(), String>) -> Option<RgbImage> {
    let mut buffer = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
        root.fill(&WHITE).ok()?;
        f(&root).ok()?;
        root.present().ok()?;
    }
    RgbImage::from_raw(SIZE.0, SIZE.1, buffer)
}

fn series_label(case: &CaseSummary) -> String {
    match (&case.series_parameter, case.series_value) {
        (Some(p), Some(v)) => format!("{} {v}", p.rsplit('.').next().unwrap_or(p)),
        _ => "Gouraud".to_owned(),
    }
}

fn error_vs_vertices(root: &Root, name: &str, cases: &[&CaseSummary]) -> Result<(), String> {
    let floor = 1e-5;
    let points: Vec<(String, f64, f64)> = cases
        .iter()
        .filter_map(|c| c.result.as_ref().map(|r| (series_label(c), f64::from(r.vertices), r.rmse.max(floor))))
        .collect();
    let (x_min, x_max) = points.iter().fold((f64::MAX, 0f64), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    let (y_min, y_max) = points.iter().fold((f64::MAX, 0f64), |(lo, hi), p| (lo.min(p.2), hi.max(p.2)));
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{name}: Gouraud RMSE vs vertex count"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x_min * 0.8..x_max * 1.25).log_scale(), (y_min * 0.8..y_max * 1.25).log_scale())
        .map_err(text)?;
    chart.configure_mesh().x_desc("vertices").y_desc("RMSE of max-channel error").draw().map_err(text)?;
    let mut labels: Vec<String> = Vec::new();
    for p in &points {
        if !labels.contains(&p.0) {
            labels.push(p.0.clone());
        }
    }
    for (k, label) in labels.iter().enumerate() {
        let color = SERIES_COLORS[k % SERIES_COLORS.len()];
        let line: Vec<(f64, f64)> = points.iter().filter(|p| &p.0 == label).map(|p| (p.1, p.2)).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
            .map_err(text)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(text)?;
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(text)?;
    Ok(())
}

fn pareto(root: &Root, name: &str, cases: &[&CaseSummary]) -> Result<(), String> {
    // (evaluations, p99, is Gouraud); Phong is the reference, so its error is 0.
    let mut points: Vec<(f64, f64, bool)> = Vec::new();
    for r in cases.iter().filter_map(|c| c.result.as_ref()) {
        points.push((r.evaluations.gouraud as f64, r.p99, true));
        points.push((r.evaluations.phong as f64, 0.0, false));
    }
    let (x_min, x_max) = points.iter().fold((f64::MAX, 0f64), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
    let y_max = points.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3);
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{name}: error vs lighting evaluations"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x_min.max(1.0) * 0.8..x_max * 1.25).log_scale(), 0.0..y_max * 1.1)
        .map_err(text)?;
    chart.configure_mesh().x_desc("lighting evaluations").y_desc("p99 of max-channel error").draw().map_err(text)?;
    // The front: points no other point beats on both cost and error.
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|a| !points.iter().any(|b| (b.0 <= a.0 && b.1 < a.1) || (b.0 < a.0 && b.1 <= a.1)))
        .map(|p| (p.0, p.1))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(front, BLACK.stroke_width(1)))
        .map_err(text)?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
    for (gouraud, label, color) in [(true, "Gouraud", SERIES_COLORS[0]), (false, "Phong", SERIES_COLORS[1])] {
        chart
            .draw_series(points.iter().filter(|p| p.2 == gouraud).map(|p| Circle::new((p.0, p.1), 4, color.filled())))
            .map_err(text)?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(text)?;
    Ok(())
}

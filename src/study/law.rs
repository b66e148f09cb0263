//! The laws behind tessellation answers: how the edge angle per-vertex lighting needs falls
//! as highlights sharpen (theory: a highlight's angular width goes as 1/√m), and how the
//! vertex spacing it needs under a point light shrinks as the light comes closer (the
//! pool's width goes as the light's height).

use crate::report::{ReferencePer, SummaryReport, SweepSummary};

/// y = c · x^k fitted by least squares on (ln x, ln y): `(k, c)`. None for fewer than two
/// points with distinct positive x.
pub fn power_law(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> =
        points.iter().filter(|(x, y)| *x > 0.0 && *y > 0.0).map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / n, logs.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if logs.len() < 2 || sxx == 0.0 {
        return None;
    }
    let k = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx;
    Some((k, (my - k * mx).exp()))
}

/// For a tessellation sweep crossed with a shininess series: (shininess, mean edge angle in
/// degrees of Gouraud's required mesh) for every series where Gouraud meets the budget.
pub fn required_edge_angles(summary: &SummaryReport, sweep: &SweepSummary) -> Vec<(f64, f64)> {
    let shininess_series = summary
        .cases
        .iter()
        .any(|c| c.sweep == sweep.name && c.series_parameter.as_deref() == Some("material.shininess"));
    if sweep.reference_per != ReferencePer::Sweep || !shininess_series {
        return Vec::new();
    }
    sweep
        .answers
        .iter()
        .filter_map(|a| {
            let (m, level) = (a.series_value?, a.answer.gouraud_required?);
            let case = summary
                .cases
                .iter()
                .find(|c| c.sweep == sweep.name && c.series_value == Some(m) && c.value == Some(level) && c.ran())?;
            Some((m, case.result()?.edge_angle_deg))
        })
        .collect()
}

/// The plane's side, [-1, 1]: its quads per side set the vertex spacing 2 / quads.
const PLANE_SIDE: f64 = 2.0;

/// For a plane tessellation sweep crossed with a series of a light's height (its world z,
/// `lights.K.point.position.2`, the plane lying at z = 0): (series
/// value, vertex spacing of Gouraud's required mesh, 2 / quads) for every series where
/// Gouraud meets the budget.
pub fn required_spacings(summary: &SummaryReport, sweep: &SweepSummary) -> Vec<(f64, f64)> {
    let height_series = summary.cases.iter().any(|c| {
        c.sweep == sweep.name
            && c.series_parameter.as_deref().is_some_and(|p| p.starts_with("lights.") && p.ends_with(".position.2"))
    });
    if sweep.parameter.as_deref() != Some("object.mesh.plane.quads") || !height_series {
        return Vec::new();
    }
    sweep.answers.iter().filter_map(|a| Some((a.series_value?, PLANE_SIDE / a.answer.gouraud_required?))).collect()
}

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

/// The fitted law of the required edge angle, 6.5° · m^−0.46 (the coarsest icosphere on
/// which Gouraud meets the default budget under a directional light, m = 10…1000; see
/// docs/study.md): the angle between an edge's two normals that no view should exceed.
pub fn law_edge_angle_deg(shininess: f64) -> f64 {
    LAW_COEFFICIENT_DEG * shininess.max(1.0).powf(LAW_EXPONENT)
}

/// The coefficient of [`law_edge_angle_deg`], degrees.
pub const LAW_COEFFICIENT_DEG: f64 = 6.5;
/// The exponent of [`law_edge_angle_deg`].
pub const LAW_EXPONENT: f64 = -0.46;

/// The classic vertex rule: at least two vertices across a highlight's width at half its
/// peak. Under Phong's max(0, r·v)^m the peak halves where r turns by acos(2^(−1/m)) from
/// v, and r turns twice as fast as the normal, so the highlight's full width at half peak
/// is acos(2^(−1/m)) of normal angle; two vertices across it ask for edges of half that.
pub fn vertex_rule_edge_angle_deg(shininess: f64) -> f64 {
    0.5 * 0.5f64.powf(1.0 / shininess.max(1.0)).acos().to_degrees()
}

#[cfg(test)]
mod rule_tests {
    use super::*;

    #[test]
    fn the_rules_at_the_exercises_shininess() {
        // 6.5 · 60^−0.46 = 6.5 · e^(−0.46 · 4.0943) = 6.5 · 0.15207 = 0.9885°.
        assert!((law_edge_angle_deg(60.0) - 0.9885).abs() < 0.0005);
        // 2^(−1/60) = 0.988514; acos = 8.690°; half of it 4.346°.
        assert!((vertex_rule_edge_angle_deg(60.0) - 4.346).abs() < 0.001);
        // Sharper highlights ask for smaller angles under both rules.
        assert!(law_edge_angle_deg(600.0) < law_edge_angle_deg(60.0));
        assert!(vertex_rule_edge_angle_deg(600.0) < vertex_rule_edge_angle_deg(60.0));
    }
}

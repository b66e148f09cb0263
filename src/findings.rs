//! `FINDINGS.md`: the study's results in a few paragraphs, from the reports of a run.

use std::fmt::Write as _;

use crate::report::{SummaryReport, TimingsReport};
use crate::stability::StabilityReport;

/// The findings of a run, as Markdown. `figures` is the folder (relative to the page) that
/// holds `exercise-composite.png`.
pub fn findings(
    summary: &SummaryReport,
    timings: &TimingsReport,
    stability: &StabilityReport,
    figures: &str,
) -> String {
    let mut md = String::new();
    let a = &summary.adapter;
    let _ = writeln!(md, "# Findings\n");
    let _ = writeln!(
        md,
        "Suite `{}`, {} cases, on {} ({}, driver {}). Regenerate with `cargo run --release` \
         (writes `reports/latest/FINDINGS.md`).\n",
        summary.suite,
        summary.cases.len(),
        a.name,
        a.backend,
        a.driver
    );
    if let Some(case) = summary.cases.iter().find(|c| c.sweep == "exercise") {
        if let Some(r) = &case.result {
            let _ = writeln!(md, "## The exercise scene\n");
            let _ = writeln!(md, "![Gouraud, Phong and the error heatmap]({figures}/exercise-composite.png)\n");
            let _ = writeln!(
                md,
                "Per-vertex lighting of Suzanne (967 triangles) against per-fragment lighting: p99 of the \
                 max-channel error {:.3} ({:.0} levels of 255), RMSE {:.4}, maximum {:.3}, FLIP {}. Of the \
                 reference's highlights, {} are missed, {} attenuated and {} captured; {} are spurious. The \
                 specular term explains {} of the squared error.\n",
                r.p99,
                r.p99 * 255.0,
                r.rmse,
                r.max,
                r.flip.map_or("off".to_owned(), |f| format!("{f:.3}")),
                r.highlights.missed,
                r.highlights.attenuated,
                r.highlights.captured,
                r.highlights.spurious,
                r.specular_share.map_or("—".to_owned(), |s| format!("{:.0} %", s * 100.0)),
            );
            let passes = timings.cases.iter().find(|t| t.id == case.id).map(|t| t.passes.clone()).unwrap_or_default();
            let gpu: Vec<Option<f64>> = passes.iter().map(|p| p.gpu_time_ms.as_ref().map(|t| t.median)).collect();
            let time = match (gpu.first().copied().flatten(), gpu.get(1).copied().flatten()) {
                (Some(g), Some(p)) => {
                    format!("; its GPU pass takes {p:.2} ms against Gouraud's {g:.2} ms ({:.2}×)", p / g)
                }
                _ => String::new(),
            };
            let _ = writeln!(
                md,
                "Cost: Phong evaluates the lighting {} times ({}) against Gouraud's {}, {:.0}× more{time}.\n",
                r.evaluations.phong,
                r.evaluations.source,
                r.evaluations.gouraud,
                r.evaluations.phong as f64 / r.evaluations.gouraud.max(1) as f64,
            );
        }
    }
    let _ = writeln!(
        md,
        "## What each scene requires\n\nUnder the budget p99 ≤ {:.4} ({:.0} levels) and at most {} missed highlights:\n",
        summary.budget.p99,
        summary.budget.p99 * 255.0,
        summary.budget.missed
    );
    let _ = writeln!(md, "| sweep | answer |\n|---|---|");
    for sweep in &summary.sweeps {
        for answer in &sweep.answers {
            let name = match answer.series_value {
                Some(v) => format!("{} (series {v})", sweep.name),
                None => sweep.name.clone(),
            };
            let _ = writeln!(md, "| {name} | {} |", answer.answer.statement);
        }
    }
    let _ = writeln!(md, "\n## Numerical stability\n");
    let _ = writeln!(md, "The shared lighting function on the GPU against f64 (`shading-study stability`):\n");
    let _ = writeln!(md, "| case | specular error | colour error | tolerance | passed |\n|---|---|---|---|---|");
    for c in &stability.cases {
        let _ = writeln!(
            md,
            "| {} | {:.2e} | {:.2e} | {:.2e} | {} |",
            c.name,
            c.specular_error,
            c.color_error,
            c.tolerance,
            if c.passed { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        md,
        "\nf32 rounds r·v to a few ulps and x^m amplifies that by m: the specular error grows as \
         about m × 1.2e-7, invisible at the exercise's m = 60 and above 1 % from m = 1e5. No case \
         produces NaN or infinity."
    );
    md
}

//! `FINDINGS.md`: the study's results in a few paragraphs, from the reports of a run.

use std::fmt::Write as _;

use crate::layout::{link, RunLayout};
use crate::presentation::answers::answer_rows;
use crate::presentation::statements::views_verdict;
use crate::presentation::words::{budget_text, series_name, show};
use crate::report::{Ranking, StabilityReport, SummaryReport, TimedAnswer, TimingsReport};
use crate::shading::ShadingModel;
use crate::study::{parameter_name, power_law, required_edge_angles, required_spacings, RANKED_STATISTIC};

/// Phong's cost over Gouraud's on the chosen mesh (or the case itself): GPU time and
/// evaluations ratios, as text. GPU times come from the same measurement the answer's
/// statement quotes.
fn ratios(summary: &SummaryReport, timings: &TimingsReport, answer: &TimedAnswer) -> (String, String) {
    let case_id = answer.chosen.first().map(|c| c.choice.case.clone()).or_else(|| {
        summary
            .cases
            .iter()
            .find(|c| c.sweep == answer.sweep && c.series_value == answer.series_value)
            .map(|c| c.id.clone())
    });
    let Some(id) = case_id else { return ("—".into(), "—".into()) };
    let metrics = summary.cases.iter().find(|c| c.id == id).and_then(|c| c.result());
    // The answer's own measurement: its finalists' interleaved round where both models of
    // the case were in it, else the first measurement.
    let finalist = |model: ShadingModel| {
        timings
            .finalists
            .iter()
            .filter(|r| r.sweep == answer.sweep && r.series_value == answer.series_value)
            .flat_map(|r| &r.passes)
            .find(|p| p.case == id && p.model == model)
            .and_then(|p| p.gpu_time_ms.as_ref())
    };
    let passes = timings.cases.iter().find(|t| t.id == id).map(|t| t.passes.as_slice()).unwrap_or(&[]);
    let first = |k: usize| passes.get(k).and_then(|p| p.gpu_time_ms.as_ref());
    let (gouraud, phong) = match (finalist(ShadingModel::Gouraud), finalist(ShadingModel::Phong)) {
        (Some(g), Some(p)) => (Some(g), Some(p)),
        _ => (first(0), first(1)),
    };
    let time = |t: Option<&crate::gpu::Timing>| t.map(|t| RANKED_STATISTIC.value(t));
    let time_ratio = match (time(gouraud), time(phong)) {
        (Some(g), Some(p)) if g > 0.0 => format!("{:.2}×", p / g),
        _ => "—".into(),
    };
    let evaluation_ratio = metrics
        .map_or("—".into(), |r| format!("{:.0}×", r.evaluations.phong as f64 / r.evaluations.gouraud.max(1) as f64));
    (time_ratio, evaluation_ratio)
}

/// The findings of a run, as Markdown, linking the run's figures (relative to the run's
/// folder, where FINDINGS.md is written).
pub fn findings(summary: &SummaryReport, timings: &TimingsReport, stability: &StabilityReport) -> String {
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
    answers(&mut md, summary, timings);
    exercise(&mut md, summary, timings);
    requirements(&mut md, summary, timings);
    laws(&mut md, summary);
    refinements(&mut md, summary, timings);
    plans(&mut md, summary, timings);
    libraries(&mut md, summary);
    stability_table(&mut md, stability);
    md
}

/// Every answer as one row, first: the same table the page opens with.
fn answers(md: &mut String, summary: &SummaryReport, timings: &TimingsReport) {
    let _ = writeln!(md, "## Answers\n");
    let _ = writeln!(
        md,
        "Each answer is the cheapest configuration that meets the budget; its cost is against the cheapest \
         per-fragment configuration that meets it. The sections below give each answer in full.\n"
    );
    let _ = writeln!(md, "| question | answer | deciding number | cost against per-fragment | decided by |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    let cell = |text: &str| text.replace('|', "\\|");
    for row in answer_rows(summary, timings) {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            cell(&row.question),
            cell(&row.answer),
            cell(&row.deciding),
            cell(&row.cost),
            cell(&row.decided_by)
        );
    }
    md.push('\n');
}

/// The exercise scene's numbers and costs.
fn exercise(md: &mut String, summary: &SummaryReport, timings: &TimingsReport) {
    if let Some(case) = summary.cases.iter().find(|c| c.sweep == "exercise") {
        if let Some(r) = case.result() {
            let _ = writeln!(md, "## The exercise scene\n");
            let figure = link(&RunLayout::relative().exercise_figure());
            let _ = writeln!(md, "![Gouraud, Phong and the error heatmap]({figure})\n");
            let _ = writeln!(
                md,
                "Per-vertex lighting of Suzanne (967 triangles) against per-fragment lighting: p99 of the \
                 max-channel error {:.3} ({:.0} levels of 255), RMSE {:.4}, maximum {:.3}, largest error inside a \
                 highlight {:.3} ({:.0} levels), FLIP {}. Of the reference's highlights, {} are missed, {} \
                 attenuated, {} distorted and {} captured; {} are spurious. The specular term explains {} of the \
                 squared error.\n",
                r.p99,
                r.p99 * 255.0,
                r.rmse,
                r.max,
                r.highlight_max,
                r.highlight_max * 255.0,
                r.flip.map_or("off".to_owned(), |f| format!("{f:.3}")),
                r.highlights.missed,
                r.highlights.attenuated,
                r.highlights.distorted,
                r.highlights.captured,
                r.highlights.spurious,
                r.specular_share.map_or("—".to_owned(), |s| format!("{:.0} %", s * 100.0)),
            );
            let passes = timings.cases.iter().find(|t| t.id == case.id).map(|t| t.passes.clone()).unwrap_or_default();
            let gpu: Vec<Option<f64>> =
                passes.iter().map(|p| p.gpu_time_ms.as_ref().map(|t| RANKED_STATISTIC.value(t))).collect();
            let time = match (gpu.first().copied().flatten(), gpu.get(1).copied().flatten()) {
                (Some(g), Some(p)) => {
                    format!(
                        "; on the shipped pipelines its GPU pass takes {p:.2} ms against Gouraud's {g:.2} ms ({:.2}×, \
                         the {} of the repetitions)",
                        p / g,
                        RANKED_STATISTIC.name()
                    )
                }
                _ => String::new(),
            };
            let _ = writeln!(
                md,
                "Cost: Phong evaluates the lighting {} times ({}) against Gouraud's {}, {:.0}× more{time}.\n",
                r.evaluations.phong,
                r.evaluations.source.name(),
                r.evaluations.gouraud,
                r.evaluations.phong as f64 / r.evaluations.gouraud.max(1) as f64,
            );
        }
    }
}

/// What each scene requires: every answer with Phong's cost over Gouraud's.
fn requirements(md: &mut String, summary: &SummaryReport, timings: &TimingsReport) {
    let _ = writeln!(md, "## What each scene requires\n");
    let _ = writeln!(
        md,
        "Every configuration — Gouraud and Phong at every value — is judged against its sweep's reference under the \
         budget: {}. A sweep that changes the mesh has one reference per series (Phong on the mesh as authored, or \
         on the finest tessellation); a sweep that changes the scene has Phong at each value as that value's \
         reference. Answers rank the configurations that meet the budget by {}{}. The last two columns are \
         Phong's cost over Gouraud's on the chosen configuration's mesh.\n",
        budget_text(&summary.budget),
        timings.answers.first().map_or("GPU time", |t| t.ranked_by.name()),
        timings.answers.first().filter(|t| t.ranked_by == Ranking::GpuTime).map_or(String::new(), |t| format!(
            " (the {} of the passes, with its noise): the configurations that could each be the cheapest are \
             measured again with their repetitions interleaved, costs within each other's noise are a tie, broken \
             by fewer lighting evaluations, then fewer vertices, and each answer says what decided it",
            t.statistic.name()
        ))
    );
    let _ = writeln!(
        md,
        "| sweep | reference | answer | decided by | Phong / Gouraud GPU time | Phong / Gouraud evaluations |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for answer in &timings.answers {
        let sweep = summary.sweeps.iter().find(|s| s.name == answer.sweep);
        let name = match answer.series_value {
            Some(v) => {
                format!("{} ({} {})", answer.sweep, series_name(summary, &answer.sweep).unwrap_or_default(), show(v))
            }
            None => answer.sweep.clone(),
        };
        let reference = match sweep.and_then(|s| s.reference_value.map(|v| (s, v))) {
            Some((s, v)) => {
                let p = s.parameter.as_deref().map_or("", parameter_name);
                format!("Phong at {p} {}", show(v))
            }
            None => "Phong at each value".to_owned(),
        };
        let (time, evaluations) = ratios(summary, timings, answer);
        let mut decided: Vec<&str> = Vec::new();
        for c in &answer.chosen {
            if !decided.contains(&c.decided_by.name()) {
                decided.push(c.decided_by.name());
            }
        }
        let decided = if decided.is_empty() { "—".to_owned() } else { decided.join(", ") };
        let _ = writeln!(md, "| {name} | {reference} | {} | {decided} | {time} | {evaluations} |", answer.statement);
    }
}

/// The fitted law of every sweep that has one.
fn laws(md: &mut String, summary: &SummaryReport) {
    for sweep in &summary.sweeps {
        let spacings = required_spacings(summary, sweep);
        if let Some((k, c)) = power_law(&spacings) {
            let series = summary.cases.iter().find(|c| c.sweep == sweep.name).and_then(|c| c.series_parameter.clone());
            let _ = writeln!(
                md,
                "\n**The law ({}).** The vertex spacing of the coarsest plane on which Gouraud meets the budget \
                 shrinks with the point light's height h ({}) as **{c:.3} · h^{k:.2}** (least squares in log–log \
                 over h = {}, required quads per side {}; the pool's width goes as h, exponent 1).",
                sweep.name,
                series.unwrap_or_default(),
                spacings.iter().map(|p| show(p.0)).collect::<Vec<_>>().join(", "),
                spacings.iter().map(|p| show(2.0 / p.1)).collect::<Vec<_>>().join(", "),
            );
        }
        let points = required_edge_angles(summary, sweep);
        let Some((k, c)) = power_law(&points) else { continue };
        let all: Vec<f64> = sweep.answers.iter().filter_map(|a| a.series_value).collect();
        let none: Vec<String> = all.iter().filter(|m| !points.iter().any(|p| p.0 == **m)).map(|m| show(*m)).collect();
        let _ = writeln!(
            md,
            "\n**The law ({}).** The mean edge angle of the coarsest mesh on which Gouraud meets the budget falls \
             with shininess m as **{c:.1}° · m^{k:.2}** (least squares in log–log over m = {}; theory: a \
             highlight's angular width goes as 1/√m, exponent −0.5).{}",
            sweep.name,
            points.iter().map(|p| show(p.0)).collect::<Vec<_>>().join(", "),
            if none.is_empty() {
                String::new()
            } else {
                format!(" At m = {} no level in the sweep is fine enough.", none.join(", "))
            }
        );
    }
}

/// Each refinement: its statement, wireframe and meshes.
fn refinements(md: &mut String, summary: &SummaryReport, timings: &TimingsReport) {
    for r in &summary.refinements {
        let _ = writeln!(md, "\n## Refining `{}` where vertex lighting fails\n", r.name);
        let timing = timings.refinements.iter().find(|t| t.name == r.name);
        let _ = writeln!(
            md,
            "`shading-study refine` splits only the triangles that draw a pixel breaking the budget (against Phong on \
             the original mesh), conformingly, with new vertices on the original triangles carrying their interpolated \
             normal. {}.{}\n",
            r.statement,
            timing.map_or(String::new(), |t| format!(
                " The adaptive loop took {:.1} s ({} meshes judged); the uniform comparison {:.1} s",
                t.refine_ms / 1e3,
                t.iterations,
                t.uniform_ms / 1e3
            ))
        );
        let _ = writeln!(
            md,
            "![the refined mesh's visible edges over its Gouraud render]({})\n",
            link(&RunLayout::relative().wireframe_figure(&r.name))
        );
        let _ = writeln!(md, "| mesh | vertices | triangles | what fails |\n|---|---|---|---|");
        let fails = |views: &[crate::report::ViewJudged]| match views_verdict(views) {
            text if views.iter().all(|v| v.failures.is_empty()) => format!("nothing: {text}"),
            text => text,
        };
        for m in r.meshes() {
            let _ = writeln!(md, "| {} | {} | {} | {} |", m.label, m.mesh.vertices, m.mesh.triangles, fails(m.views));
        }
    }
}

/// Each shading plan: its answer, its objects, its image.
fn plans(md: &mut String, summary: &SummaryReport, timings: &TimingsReport) {
    for r in &summary.plans {
        let _ = writeln!(md, "\n## Shading `{}` per object\n", r.name);
        let timing = timings.plans.iter().find(|t| t.name == r.name);
        let _ = writeln!(
            md,
            "Each object is judged on its own pixels against all-Phong; the cheapest shading by lighting \
             evaluations (vertices for Gouraud, covered pixels for Phong) that meets the budget is chosen, and the \
             plan is drawn as one image, each object with its own pipeline. {}\n",
            crate::presentation::plan_statement(r, timing)
        );
        let _ = writeln!(md, "| object | vertices | pixels | shading | what fails |\n|---|---|---|---|---|");
        for o in &r.objects {
            let _ = writeln!(md, "| {} |", crate::presentation::object_cells(o).join(" | "));
        }
        let files = RunLayout::relative().plan(&r.name);
        let _ = writeln!(
            md,
            "\n![the plan's image, each object shaded as planned]({}) ![all-Phong, the reference]({})",
            link(&files.image()),
            link(&files.reference())
        );
    }
}

/// Each library: its statement, a row per asset, the assets left out.
fn libraries(md: &mut String, summary: &SummaryReport) {
    let cell = |text: &str| text.replace('|', "\\|");
    for library in &summary.libraries {
        let _ = writeln!(md, "\n## Library `{}`\n", library.name);
        let _ = writeln!(md, "{}\n", crate::presentation::library_statement(library));
        let columns = crate::presentation::LIBRARY_COLUMNS;
        let _ = writeln!(md, "| {} |\n|{}", columns.join(" | "), "---|".repeat(columns.len()));
        for row in &library.assets {
            let cells = crate::presentation::asset_cells(row).map(|c| cell(&c));
            let _ = writeln!(md, "| {} |", cells.join(" | "));
        }
        for skipped in &library.skipped {
            let _ = writeln!(md, "| {} | left out: {} | | | | |", cell(&skipped.asset), cell(&skipped.reason));
        }
    }
}

/// The stability probe's cases.
fn stability_table(md: &mut String, stability: &StabilityReport) {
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
}

//! A library's table as a reader sees it: one line per asset, what its plan chose, what it
//! costs against shading everything per fragment, and the object that needs the most.

use crate::report::{AssetRow, LibraryReport, ShadingCounts};

use super::plan::shading_text;
use super::words::count;

/// The table's header.
pub const LIBRARY_COLUMNS: [&str; 6] =
    ["asset", "objects", "plan", "cost against all-Phong", "as one image", "worst object"];

/// One asset's cells, in [`LIBRARY_COLUMNS`]' order.
pub fn asset_cells(row: &AssetRow) -> [String; 6] {
    let worst = row.worst_object.as_ref().map_or_else(
        || "—".to_owned(),
        |w| {
            format!(
                "{}: {} inside highlights per vertex as authored; {}",
                w.name,
                count((w.highlight_max * 255.0).round() as usize, "level"),
                shading_text(w.chosen)
            )
        },
    );
    [
        row.asset.clone(),
        row.objects.to_string(),
        shading_counts(&row.shading),
        row.cost_ratio.map_or_else(
            || "— (no pixel)".to_owned(),
            |r| format!("{r:.2}× ({} of {} evaluations)", row.evaluations, row.all_phong_evaluations),
        ),
        if row.meets_budget { "meets the budget".to_owned() } else { "breaks the budget".to_owned() },
        worst,
    ]
}

/// "2 Gouraud as authored, 1 Phong": the non-zero counts.
pub fn shading_counts(c: &ShadingCounts) -> String {
    let parts: Vec<String> = [
        (c.gouraud, "Gouraud as authored"),
        (c.subdivided, "Gouraud subdivided"),
        (c.refined, "Gouraud refined"),
        (c.phong, "Phong"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    if parts.is_empty() {
        "no object".to_owned()
    } else {
        parts.join(", ")
    }
}

/// The sentence over a library's table: how many assets ship with vertex lighting alone,
/// how many need some per-fragment lighting, and how many were left out.
pub fn library_statement(library: &LibraryReport) -> String {
    let all = library.assets.len();
    let per_vertex = library.assets.iter().filter(|a| a.shading.phong == 0 && a.meets_budget).count();
    let mut text = format!(
        "Of {} of library `{}`, {per_vertex} can ship with vertex lighting alone (every object per vertex, the \
         plan within the budget as one image)",
        count(all, "asset"),
        library.name
    );
    let verb = |n: usize, one: &str, many: &str| if n == 1 { one.to_owned() } else { many.to_owned() };
    let with_phong = library.assets.iter().filter(|a| a.shading.phong > 0).count();
    if with_phong > 0 {
        text.push_str(&format!(
            "; {with_phong} {} per-fragment lighting on some object",
            verb(with_phong, "needs", "need")
        ));
    }
    let breaking = library.assets.iter().filter(|a| !a.meets_budget).count();
    if breaking > 0 {
        text.push_str(&format!(
            "; {breaking} {} the budget as one image even as planned",
            verb(breaking, "breaks", "break")
        ));
    }
    text.push('.');
    if !library.skipped.is_empty() {
        text.push_str(&format!(
            " {} left out as bad: {}.",
            library.skipped.len(),
            library.skipped.iter().map(|s| s.asset.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    text
}

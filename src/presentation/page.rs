//! `index.html`: one self-contained page over a suite run — summary table, every case's
//! pictures, metrics and costs, every sweep's plots and answer. A pure function of the
//! reports; images are referenced relatively, nothing is fetched from a network.

use std::fmt::Write as _;

use crate::layout::{link, RunLayout};
use crate::presentation::answers::answer_rows;
use crate::presentation::words::{budget_text, show};
use crate::report::{CaseSummary, SummaryReport, TimingsReport};
use crate::shading::ShadingModel;
use crate::study::parameter_name;

/// Escapes text for HTML content and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn anchor(id: &str) -> String {
    format!("case-{}", id.replace(['/', '.', '='], "-"))
}

fn number(value: Option<f64>, digits: usize) -> String {
    value.map_or("—".to_owned(), |v| format!("{v:.digits$}"))
}

/// A colour error (0..1) in levels of 255, the unit the statements and the budget use.
fn levels(value: f64) -> String {
    format!("{:.1}", value * 255.0)
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse;margin:.5em 0}\
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:right}th{background:#eee;cursor:pointer}\
td:first-child,th:first-child{text-align:left}.pictures{display:flex;gap:.5em;flex-wrap:wrap}\
figure{margin:0}figcaption{font-size:.85em}img{image-rendering:pixelated;max-width:100%}\
section{border-top:1px solid #ccc;margin-top:1.5em}.failed{color:#b00}.answer{font-weight:bold}\
#answers-table td,#answers-table th{text-align:left}#answers-table td:nth-child(2){font-weight:bold}";

/// Sorting by a header click, the render toggle, and a self-check a browser test reads:
/// `?selfcheck` fills `#self-check` with what the page found once every image settled.
const SCRIPT: &str = r#"
function sortBy(th) {
  const table = th.closest('table'), body = table.tBodies[0], k = th.cellIndex;
  const up = th.dataset.order !== 'up'; th.dataset.order = up ? 'up' : 'down';
  const key = r => { const t = r.cells[k].dataset.value ?? r.cells[k].textContent; const n = parseFloat(t); return isNaN(n) ? t : n; };
  [...body.rows].sort((a, b) => { const x = key(a), y = key(b); return (x > y ? 1 : x < y ? -1 : 0) * (up ? 1 : -1); })
    .forEach(r => body.appendChild(r));
}
function toggle(button) {
  const img = button.closest('figure').querySelector('img');
  const next = img.dataset.shown === 'gouraud' ? 'phong' : 'gouraud';
  img.src = img.dataset[next]; img.dataset.shown = next;
  img.alt = next + ' render'; button.textContent = 'showing ' + next + ' (click to flip)';
}
document.querySelectorAll('th').forEach(th => th.addEventListener('click', () => sortBy(th)));
document.querySelectorAll('button.flip').forEach(b => b.addEventListener('click', () => toggle(b)));
if (location.search.includes('selfcheck')) {
  window.addEventListener('load', () => {
    const images = [...document.images];
    const loaded = images.filter(i => i.complete && i.naturalWidth > 0).length;
    const rows = document.querySelectorAll('#summary tbody tr').length;
    const table = document.getElementById('answers-table');
    const top = table ? table.getBoundingClientRect().top + window.scrollY : null;
    const above = [...document.querySelectorAll('.answer')].filter(e => e.getBoundingClientRect().top + window.scrollY < top).length;
    const button = document.querySelector('button.flip');
    let toggled = null;
    if (button) {
      const img = button.closest('figure').querySelector('img'), before = img.getAttribute('src');
      toggle(button); toggled = img.getAttribute('src') !== before && img.getAttribute('src') === img.dataset.phong; toggle(button);
    }
    const order = [...document.querySelectorAll('body > section')].map(s => s.id);
    // The smallest plot text as displayed, CSS pixels: its size in the image scaled as shown.
    const sized = images.filter(i => i.dataset.textPx && i.naturalWidth > 0);
    const plotText = sized.length ? Math.min(...sized.map(i => Number(i.dataset.textPx) * i.clientWidth / i.naturalWidth)) : null;
    document.getElementById('self-check').textContent =
      JSON.stringify({images: images.length, loaded, rows, cases: Number(document.body.dataset.cases), toggled, order,
        plots: sized.length, plot_text_px: plotText, answers_top: top,
        answer_rows: table ? table.tBodies[0].rows.length : null, sentences_above_answers: above,
        viewport_height: window.innerHeight});
  });
}
"#;

fn case_row(case: &CaseSummary) -> String {
    let link = format!("<a href=\"#{}\">{}</a>", anchor(&case.id), escape(&case.id));
    match case.result() {
        None => format!("<tr><td>{link}</td><td class=\"failed\" colspan=\"12\">failed: {}</td></tr>", escape(case.error().unwrap_or(""))),
        Some(r) => format!(
            "<tr><td>{link}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            levels(r.mean),
            levels(r.rmse),
            levels(r.p99),
            levels(r.max),
            levels(r.highlight_max),
            number(r.flip, 4),
            r.highlights.missed,
            r.highlights.attenuated,
            r.highlights.distorted,
            r.highlights.spurious,
            number(r.specular_share, 2),
            r.evaluations.gouraud,
        ),
    }
}

/// The page for a run whose files sit beside it (`<case>/…png`, `plots/…png`).
pub fn index(summary: &SummaryReport, timings: &TimingsReport, plots: &[String]) -> String {
    let mut page = String::new();
    let adapter = format!("{} ({}, {})", summary.adapter.name, summary.adapter.backend, summary.adapter.driver);
    let _ = write!(
        page,
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>shading-study: {suite}</title>\
         <style>{STYLE}</style></head>\n<body data-cases=\"{n}\"><h1>shading-study: suite <code>{suite}</code></h1>\n",
        suite = escape(&summary.suite),
        n = summary.cases.len(),
    );
    answers_section(&mut page, summary, timings);
    let _ = writeln!(
        page,
        "<p>Gouraud (per vertex, the exercise) against Phong (per fragment, the reference) on {adapter}. Error budget: \
         {budget}. Each answer is the cheapest configuration that meets the budget; its cost is against the \
         cheapest per-fragment configuration that meets it. Below: each sweep's answer in full with its filmstrip \
         and figures, then the table of every case's shading-only error (Gouraud against Phong on the same mesh, \
         in levels of 255). Click a column header to sort.</p>",
        adapter = escape(&adapter),
        budget = escape(&budget_text(&summary.budget)),
    );
    sweep_sections(&mut page, summary, timings, plots);
    refinement_sections(&mut page, summary);
    plan_sections(&mut page, summary);
    library_sections(&mut page, summary);
    page.push_str(
        "<section id=\"cases\"><h2>every case</h2><p>Errors in levels of 255 (FLIP 0..1).</p>\
         <table id=\"summary\"><thead><tr><th>case</th><th>mean</th><th>RMSE</th><th>p99</th><th>max</th><th>highlight error</th><th>FLIP</th>\
         <th>missed</th><th>attenuated</th><th>distorted</th><th>spurious</th><th>specular share</th><th>Gouraud evaluations</th></tr></thead><tbody>\n",
    );
    for case in &summary.cases {
        page.push_str(&case_row(case));
        page.push('\n');
    }
    page.push_str("</tbody></table></section>\n<pre id=\"self-check\"></pre>\n");
    for case in &summary.cases {
        case_section(&mut page, case, timings, &adapter);
    }
    let _ = write!(page, "<script>{SCRIPT}</script>\n</body></html>\n");
    page
}

/// Every answer as one row, first: what was asked, the answer, the number that decided
/// it, its cost against per-fragment shading and what broke a tie; each row links to its
/// section, where the sentences and figures are.
fn answers_section(page: &mut String, summary: &SummaryReport, timings: &TimingsReport) {
    page.push_str(
        "<section id=\"answers\"><table id=\"answers-table\"><thead><tr><th>question</th><th>answer</th>\
         <th>deciding number</th><th>cost against per-fragment</th><th>decided by</th></tr></thead><tbody>\n",
    );
    for row in answer_rows(summary, timings) {
        let _ = writeln!(
            page,
            "<tr><td><a href=\"#{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&row.section),
            escape(&row.question),
            escape(&row.answer),
            escape(&row.deciding),
            escape(&row.cost),
            escape(&row.decided_by),
        );
    }
    page.push_str("</tbody></table></section>\n");
}

/// Each sweep's answers and figures.
fn sweep_sections(page: &mut String, summary: &SummaryReport, timings: &TimingsReport, plots: &[String]) {
    for sweep in &summary.sweeps {
        let name = escape(&sweep.name);
        let _ = write!(page, "<section id=\"sweep-{name}\"><h2>sweep <code>{name}</code></h2>");
        let parameter = sweep.parameter.as_deref().map_or("", parameter_name);
        let reference = match sweep.reference_value {
            Some(v) => format!("one reference: Phong at {parameter} {}", show(v)),
            None => "each value is its own reference (Phong there)".to_owned(),
        };
        let _ = write!(page, "<p>{}</p>", escape(&reference));
        for a in timings.answers.iter().filter(|a| a.sweep == sweep.name) {
            let series = a.series_value.map_or(String::new(), |v| format!("series {}: ", show(v)));
            let _ = write!(page, "<p class=\"answer\">{}{}</p>", escape(&series), escape(&a.statement));
        }
        // The suite's own models (users' shaders), as the summary decided them.
        for a in &sweep.answers {
            for m in &a.answer.models_required {
                let series = a.series_value.map_or(String::new(), |v| format!("series {}: ", show(v)));
                let where_ = match (m.required, sweep.parameter.is_some()) {
                    (Some(v), true) => format!("meets the budget from {parameter} {}", show(v)),
                    (Some(_), false) | (None, false) if !m.meets_budget.is_empty() => "meets the budget".to_owned(),
                    _ => "meets the budget nowhere in this sweep".to_owned(),
                };
                let _ = write!(
                    page,
                    "<p class=\"answer\">{}model <code>{}</code> {}</p>",
                    escape(&series),
                    escape(&m.name),
                    escape(&where_)
                );
            }
        }
        for plot in plots.iter().filter(|p| p.starts_with(&format!("{}-", sweep.name))) {
            // Every plot at its own size, so its text reads at 100 % (the self-check measures
            // it as displayed); filmstrips carry no text to size.
            let text = if plot.ends_with(crate::layout::FILMSTRIP_SUFFIX) {
                String::new()
            } else {
                format!(" data-text-px=\"{}\"", crate::presentation::plots::TEXT_PX)
            };
            let src = escape(&link(&RunLayout::relative().plot(plot)));
            let _ = write!(page, "<img src=\"{src}\" alt=\"{}\"{text}>", escape(plot));
        }
        page.push_str("</section>\n");
    }
}

/// Each plan's statement, objects and images.
fn plan_sections(page: &mut String, summary: &SummaryReport) {
    for r in &summary.plans {
        let name = escape(&r.name);
        let _ = write!(
            page,
            "<section id=\"plan-{name}\"><h2>shading plan <code>{name}</code></h2><p class=\"answer\">{}</p>",
            escape(&r.statement)
        );
        let files = RunLayout::relative().plan(&r.name);
        let src = |file: std::path::PathBuf| escape(&link(&file));
        let _ = write!(
            page,
            "<div class=\"pictures\"><figure><img src=\"{}\" alt=\"the plan\"><figcaption>the plan: each object \
             with its own pipeline</figcaption></figure><figure><img src=\"{}\" alt=\"all-Phong\"><figcaption>\
             all-Phong, the reference</figcaption></figure><figure><img src=\"{}\" alt=\"objects\"><figcaption>\
             which object each pixel shows</figcaption></figure></div>",
            src(files.image()),
            src(files.reference()),
            src(files.objects())
        );
        page.push_str(
            "<table><thead><tr><th>object</th><th>vertices</th><th>pixels</th><th>shading</th><th>what fails</th>\
             </tr></thead><tbody>",
        );
        for o in &r.objects {
            page.push_str("<tr>");
            for cell in crate::presentation::object_cells(o) {
                let _ = write!(page, "<td>{}</td>", escape(&cell));
            }
            page.push_str("</tr>");
        }
        page.push_str("</tbody></table></section>\n");
    }
}

/// Each library's statement and table.
fn library_sections(page: &mut String, summary: &SummaryReport) {
    for library in &summary.libraries {
        let name = escape(&library.name);
        let _ = write!(
            page,
            "<section id=\"library-{name}\"><h2>library <code>{name}</code></h2><p class=\"answer\">{}</p><table><thead><tr>",
            escape(&crate::presentation::library_statement(library))
        );
        for column in crate::presentation::LIBRARY_COLUMNS {
            let _ = write!(page, "<th>{}</th>", escape(column));
        }
        page.push_str("</tr></thead><tbody>");
        for row in &library.assets {
            page.push_str("<tr>");
            for cell in crate::presentation::asset_cells(row) {
                let _ = write!(page, "<td>{}</td>", escape(&cell));
            }
            page.push_str("</tr>");
        }
        for skipped in &library.skipped {
            let _ = write!(
                page,
                "<tr><td>{}</td><td colspan=\"5\">left out: {}</td></tr>",
                escape(&skipped.asset),
                escape(&skipped.reason)
            );
        }
        page.push_str("</tbody></table></section>\n");
    }
}

/// Each refinement's statement, pictures and meshes.
fn refinement_sections(page: &mut String, summary: &SummaryReport) {
    for r in &summary.refinements {
        let name = escape(&r.name);
        let _ = write!(
            page,
            "<section id=\"refine-{name}\"><h2>refinement <code>{name}</code></h2><p class=\"answer\">{}</p>",
            escape(&r.statement)
        );
        let files = RunLayout::relative().refinement(&r.name);
        let views = r.pictured_views().len();
        for (k, view) in r.pictured_views().iter().enumerate() {
            let src = |path: std::path::PathBuf| escape(&link(&path));
            let _ = write!(
                page,
                "<p>view {}</p><div class=\"pictures\">\
                 <figure><img src=\"{}\" alt=\"heatmap before\"><figcaption>Gouraud on \
                 the original mesh ({} vertices) against Phong</figcaption></figure>\
                 <figure><img src=\"{}\" alt=\"heatmap after\"><figcaption>Gouraud on \
                 the refined mesh ({} vertices) against Phong</figcaption></figure>\
                 <figure><img src=\"{}\" alt=\"refined wireframe\"><figcaption>the refined \
                 mesh's visible edges over its render</figcaption></figure></div>",
                escape(view),
                src(files.heatmap_before(k, views)),
                r.original.vertices,
                src(files.heatmap_after(k, views)),
                r.refined.vertices,
                src(files.wireframe(k, views)),
            );
        }
        page.push_str("<table><thead><tr><th>mesh</th><th>vertices</th><th>triangles</th><th>meets budget</th></tr></thead><tbody>");
        for m in r.meshes() {
            let _ = write!(
                page,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                m.label,
                m.mesh.vertices,
                m.mesh.triangles,
                if m.meets_budget { "yes" } else { "no" }
            );
        }
        page.push_str("</tbody></table></section>\n");
    }
}

/// One case: its pictures, metrics and costs.
fn case_section(page: &mut String, case: &CaseSummary, timings: &TimingsReport, adapter: &str) {
    let id = escape(&case.id);
    let _ = write!(page, "<section id=\"{}\"><h2>{id}</h2>", anchor(&case.id));
    let Some(r) = case.result() else {
        let _ = writeln!(page, "<p class=\"failed\">failed: {}</p></section>", escape(case.error().unwrap_or("")));
        return;
    };
    let files = RunLayout::relative().case(&case.id);
    let src = |path: std::path::PathBuf| escape(&link(&path));
    let (gouraud, phong) = (src(files.render(ShadingModel::Gouraud)), src(files.render(ShadingModel::Phong)));
    let (heatmap, highlights) = (src(files.diff().heatmap()), src(files.diff().highlights()));
    let _ = write!(
        page,
        "<div class=\"pictures\"><figure><img src=\"{gouraud}\" data-gouraud=\"{gouraud}\" \
         data-phong=\"{phong}\" data-shown=\"gouraud\" alt=\"gouraud render\"><figcaption>\
         <button class=\"flip\">showing gouraud (click to flip)</button></figcaption></figure>\
         <figure><img src=\"{phong}\" alt=\"phong render\"><figcaption>Phong (reference)</figcaption></figure>\
         <figure><img src=\"{heatmap}\" alt=\"heatmap\"><figcaption>max-channel error</figcaption></figure>\
         <figure><img src=\"{highlights}\" alt=\"highlights\"><figcaption>highlights: missed red, attenuated \
         orange, distorted yellow, captured cyan, spurious magenta</figcaption></figure></div>"
    );
    let _ = write!(
        page,
        "<table><thead><tr><th>metric (colour errors in levels of 255)</th><th>value</th></tr></thead><tbody>\
         <tr><td>mean</td><td>{}</td></tr><tr><td>RMSE</td><td>{}</td></tr><tr><td>p99</td><td>{}</td></tr>\
         <tr><td>max</td><td>{}</td></tr><tr><td>largest error inside a highlight</td><td>{}</td></tr>\
         <tr><td>FLIP mean</td><td>{}</td></tr>\
         <tr><td>highlights missed / attenuated / distorted / captured / spurious</td><td>{} / {} / {} / {} / {}</td></tr>\
         <tr><td>specular share of Σe²</td><td>{}</td></tr></tbody></table>",
        levels(r.mean),
        levels(r.rmse),
        levels(r.p99),
        levels(r.max),
        levels(r.highlight_max),
        number(r.flip, 5),
        r.highlights.missed,
        r.highlights.attenuated,
        r.highlights.distorted,
        r.highlights.captured,
        r.highlights.spurious,
        number(r.specular_share, 3),
    );
    let passes = timings.cases.iter().find(|t| t.id == case.id).map(|t| t.passes.as_slice()).unwrap_or(&[]);
    let gpu = |k: usize| number(passes.get(k).and_then(|p| p.gpu_time_ms.as_ref()).map(|t| t.median), 3);
    let _ = writeln!(
        page,
        "<table><thead><tr><th>cost</th><th>Gouraud</th><th>Phong</th></tr></thead><tbody>\
         <tr><td>lighting evaluations ({})</td><td>{}</td><td>{}</td></tr>\
         <tr><td>GPU time of the shipped pipeline, median ms</td><td>{}</td><td>{}</td></tr>\
         <tr><td>vertices / triangles</td><td colspan=\"2\">{} / {}</td></tr>\
         <tr><td>adapter</td><td colspan=\"2\">{}</td></tr></tbody></table></section>",
        escape(r.evaluations.source.name()),
        r.evaluations.gouraud,
        r.evaluations.phong,
        gpu(0),
        gpu(1),
        r.vertices,
        r.triangles,
        escape(adapter),
    );
}

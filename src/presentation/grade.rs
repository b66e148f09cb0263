//! What a student reads of a graded shader: grade.md and the per-vertex error picture.

use image::{Rgb, RgbImage};

use crate::presentation::draw::{error_color, text, INK, PAPER};
use crate::report::{GradeReport, RenderJudged};

/// The per-vertex error over the mesh: `errors` (one per pixel, the interpolated error of
/// the vertices around it; None where the mesh is not drawn) on a log scale from the
/// tolerance (dark: within it) to 1 (light), with a legend line naming the probe scene.
pub fn vertex_error_image(width: u32, height: u32, errors: &[Option<f32>], tolerance: f64, probe: &str) -> RgbImage {
    const LEGEND: u32 = 20;
    let mut image = RgbImage::from_pixel(width, height + LEGEND, PAPER);
    let decades = (1.0 / tolerance).log10().max(1.0);
    for (i, e) in errors.iter().enumerate() {
        let (x, y) = (i as u32 % width, i as u32 / width);
        let color = match e {
            None => Rgb([40, 40, 40]),
            Some(e) => {
                let t = (f64::from(*e) / tolerance).max(1.0).log10() / decades;
                Rgb(error_color(t as f32, 1.0))
            }
        };
        image.put_pixel(x, y, color);
    }
    let legend = format!("vertex error on probe `{probe}`, log scale: dark ≤ {tolerance:.0e} (tolerance), light ≥ 1");
    text(&mut image, INK, 4, height as i32 + 3, &legend);
    image
}

fn judged_line(name: &str, judged: &RenderJudged) -> String {
    let m = &judged.measured;
    let verdict = if judged.meets_budget {
        "meets the budget".to_owned()
    } else {
        let broken: Vec<String> = judged.failures.iter().map(|f| f.criterion.to_string()).collect();
        format!("breaks the budget ({})", broken.join(", "))
    };
    format!(
        "| {name} | {:.1} | {:.1} | {} | {} | {verdict} |",
        m.p99 * 255.0,
        m.highlight_max * 255.0,
        m.highlights.missed,
        m.highlights.attenuated
    )
}

/// grade.md: the verdict, the named mistake and its line, the pictures.
pub fn grade_markdown(report: &GradeReport) -> String {
    let mut md = format!("# {}\n\n**{}**\n\n", report.shader, report.verdict);
    md.push_str(&format!("{}\n\n", report.diagnosis));
    if let Some(line) = report.line {
        md.push_str(&format!("Most likely on line {line} of {} (where the colour is written).\n\n", report.shader));
    }
    md.push_str(&format!("{}.\n\n", report.position.statement));
    for note in &report.notes {
        md.push_str(&format!("Note: {note}\n\n"));
    }
    md.push_str(&format!(
        "## Per vertex, against the exercise's equations (f64)\n\nTolerance {:.1e} (this GPU's own Gouraud: {:.1e}).\n\n\
         | probe | largest error | vertices over | what it shows |\n|---|---|---|---|\n",
        report.tolerance.value, report.tolerance.builtin_error
    ));
    for p in &report.probes {
        let max = p.max_error.map_or("not finite".to_owned(), |e| format!("{e:.2e}"));
        let note = if p.in_verdict { String::new() } else { " (a note, not in the verdict)".to_owned() };
        md.push_str(&format!(
            "| {} | {max} | {} of {} | {}{note} |\n",
            p.name, p.vertices_over, report.vertices, p.why
        ));
    }
    md.push_str("\n![per-vertex error](vertex-error.png)\n\n");
    md.push_str(
        "## Against per-fragment lighting (Phong)\n\n\
         | render | p99 (/255) | highlight max (/255) | missed | attenuated | budget |\n|---|---|---|---|---|---|\n",
    );
    md.push_str(&judged_line("your shader", &report.against_phong.user));
    md.push('\n');
    md.push_str(&judged_line("the exercise's Gouraud", &report.against_phong.builtin));
    md.push_str(&format!(
        "\n\nYour render differs from the exercise's Gouraud by at most {:.0} levels of 255.\n\n\
         ![your shader against the exercise's Gouraud](against-gouraud/heatmap.png)\n\
         ![your shader against Phong](against-phong/heatmap.png)\n\
         ![the exercise's Gouraud against Phong](builtin-against-phong/heatmap.png)\n",
        report.against_phong.user_against_builtin_levels
    ));
    md
}

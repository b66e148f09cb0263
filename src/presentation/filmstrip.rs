//! Filmstrips: for each sweep, the heatmaps of every configuration against the sweep's
//! reference side by side across the swept values, the summary's choice framed and each
//! rejected one captioned with the criterion it breaks. The evidence for the answer.
//!
//! Drawn from the summary's decisions alone (the budget, then lighting evaluations), never
//! from measured times: the same inputs give the same picture, merged or not, however
//! noisy the machine. The GPU-time ranking is timings.json's and the page's.

use image::{Rgb, RgbImage};
use imageproc::drawing::draw_hollow_rect_mut;
use imageproc::rect::Rect;

use crate::presentation::draw::{draw_color_bar, paste, text, text_extent, INK, PAPER};
use crate::presentation::heatmap::plain_heatmap;
use crate::presentation::words::{model_name, short, show};
use crate::report::{Budget, Judged, ReferencePer, SeriesAnswer, SummaryReport, SweepSummary};
use crate::shading::ShadingModel;
use crate::study::{parameter_name, Thumbnails};

/// One sweep's filmstrip, ready to encode.
pub struct Filmstrip {
    /// File name, `<sweep>-filmstrip.png`.
    pub file: String,
    /// The picture.
    pub image: RgbImage,
}

const CHOSEN: Rgb<u8> = Rgb([0, 150, 40]);
const REFERENCE: Rgb<u8> = Rgb([40, 90, 220]);
const FAILED: Rgb<u8> = Rgb([190, 0, 0]);
const LINE: u32 = 15;
const GAP: u32 = 10;
const LABEL_WIDTH: u32 = 70;
const BAR_WIDTH: u32 = 90;

/// One cell of a strip: a thumbnail and its caption lines.
struct Cell<'a> {
    thumbnail: &'a RgbImage,
    lines: Vec<(String, Rgb<u8>)>,
    frame: Option<Rgb<u8>>,
}

/// The filmstrip's colour scale: twice the budget's highlight limit, so the scale's
/// middle is the limit and brighter pixels break it.
pub fn filmstrip_scale(budget: &Budget) -> f32 {
    (2.0 * budget.highlight_max) as f32
}

/// Both models' thumbnails of one case, coloured.
struct Pictures {
    gouraud: RgbImage,
    phong: RgbImage,
}

/// The filmstrips of every sweep with more than one case. `thumbnails[k]` belongs to
/// `summary.cases[k]` (none for a failed case); the colour scale is
/// [`filmstrip_scale`]. The framed cell is the summary's choice: the configuration with the
/// fewest lighting evaluations that meets the budget.
pub fn filmstrips(summary: &SummaryReport, thumbnails: &[Option<Thumbnails>]) -> Vec<Filmstrip> {
    let scale = filmstrip_scale(&summary.budget);
    let pictures: Vec<Option<Pictures>> = thumbnails
        .iter()
        .map(|t| {
            t.as_ref()
                .map(|t| Pictures { gouraud: plain_heatmap(&t.gouraud, scale), phong: plain_heatmap(&t.phong, scale) })
        })
        .collect();
    let mut out = Vec::new();
    for sweep in &summary.sweeps {
        let members: Vec<usize> = (0..summary.cases.len()).filter(|&k| summary.cases[k].sweep == sweep.name).collect();
        if members.len() < 2 {
            continue;
        }
        let strip = Strip { summary, sweep, members: &members, pictures: &pictures };
        let rows = strip.rows();
        let parameter = strip.parameter();
        let reference = if strip.one_reference() {
            sweep.reference_value.map_or("its reference".to_owned(), |v| format!("Phong at {parameter} {}", show(v)))
        } else {
            "Phong at each value".to_owned()
        };
        let title = format!(
            "{}: max-channel error against {reference}, on 0..{}/255 (the budget's highlight limit mid-scale)",
            sweep.name,
            (f64::from(scale) * 255.0).round()
        );
        out.push(Filmstrip { file: crate::layout::filmstrip_file(&sweep.name), image: draw(&title, &rows, scale) });
    }
    out
}

/// One sweep's filmstrip being laid out: its cases (indices into the summary) and their
/// coloured thumbnails.
struct Strip<'a> {
    summary: &'a SummaryReport,
    sweep: &'a SweepSummary,
    members: &'a [usize],
    pictures: &'a [Option<Pictures>],
}

impl<'a> Strip<'a> {
    fn parameter(&self) -> &'a str {
        self.sweep.parameter.as_deref().map_or("case", parameter_name)
    }

    fn one_reference(&self) -> bool {
        self.sweep.reference_per == ReferencePer::Sweep
    }

    /// Rows: per series, Gouraud, then Phong where the sweep has one reference.
    fn rows(&self) -> Vec<(String, Vec<Cell<'a>>)> {
        let mut rows = Vec::new();
        for series in &self.sweep.answers {
            let chosen: Vec<(String, ShadingModel)> =
                series.answer.chosen.iter().map(|c| (c.case.clone(), c.model)).collect();
            let series_name = match (&self.summary.cases[self.members[0]].series_parameter, series.series_value) {
                (Some(p), Some(v)) => format!("{} {}", parameter_name(p), show(v)),
                _ => String::new(),
            };
            let models: &[ShadingModel] =
                if self.one_reference() { &ShadingModel::ALL } else { &[ShadingModel::Gouraud] };
            for &model in models {
                let cells = self
                    .members
                    .iter()
                    .filter(|&&k| self.summary.cases[k].series_value == series.series_value)
                    .filter_map(|&k| self.cell(k, model, series, &chosen))
                    .collect();
                let name = model_name(model);
                let label = if series_name.is_empty() { name.to_owned() } else { format!("{name}, {series_name}") };
                rows.push((label, cells));
            }
        }
        rows
    }

    /// Case `k`'s cell for `model`: its thumbnail, its value, and whether it is chosen, the
    /// reference, meets the budget or which criteria it breaks.
    fn cell(
        &self,
        k: usize,
        model: ShadingModel,
        series: &SeriesAnswer,
        chosen: &[(String, ShadingModel)],
    ) -> Option<Cell<'a>> {
        let case = &self.summary.cases[k];
        let thumbs = self.pictures[k].as_ref()?;
        let judged: Option<&Judged> =
            series.answer.configurations.iter().find(|j| j.choice.case == case.id && j.choice.model == model);
        let thumbnail = match model {
            ShadingModel::Gouraud => &thumbs.gouraud,
            ShadingModel::Phong => &thumbs.phong,
        };
        let value = case.value.map_or(String::new(), |v| format!("{} {}", self.parameter(), show(v)));
        let mut lines = vec![(value, INK)];
        let is_chosen = chosen.contains(&(case.id.clone(), model));
        let is_reference = judged.is_some_and(|j| j.reference == case.id) && model == ShadingModel::Phong;
        let frame = if is_chosen {
            lines.push(("fewest evaluations".to_owned(), CHOSEN));
            Some(CHOSEN)
        } else if is_reference && self.one_reference() {
            lines.push(("reference".to_owned(), REFERENCE));
            Some(REFERENCE)
        } else {
            None
        };
        match judged {
            Some(j) if j.meets_budget && frame.is_none() => lines.push(("meets budget".to_owned(), CHOSEN)),
            Some(j) if j.meets_budget => {}
            Some(j) => {
                for f in j.failures.iter().take(2) {
                    lines.push((short(f), FAILED));
                }
                if j.failures.len() > 2 {
                    lines.push((format!("+{} more", j.failures.len() - 2), FAILED));
                }
            }
            None => {}
        }
        Some(Cell { thumbnail, lines, frame })
    }
}

fn draw(title: &str, rows: &[(String, Vec<Cell>)], scale: f32) -> RgbImage {
    let thumb_width = rows.iter().flat_map(|r| &r.1).map(|c| c.thumbnail.width()).max().unwrap_or(0);
    let thumb_height = rows.iter().flat_map(|r| &r.1).map(|c| c.thumbnail.height()).max().unwrap_or(0);
    let lines = rows.iter().flat_map(|r| &r.1).map(|c| c.lines.len() as u32).max().unwrap_or(0);
    let text_width =
        rows.iter().flat_map(|r| &r.1).flat_map(|c| &c.lines).map(|l| text_extent(&l.0).0).max().unwrap_or(0);
    let cell_width = thumb_width.max(text_width) + GAP;
    let columns = rows.iter().map(|r| r.1.len() as u32).max().unwrap_or(0);
    let label_width = rows.iter().map(|r| text_extent(&r.0).0 + GAP).max().unwrap_or(0).max(LABEL_WIDTH);
    let row_height = thumb_height + lines * LINE + GAP;
    let top = LINE + GAP;
    let width = (label_width + columns * cell_width + BAR_WIDTH).max(text_extent(title).0 + 2 * GAP);
    let height = top + rows.len() as u32 * row_height + GAP;
    let mut image = RgbImage::from_pixel(width, height.max(200), PAPER);
    text(&mut image, INK, GAP as i32 / 2, 4, title);
    for (r, (label, cells)) in rows.iter().enumerate() {
        let y = top + r as u32 * row_height;
        text(&mut image, INK, 4, (y + thumb_height / 2) as i32 - 7, label);
        for (c, cell) in cells.iter().enumerate() {
            let x = label_width + c as u32 * cell_width;
            paste(&mut image, cell.thumbnail, x, y);
            if let Some(color) = cell.frame {
                for inset in 0..3 {
                    let rect = Rect::at(x as i32 + inset, y as i32 + inset)
                        .of_size(cell.thumbnail.width() - 2 * inset as u32, cell.thumbnail.height() - 2 * inset as u32);
                    draw_hollow_rect_mut(&mut image, rect, color);
                }
            }
            for (k, (line, color)) in cell.lines.iter().enumerate() {
                text(&mut image, *color, x as i32, (y + thumb_height + 1 + k as u32 * LINE) as i32, line);
            }
        }
    }
    let bar_x = label_width + columns * cell_width + 8;
    let bar_bottom = (top + thumb_height.max(150)).min(image.height() - 9);
    draw_color_bar(&mut image, bar_x, top, bar_bottom, scale, |v, _| format!("{:.0}", f64::from(v) * 255.0));
    image
}

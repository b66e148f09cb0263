//! `diff`: two PNG images compared, the report and pictures written, the gates applied.

use std::path::PathBuf;

use crate::diff::{diff_pixels, DiffOptions};
use crate::error::Error;
use crate::frame::Pixels8;
use crate::io::load_png;
use crate::jobs::within;
use crate::jobs::write::write_diff_outputs;
use crate::layout::DiffLayout;
use crate::metric::Metric;
use crate::pictured::{diff_and_show_pixels, Shown};
use crate::presentation::images;
use crate::report::DiffReport;

/// When `diff` draws its pictures (heatmap.png, composite.png) beside diff.json.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pictures {
    /// Every time.
    #[default]
    Always,
    /// Only when a gate (`--fail-above`, `--fuzzy`) fails: a CI that gates many pairs
    /// pays for pictures only where someone will look at them.
    OnFailure,
    /// Never: diff.json alone.
    Never,
}

/// What `diff` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct DiffCommand {
    /// The reference image.
    pub reference: PathBuf,
    /// The image under test.
    pub test: PathBuf,
    /// The output folder.
    pub out: PathBuf,
    /// Diff settings; FLIP is computed when asked for or when a gate reads it.
    pub options: DiffOptions,
    /// Top of the heatmap's colour scale.
    pub heatmap_scale: f64,
    /// Gates: exit 1 when a metric exceeds its limit.
    pub fail_above: Vec<(Metric, f64)>,
    /// A reftest-style gate: the largest difference and the differing pixels in ranges.
    pub fuzzy: Option<crate::fuzzy::Fuzzy>,
    /// When the pictures are drawn; a diff written without them removes those of an
    /// earlier diff into the same folder, which would not show this one.
    pub pictures: Pictures,
}

/// A diff written, and what its gates found.
#[derive(Debug, Clone, PartialEq)]
pub struct Diffed {
    /// diff.json's content.
    pub report: DiffReport,
    /// Each gate that failed, in words (`p99 = 0.03 exceeds 0.0078`); empty when all held.
    pub failures: Vec<String>,
    /// What a gate that passed wants said (a `--fuzzy` range that is wider than needed).
    pub notes: Vec<String>,
}

/// Diffs the images, applies the gates, and writes diff.json and (as `pictures` says) the
/// pictures.
pub fn diff_files(command: &DiffCommand) -> Result<Diffed, Error> {
    let DiffCommand { reference, test, out, heatmap_scale, fail_above, fuzzy, pictures, .. } = command;
    let flip = command.options.flip || fail_above.iter().any(|(metric, _)| *metric == Metric::Flip);
    let options = DiffOptions { flip, ..command.options };
    let (reference_pixels, test_pixels) = rayon::join(|| load_png(reference), || load_png(test));
    let (reference_pixels, test_pixels) = (reference_pixels?, test_pixels?);
    let pair = || format!("{} vs {}", reference.display(), test.display());
    // The composite's panels are reduced while the kernel runs when they will be drawn,
    // afterwards when the gates decide, never when nothing is drawn.
    let (d, to_show) = if *pictures == Pictures::Always {
        let (d, shown_reference, shown_test) =
            within(diff_and_show_pixels(reference_pixels, test_pixels, &options), pair)?;
        (d, ToShow::Shown(shown_reference, shown_test))
    } else {
        let d = within(diff_pixels(&reference_pixels, &test_pixels, &options), pair)?;
        (d, ToShow::Pixels(reference_pixels, test_pixels))
    };
    let names = [test.display().to_string(), reference.display().to_string()];
    let mut report = DiffReport::new(&d, &names[1], &names[0], &options, *heatmap_scale);
    report.fuzzy = fuzzy.map(|f| {
        let (largest, pixels) = crate::fuzzy::measure(&d.error.max_channel, &d.error.mask);
        f.judge(largest, pixels)
    });
    let (failures, notes) = gates(&report, fail_above)?;
    let layout = DiffLayout::new(out);
    let drawn = match pictures {
        Pictures::Always => true,
        Pictures::OnFailure => !failures.is_empty(),
        Pictures::Never => false,
    };
    if drawn {
        let (shown_reference, shown_test) = match to_show {
            ToShow::Shown(reference, test) => (reference, test),
            ToShow::Pixels(reference, test) => rayon::join(|| Shown::of_pixels(reference), || Shown::of_pixels(test)),
        };
        let pictures = images(&d, &shown_reference, &shown_test, *heatmap_scale, [&names[0], &names[1]]);
        write_diff_outputs(&layout, &report, Some(&pictures))?;
    } else {
        write_diff_outputs(&layout, &report, None)?;
    }
    Ok(Diffed { report, failures, notes })
}

/// The pictures' inputs: both images shown already, or their pixels, to show if a gate
/// fails.
enum ToShow {
    Shown(Shown, Shown),
    Pixels(Pixels8, Pixels8),
}

/// The gates' verdicts on a report: each that failed, in words, and the notes of those that
/// passed.
fn gates(report: &DiffReport, fail_above: &[(Metric, f64)]) -> Result<(Vec<String>, Vec<String>), Error> {
    let (mut failures, mut notes) = (Vec::new(), Vec::new());
    if let Some(result) = &report.fuzzy {
        let measured = format!("maxDifference {}, totalPixels {}", result.max_difference, result.total_pixels);
        match (&result.note, result.passed) {
            (Some(note), false) => failures.push(format!("--fuzzy {}: {note}", result.annotation)),
            (Some(note), true) => notes.push(format!("--fuzzy {}: {measured} passes; {note}", result.annotation)),
            (None, _) => {}
        }
    }
    for (metric, limit) in fail_above {
        let Some(value) = report.metric(*metric) else {
            return Err(Error::Input(format!("--fail-above {metric}: the report has no {metric}")));
        };
        if value > *limit {
            failures.push(format!("{metric} = {value} exceeds {limit}"));
        }
    }
    Ok((failures, notes))
}

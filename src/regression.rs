//! Regression checks: a current suite summary against a committed baseline, metric by
//! metric, under a tolerance policy.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::metric::Metric;
use crate::report::{CaseSummary, SummaryReport, SUMMARY_SCHEMA};

/// How far a metric may move before it counts: worse by more than
/// max(absolute, relative · |baseline|) fails.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Absolute slack, in the metric's units.
    pub absolute: f64,
    /// Slack relative to the baseline value.
    pub relative: f64,
}

impl Tolerance {
    /// The allowed movement around `baseline`.
    pub fn allowance(&self, baseline: f64) -> f64 {
        self.absolute.max(self.relative * baseline.abs())
    }
}

/// The tolerance policy: one tolerance per error metric, `reports/baseline/tolerances.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tolerances {
    /// Per metric: `p99`, `rmse`, `mean`, `max`, `highlight_max`, `flip`
    /// ([`Metric::CHECKED`]).
    pub metrics: BTreeMap<Metric, Tolerance>,
    /// A reftest-style annotation every current case's Gouraud-against-Phong diff must
    /// meet: its largest difference in levels and its differing pixels (`"0-40,0-5000"`).
    pub fuzzy: Option<crate::fuzzy::Fuzzy>,
}

/// A policy file as written: metric names not yet checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TolerancesFile {
    #[serde(default)]
    metrics: BTreeMap<String, Tolerance>,
    #[serde(default)]
    fuzzy: Option<String>,
}

impl Tolerances {
    /// Reads a policy file: the metrics it names replace the defaults, the others keep them.
    pub fn from_json(text: &str, file: &str) -> Result<Tolerances, crate::scene::SceneError> {
        let given: TolerancesFile = serde_json::from_str(text).map_err(|e| crate::scene::SceneError {
            file: file.to_owned(),
            field: format!("line {} column {}", e.line(), e.column()),
            message: e.to_string(),
        })?;
        let mut policy = Tolerances::default();
        if let Some(annotation) = &given.fuzzy {
            policy.fuzzy = Some(annotation.parse().map_err(|message| crate::scene::SceneError {
                file: file.to_owned(),
                field: "fuzzy".into(),
                message,
            })?);
        }
        for (name, tolerance) in given.metrics {
            let metric = Metric::parse_among(&name, &Metric::CHECKED).map_err(|_| crate::scene::SceneError {
                file: file.to_owned(),
                field: format!("metrics.{name}"),
                message: format!("unknown metric; use one of {}", Metric::list(&Metric::CHECKED)),
            })?;
            for (part, v) in [("absolute", tolerance.absolute), ("relative", tolerance.relative)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(crate::scene::SceneError {
                        file: file.to_owned(),
                        field: format!("metrics.{name}.{part}"),
                        message: format!("{v} is negative; a tolerance is 0 or more"),
                    });
                }
            }
            policy.metrics.insert(metric, tolerance);
        }
        Ok(policy)
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        // Absolute slack of a tenth of an 8-bit level and 2 % relative: wide enough for the
        // rounding differences between drivers (lavapipe and llvmpipe compile the same WGSL
        // through different paths), far below any change a shader or metric edit makes.
        let t = |absolute| Tolerance { absolute, relative: 0.02 };
        let mut metrics = BTreeMap::new();
        metrics.insert(Metric::P99, t(0.4 / 255.0));
        metrics.insert(Metric::Rmse, t(0.1 / 255.0));
        metrics.insert(Metric::Mean, t(0.1 / 255.0));
        metrics.insert(Metric::Max, t(2.0 / 255.0));
        metrics.insert(Metric::HighlightMax, t(2.0 / 255.0));
        metrics.insert(Metric::Flip, t(0.002));
        Tolerances { metrics, fuzzy: None }
    }
}

/// What happened to one metric of one case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Within tolerance.
    Same,
    /// Better by more than the tolerance: reported, not a failure.
    Improved,
    /// Worse by more than the tolerance: a failure.
    Worse,
    /// The case is on one side only, or failed, or lacks the metric: a failure.
    Missing,
}

/// One line of a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Case id.
    pub case: String,
    /// Metric name, or `case` / `highlights` / `fuzzy`.
    pub metric: String,
    /// Baseline value (text, so counts and absences read naturally).
    pub baseline: String,
    /// Current value.
    pub current: String,
    /// The allowance used.
    pub tolerance: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// A check's rows and whether it failed.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Every compared metric.
    pub rows: Vec<Row>,
}

impl Check {
    /// Whether any row fails.
    pub fn failed(&self) -> bool {
        self.rows.iter().any(|r| matches!(r.verdict, Verdict::Worse | Verdict::Missing))
    }

    /// The rows that are not `same`, as an aligned table; every row with `all`.
    pub fn table(&self, all: bool) -> String {
        let rows: Vec<&Row> = self.rows.iter().filter(|r| all || r.verdict != Verdict::Same).collect();
        if rows.is_empty() {
            return String::new();
        }
        let header = ["case", "metric", "baseline", "current", "tolerance", "verdict"].map(str::to_owned);
        let cells: Vec<[String; 6]> = std::iter::once(header)
            .chain(rows.iter().map(|r| {
                let verdict = format!("{:?}", r.verdict).to_lowercase();
                [r.case.clone(), r.metric.clone(), r.baseline.clone(), r.current.clone(), r.tolerance.clone(), verdict]
            }))
            .collect();
        let widths: Vec<usize> =
            (0..6).map(|k| cells.iter().map(|c| c[k].chars().count()).max().unwrap_or(0)).collect();
        let mut out = String::new();
        for c in &cells {
            let line: Vec<String> = (0..6).map(|k| format!("{:<w$}", c[k], w = widths[k])).collect();
            out.push_str(line.join("  ").trim_end());
            out.push('\n');
        }
        out
    }
}

/// A summary that cannot be checked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: schema is {found:?} but this shading-study reads {expected:?}; bless a new baseline or use a matching version")]
pub struct SchemaMismatch {
    /// The file.
    pub file: String,
    /// Its schema.
    pub found: String,
    /// The schema this build reads.
    pub expected: String,
}

/// Rejects a summary of another schema version.
pub fn check_schema(summary: &SummaryReport, file: &str) -> Result<(), SchemaMismatch> {
    if summary.schema == SUMMARY_SCHEMA {
        Ok(())
    } else {
        Err(SchemaMismatch {
            file: file.to_owned(),
            found: summary.schema.clone(),
            expected: SUMMARY_SCHEMA.to_owned(),
        })
    }
}

fn metric(case: &CaseSummary, metric: Metric) -> Option<f64> {
    let r = case.result()?;
    match metric {
        Metric::P99 => Some(r.p99),
        Metric::Rmse => Some(r.rmse),
        Metric::Mean => Some(r.mean),
        Metric::Max => Some(r.max),
        Metric::HighlightMax => Some(r.highlight_max),
        Metric::Flip => r.flip,
        _ => None,
    }
}

fn show(value: Option<f64>) -> String {
    value.map_or("—".to_owned(), |v| format!("{v:.6}"))
}

/// A verdict and its allowance for a metric that is worse when larger.
fn compare(old: f64, new: f64, tolerance: &Tolerance) -> (Verdict, String) {
    let allowance = tolerance.allowance(old);
    let verdict = if new > old + allowance {
        Verdict::Worse
    } else if new < old - allowance {
        Verdict::Improved
    } else {
        Verdict::Same
    };
    (verdict, format!("±{allowance:.6}"))
}

/// The rows of a suite's own models (users' shaders) in one case: their p99, max and
/// highlight error against the case's reference, and a model gone missing.
fn model_rows(b: &CaseSummary, c: &CaseSummary, tolerances: &Tolerances) -> Vec<Row> {
    let (Some(old), Some(new)) = (b.result(), c.result()) else { return Vec::new() };
    let mut rows = Vec::new();
    for model in &old.against_reference.models {
        let row = |metric: String, baseline: String, current: String, tolerance: String, verdict| Row {
            case: b.id.clone(),
            metric,
            baseline,
            current,
            tolerance,
            verdict,
        };
        let Some(now) = new.against_reference.models.iter().find(|m| m.name == model.name) else {
            rows.push(row(
                format!("model {}", model.name),
                "present".into(),
                "absent".into(),
                String::new(),
                Verdict::Missing,
            ));
            continue;
        };
        let values = |m: &crate::report::Measured| {
            [(Metric::P99, m.p99), (Metric::Max, m.max), (Metric::HighlightMax, m.highlight_max)]
        };
        for ((metric, was), (_, is)) in values(&model.measured).into_iter().zip(values(&now.measured)) {
            let Some(tolerance) = tolerances.metrics.get(&metric) else { continue };
            let (verdict, allowance) = compare(was, is, tolerance);
            rows.push(row(format!("{}: {metric}", model.name), show(Some(was)), show(Some(is)), allowance, verdict));
        }
    }
    rows
}

/// The reftest annotation's row for a case, where the tolerances carry one.
fn fuzzy_row(b: &CaseSummary, c: &CaseSummary, tolerances: &Tolerances) -> Option<Row> {
    let (fuzzy, r) = (tolerances.fuzzy.as_ref()?, c.result()?);
    let result = fuzzy.judge((r.max * 255.0).round() as u64, r.differing_pixels);
    Some(Row {
        case: b.id.clone(),
        metric: "fuzzy".to_owned(),
        baseline: "—".to_owned(),
        current: format!("{},{}", result.max_difference, result.total_pixels),
        tolerance: match &result.note {
            Some(note) if result.passed => format!("{} ({note})", result.annotation),
            _ => result.annotation.clone(),
        },
        // Below a lower bound: better than annotated, and the note says how to tighten.
        verdict: match (result.passed, &result.note) {
            (false, _) => Verdict::Worse,
            (true, Some(_)) => Verdict::Improved,
            (true, None) => Verdict::Same,
        },
    })
}

/// The highlight verdicts' row for a case: worse when one more is missed or one fewer
/// captured.
fn highlights_row(b: &CaseSummary, c: &CaseSummary) -> Option<Row> {
    let (old, new) = (&b.result()?.highlights, &c.result()?.highlights);
    let verdict = if new.missed > old.missed || new.captured < old.captured {
        Verdict::Worse
    } else if new.missed < old.missed || new.captured > old.captured {
        Verdict::Improved
    } else {
        Verdict::Same
    };
    let show = |t: &crate::diff::Totals| {
        format!("{}m {}a {}d {}c {}s", t.missed, t.attenuated, t.distorted, t.captured, t.spurious)
    };
    Some(Row {
        case: b.id.clone(),
        metric: "highlights".to_owned(),
        baseline: show(old),
        current: show(new),
        tolerance: "exact".to_owned(),
        verdict,
    })
}

/// Compares every case and metric of `current` with `baseline`.
///
/// ```
/// use shading_study::{check, SummaryReport, Tolerances};
///
/// let text = std::fs::read_to_string("reports/baseline/summary.json")?;
/// let baseline: SummaryReport = serde_json::from_str(&text)?;
/// // In a test of your own, `current` is the summary of a fresh run.
/// let gate = check(&baseline, &baseline, &Tolerances::default());
/// assert!(!gate.failed(), "{}", gate.table(false));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check(baseline: &SummaryReport, current: &SummaryReport, tolerances: &Tolerances) -> Check {
    let mut rows = Vec::new();
    let missing = |case: &str, baseline: &str, current: &str| Row {
        case: case.to_owned(),
        metric: "case".to_owned(),
        baseline: baseline.to_owned(),
        current: current.to_owned(),
        tolerance: String::new(),
        verdict: Verdict::Missing,
    };
    for b in &baseline.cases {
        let Some(c) = current.cases.iter().find(|c| c.id == b.id) else {
            rows.push(missing(&b.id, b.outcome.status(), "absent"));
            continue;
        };
        if !b.ran() || !c.ran() {
            rows.push(missing(&b.id, b.outcome.status(), c.outcome.status()));
            continue;
        }
        // In the policy file's (alphabetical) order, as the table has always listed them.
        let policy = Metric::CHECKED.iter().filter_map(|m| tolerances.metrics.get(m).map(|t| (*m, t)));
        for (name, tolerance) in policy {
            let (old, new) = (metric(b, name), metric(c, name));
            let (verdict, allowance) = match (old, new) {
                (Some(old), Some(new)) => compare(old, new, tolerance),
                (None, None) => continue,
                _ => (Verdict::Missing, String::new()),
            };
            rows.push(Row {
                case: b.id.clone(),
                metric: name.to_string(),
                baseline: show(old),
                current: show(new),
                tolerance: allowance,
                verdict,
            });
        }
        rows.extend(fuzzy_row(b, c, tolerances));
        rows.extend(model_rows(b, c, tolerances));
        rows.extend(highlights_row(b, c));
    }
    for c in &current.cases {
        if !baseline.cases.iter().any(|b| b.id == c.id) {
            rows.push(missing(&c.id, "absent", c.outcome.status()));
        }
    }
    Check { rows }
}

//! The budget a configuration is judged under and what it measures against it.

use serde::{Deserialize, Serialize};

use crate::diff::{Diff, Totals};
use crate::metric::Metric;

/// The error a configuration may have against its reference to count as good enough.
/// Every criterion must hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Budget {
    /// Largest accepted p99 of the max-channel colour error over the compared pixels
    /// (default 2/255).
    pub p99: f64,
    /// Largest accepted max-channel error at any pixel of any reference highlight region
    /// (default 8/255): p99 over the whole object cannot see a highlight that covers under
    /// 1 % of it.
    pub highlight_max: f64,
    /// Largest accepted number of missed highlights (default 0).
    pub missed: u32,
    /// Largest accepted number of attenuated highlights (default 0).
    pub attenuated: u32,
    /// Largest accepted number of distorted highlights (default 0).
    pub distorted: u32,
    /// Largest accepted number of spurious highlights (default 0).
    pub spurious: u32,
    /// Largest accepted fraction of the reference's covered pixels that only one of the
    /// two frames covers (default 0.005): a coarser mesh's silhouette.
    pub coverage_mismatch: f64,
    /// Largest accepted mean FLIP (off by default): the perceptual criterion wgpu's own
    /// image tests use.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flip_mean: Option<f64>,
    /// Largest accepted 99th percentile of FLIP (off by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flip_p99: Option<f64>,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            p99: 2.0 / 255.0,
            highlight_max: 8.0 / 255.0,
            missed: 0,
            attenuated: 0,
            distorted: 0,
            spurious: 0,
            coverage_mismatch: 0.005,
            flip_mean: None,
            flip_p99: None,
        }
    }
}

/// A configuration's error against its reference: what the budget reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    /// p99 of the max-channel colour error over the pixels both cover.
    pub p99: f64,
    /// Its maximum.
    pub max: f64,
    /// Largest max-channel error inside any reference highlight region or lit pool.
    pub highlight_max: f64,
    /// Pixels only one of the two covers, as a fraction of the reference's covered pixels.
    pub coverage_mismatch: f64,
    /// Verdicts against the reference's highlights and lit pools.
    pub highlights: Totals,
    /// Mean FLIP, where the diff computed FLIP.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flip_mean: Option<f64>,
    /// The 99th percentile of FLIP over the compared pixels, where the diff computed FLIP.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flip_p99: Option<f64>,
}

impl Budget {
    /// The first limit out of its range, and why: errors and fractions lie in 0..1 (the
    /// counts cannot be negative by their type).
    pub fn out_of_range(&self) -> Option<(Metric, String)> {
        [
            (Metric::P99, self.p99),
            (Metric::HighlightMax, self.highlight_max),
            (Metric::CoverageMismatch, self.coverage_mismatch),
            (Metric::FlipMean, self.flip_mean.unwrap_or(0.0)),
            (Metric::FlipP99, self.flip_p99.unwrap_or(0.0)),
        ]
        .into_iter()
        .find_map(|(criterion, v)| limit_out_of_range(v).map(|why| (criterion, why)))
    }

    /// The limit of one of the budget's criteria ([`Metric::BUDGET`]); `None` for a metric
    /// the budget does not bound.
    pub fn limit(&self, criterion: Metric) -> Option<f64> {
        Some(match criterion {
            Metric::P99 => self.p99,
            Metric::HighlightMax => self.highlight_max,
            Metric::Missed => f64::from(self.missed),
            Metric::Attenuated => f64::from(self.attenuated),
            Metric::Distorted => f64::from(self.distorted),
            Metric::Spurious => f64::from(self.spurious),
            Metric::CoverageMismatch => self.coverage_mismatch,
            Metric::FlipMean => self.flip_mean?,
            Metric::FlipP99 => self.flip_p99?,
            _ => return None,
        })
    }

    /// Whether a criterion reads FLIP, so the diffs it judges must compute it.
    pub fn needs_flip(&self) -> bool {
        self.flip_mean.is_some() || self.flip_p99.is_some()
    }
}

impl Measured {
    /// The value one of the budget's criteria reads; `None` for a metric it does not hold.
    pub fn value(&self, criterion: Metric) -> Option<f64> {
        let t = &self.highlights;
        Some(match criterion {
            Metric::P99 => self.p99,
            Metric::HighlightMax => self.highlight_max,
            Metric::Missed => f64::from(t.missed),
            Metric::Attenuated => f64::from(t.attenuated),
            Metric::Distorted => f64::from(t.distorted),
            Metric::Spurious => f64::from(t.spurious),
            Metric::CoverageMismatch => self.coverage_mismatch,
            Metric::FlipMean => self.flip_mean?,
            Metric::FlipP99 => self.flip_p99?,
            _ => return None,
        })
    }

    /// A configuration measured against itself.
    pub fn exact() -> Measured {
        Measured {
            p99: 0.0,
            max: 0.0,
            highlight_max: 0.0,
            coverage_mismatch: 0.0,
            highlights: Totals::default(),
            flip_mean: None,
            flip_p99: None,
        }
    }

    /// The numbers of a diff against the reference (`test` being the configuration).
    pub fn of(diff: &Diff) -> Measured {
        let pools = diff.light_pools.as_ref().map(|h| &h.highlights);
        let (highlight_max, highlights) =
            diff.highlights.as_ref().map(|h| h.highlights.with_pools(pools)).unwrap_or_default();
        Measured {
            p99: diff.max_channel.p99,
            max: diff.max_channel.max,
            highlight_max,
            coverage_mismatch: diff.coverage.mismatch_fraction(),
            highlights,
            flip_mean: diff.flip.as_ref().map(|f| f.mean),
            flip_p99: diff.flip.as_ref().map(|f| crate::diff::flip_percentile(f, &diff.error.mask, 0.99)),
        }
    }
}

/// A criterion of the budget that a configuration breaks, and by how much.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Failure {
    /// The [`Budget`] field: `p99`, `highlight_max`, `missed`, `attenuated`, `distorted`,
    /// `spurious` or `coverage_mismatch` (one of [`Metric::BUDGET`]).
    pub criterion: Metric,
    /// The configuration's value.
    pub value: f64,
    /// The budget's limit.
    pub limit: f64,
    /// `value − limit`: by how much it fails.
    pub excess: f64,
}

/// Why `v` cannot be an error or fraction limit (0..1), if it cannot.
pub fn limit_out_of_range(v: f64) -> Option<String> {
    if !v.is_finite() {
        Some(format!("{v} is not a number; give a limit in 0..1"))
    } else if v < 0.0 {
        Some(format!("{v} is negative; give a limit in 0..1 (0 allows no error)"))
    } else if v > 1.0 {
        Some(format!("{v} is above 1; errors and fractions are at most 1, give a limit in 0..1"))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_criterion_reads_its_own_limit_and_flip_is_needed_only_where_a_limit_names_it() {
        let budget = Budget {
            p99: 0.5,
            highlight_max: 0.25,
            missed: 1,
            attenuated: 2,
            distorted: 3,
            spurious: 4,
            coverage_mismatch: 0.125,
            flip_mean: Some(0.75),
            flip_p99: Some(0.875),
        };
        let limits = [
            (Metric::P99, 0.5),
            (Metric::HighlightMax, 0.25),
            (Metric::Missed, 1.0),
            (Metric::Attenuated, 2.0),
            (Metric::Distorted, 3.0),
            (Metric::Spurious, 4.0),
            (Metric::CoverageMismatch, 0.125),
            (Metric::FlipMean, 0.75),
            (Metric::FlipP99, 0.875),
        ];
        for (metric, limit) in limits {
            assert_eq!(budget.limit(metric), Some(limit), "{metric}");
        }
        // A measurement of the same numbers reads each back under the same criterion.
        let highlights = crate::diff::Totals { missed: 1, attenuated: 2, distorted: 3, captured: 9, spurious: 4 };
        let measured = Measured {
            p99: 0.5,
            max: 0.625,
            highlight_max: 0.25,
            coverage_mismatch: 0.125,
            highlights,
            flip_mean: Some(0.75),
            flip_p99: Some(0.875),
        };
        for (metric, value) in limits {
            assert_eq!(measured.value(metric), Some(value), "{metric}");
        }
        assert_eq!(Measured::exact().value(Metric::FlipP99), None);
        assert_eq!(Budget::default().limit(Metric::FlipMean), None);
        assert_eq!(Budget::default().limit(Metric::FlipP99), None);
        assert!(!Budget::default().needs_flip());
        assert!(Budget { flip_mean: Some(0.1), ..Budget::default() }.needs_flip());
        assert!(Budget { flip_p99: Some(0.1), ..Budget::default() }.needs_flip());
    }
}

//! The names of the numbers the study judges by: one vocabulary for the reports, the
//! regression check, `diff`'s gates and the budget's criteria.

use std::fmt;
use std::str::FromStr;

crate::names::spelled! {
    /// A metric of a diff, by the name the JSON, the command line and the budget use.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
    pub enum Metric {
        /// Mean of the max-channel colour error.
        Mean = "mean",
        /// Its root mean square.
        Rmse = "rmse",
        /// Its maximum.
        Max = "max",
        /// Its median.
        P50 = "p50",
        /// Its 90th percentile.
        P90 = "p90",
        /// Its 99th percentile.
        P99 = "p99",
        /// Its 99.9th percentile.
        P999 = "p999",
        /// Mean FLIP.
        Flip = "flip",
        /// Largest max-channel error inside any reference highlight.
        HighlightMax = "highlight_max",
        /// Reference highlights the test missed.
        Missed = "missed",
        /// Reference highlights the test attenuated.
        Attenuated = "attenuated",
        /// Reference highlights whose peak the test reproduced but not their extent.
        Distorted = "distorted",
        /// Test highlights the reference lacks.
        Spurious = "spurious",
        /// Pixels only one of two frames covers, over the reference's covered pixels.
        CoverageMismatch = "coverage_mismatch",
        /// Mean FLIP, as a budget criterion (off unless the budget sets it).
        FlipMean = "flip_mean",
        /// The 99th percentile of FLIP, as a budget criterion (off unless the budget sets it).
        FlipP99 = "flip_p99",
    }
}

impl Metric {
    /// Every metric, in declaration order.
    pub const ALL: [Metric; 16] = [
        Metric::Mean,
        Metric::Rmse,
        Metric::Max,
        Metric::P50,
        Metric::P90,
        Metric::P99,
        Metric::P999,
        Metric::Flip,
        Metric::HighlightMax,
        Metric::Missed,
        Metric::Attenuated,
        Metric::Distorted,
        Metric::Spurious,
        Metric::CoverageMismatch,
        Metric::FlipMean,
        Metric::FlipP99,
    ];

    /// What a diff report holds a value of (see `DiffReport::metric`): all but coverage
    /// mismatch, which is judged between two renders, not within one diff.
    pub const REPORTED: [Metric; 13] = Metric::first();

    /// What `diff --fail-above` gates two images on: the colour statistics and FLIP (plain
    /// images have no highlights).
    pub const GATES: [Metric; 8] = Metric::first();

    /// The first `N` of [`Metric::ALL`].
    const fn first<const N: usize>() -> [Metric; N] {
        let mut out = [Metric::Mean; N];
        let mut i = 0;
        while i < N {
            out[i] = Metric::ALL[i];
            i += 1;
        }
        out
    }

    /// What the regression check compares, all lower-is-better, in a tolerance file's
    /// order (alphabetical).
    pub const CHECKED: [Metric; 6] =
        [Metric::Flip, Metric::HighlightMax, Metric::Max, Metric::Mean, Metric::P99, Metric::Rmse];

    /// The budget's criteria, in its field order.
    pub const BUDGET: [Metric; 9] = [
        Metric::P99,
        Metric::HighlightMax,
        Metric::Missed,
        Metric::Attenuated,
        Metric::Distorted,
        Metric::Spurious,
        Metric::CoverageMismatch,
        Metric::FlipMean,
        Metric::FlipP99,
    ];

    /// The names of `metrics`, comma-separated, for error messages.
    pub fn list(metrics: &[Metric]) -> String {
        metrics.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ")
    }

    /// `name` if it is one of `allowed`; else a message listing them.
    pub fn parse_among(name: &str, allowed: &[Metric]) -> Result<Metric, String> {
        allowed
            .iter()
            .copied()
            .find(|m| m.name() == name)
            .ok_or_else(|| format!("unknown metric `{name}`; use one of {}", Metric::list(allowed)))
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Metric {
    type Err = String;

    fn from_str(name: &str) -> Result<Metric, String> {
        Metric::parse_among(name, &Metric::ALL)
    }
}

#[cfg(test)]
mod tests {
    use super::Metric;

    #[test]
    fn names_round_trip_through_text_and_json() {
        for m in Metric::ALL {
            assert_eq!(m.name().parse::<Metric>(), Ok(m));
            assert_eq!(serde_json::to_string(&m).unwrap(), format!("\"{}\"", m.name()));
        }
        assert!("p98".parse::<Metric>().unwrap_err().contains("use one of mean, rmse"));
        assert_eq!(Metric::list(&Metric::GATES), "mean, rmse, max, p50, p90, p99, p999, flip");
        assert!(!Metric::REPORTED.contains(&Metric::CoverageMismatch) && Metric::REPORTED.contains(&Metric::Spurious));
    }
}

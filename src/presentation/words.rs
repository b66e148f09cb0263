//! The words that describe numbers: failures, budgets, costs and ratios, as every
//! statement, table and caption writes them.

use crate::gpu::Statistic;
use crate::metric::Metric;
use crate::report::{Budget, Failure, Margin, SummaryReport};
use crate::shading::ShadingModel;
use crate::study::parameter_name;
pub use crate::study::value_text as show;

/// A failure in words: errors in 8-bit levels, coverage in percent.
pub fn describe(failure: &Failure) -> String {
    against_limit(failure.criterion, failure.value, failure.limit, ">")
}

/// A criterion that holds, with its limit: "highlight error 6.1/255 ≤ 8/255".
pub fn margin_text(margin: &Margin) -> String {
    against_limit(margin.criterion, margin.value, margin.limit, "≤")
}

/// "p99 3.0/255 > 2/255", "coverage mismatch 0.100 % ≤ 0.5 %": a value, `relation`, and
/// its limit, in the criterion's unit.
fn against_limit(criterion: Metric, value: f64, limit: f64, relation: &str) -> String {
    match criterion {
        Metric::P99 | Metric::HighlightMax => {
            let name = if criterion == Metric::P99 { "p99" } else { "highlight error" };
            format!("{name} {:.1}/255 {relation} {}/255", value * 255.0, trim(limit * 255.0, 2))
        }
        Metric::CoverageMismatch => {
            format!("coverage mismatch {:.3} % {relation} {} %", value * 100.0, trim(limit * 100.0, 3))
        }
        _ => format!("{value} {criterion} {relation} {limit}"),
    }
}

/// A failure in a few characters, for a thumbnail's caption: errors in 8-bit levels.
pub fn short(failure: &Failure) -> String {
    let levels = |v: f64| {
        let text = format!("{:.1}", v * 255.0);
        text.trim_end_matches(".0").to_owned()
    };
    match failure.criterion {
        Metric::P99 => format!("p99 {}>{}", levels(failure.value), levels(failure.limit)),
        Metric::HighlightMax => format!("peak err {}>{}", levels(failure.value), levels(failure.limit)),
        Metric::CoverageMismatch => format!("cover {:.3}%>{}%", failure.value * 100.0, failure.limit * 100.0),
        other => format!("{} {other}", failure.value),
    }
}

/// Failures joined by commas.
pub fn describe_all<'a>(failures: impl IntoIterator<Item = &'a Failure>) -> String {
    failures.into_iter().map(describe).collect::<Vec<_>>().join(", ")
}

/// `n` and `noun`, plural unless n is 1: "1 round", "3 rounds", "2 searches".
pub fn count(n: usize, noun: &str) -> String {
    match (n, noun.ends_with(['s', 'h', 'x'])) {
        (1, _) => format!("1 {noun}"),
        (_, true) => format!("{n} {noun}es"),
        _ => format!("{n} {noun}s"),
    }
}

/// A number with at most `digits` decimals and no trailing zeros.
pub fn trim(value: f64, digits: usize) -> String {
    let text = format!("{value:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// A ratio as a statement writes it: whole above 10, two decimals down to 0.1, two
/// significant digits below (so a saving of 300× reads 0.0033, not 0.00).
pub fn ratio_text(r: f64) -> String {
    if r >= 10.0 {
        format!("{r:.0}")
    } else if r >= 0.1 || r <= 0.0 || !r.is_finite() {
        format!("{r:.2}")
    } else {
        let digits = (1.0 - r.log10().floor()) as usize;
        format!("{r:.digits$}")
    }
}

/// A GPU time with its noise, ranked by `statistic`: "3.20 ± 0.40 ms" (the median and
/// half its interval), or "1.10 ms (+0.30)" (the minimum and how far above it its
/// interval reaches): the interval the ranking compared, as the study recorded it.
pub fn time_text(value_ms: f64, [low, high]: [f64; 2], statistic: Statistic) -> String {
    match statistic {
        Statistic::Median => format!("{value_ms:.2} ± {:.2} ms", 0.5 * (high - low)),
        Statistic::Minimum => format!("{value_ms:.2} ms (+{:.2})", high - low),
    }
}

/// A cost against another's: "0.41× GPU time, 0.08× evaluations", or the evaluations
/// alone where there are no GPU times to compare.
pub fn cost_ratios(times_ms: Option<(f64, f64)>, evaluations: f64) -> String {
    match times_ms {
        Some((a, b)) if b > 0.0 => format!("{}× GPU time, {}× evaluations", ratio_text(a / b), ratio_text(evaluations)),
        _ => format!("{}× evaluations", ratio_text(evaluations)),
    }
}

/// The name of `sweep`'s series parameter ("shininess"), if it has a series.
pub fn series_name<'a>(summary: &'a SummaryReport, sweep: &str) -> Option<&'a str> {
    summary.cases.iter().find(|c| c.sweep == sweep).and_then(|c| c.series_parameter.as_deref()).map(parameter_name)
}

/// A model's name in prose.
pub fn model_name(model: ShadingModel) -> &'static str {
    match model {
        ShadingModel::Gouraud => "Gouraud",
        ShadingModel::Phong => "Phong",
    }
}

/// The budget in words: "p99 ≤ 2/255, highlight error ≤ 8/255, …".
pub fn budget_text(b: &Budget) -> String {
    let levels = |v: f64| {
        let l = v * 255.0;
        if (l - l.round()).abs() < 1e-6 {
            format!("{}/255", l.round())
        } else {
            format!("{v:.4}")
        }
    };
    format!(
        "p99 ≤ {} over the compared pixels, error ≤ {} at every pixel of every reference highlight, at most {} \
         missed, {} attenuated, {} distorted and {} spurious highlights, and coverage mismatch ≤ {} %",
        levels(b.p99),
        levels(b.highlight_max),
        b.missed,
        b.attenuated,
        b.distorted,
        b.spurious,
        b.coverage_mismatch * 100.0
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn small_ratios_keep_two_significant_digits() {
        assert_eq!(super::ratio_text(184.4), "184");
        assert_eq!(super::ratio_text(1.714), "1.71");
        assert_eq!(super::ratio_text(0.24), "0.24");
        assert_eq!(super::ratio_text(0.0598), "0.060");
        assert_eq!(super::ratio_text(0.0055), "0.0055");
        assert_eq!(super::ratio_text(0.0), "0.00");
    }

    #[test]
    fn counts_are_plural_unless_one() {
        assert_eq!(super::count(1, "round"), "1 round");
        assert_eq!(super::count(0, "round"), "0 rounds");
        assert_eq!(super::count(3, "search"), "3 searches");
    }
}

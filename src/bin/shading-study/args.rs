//! Command-line values checked as clap parses them: each returns
//! the value or a message about the value, naming what would be accepted. The flags that
//! take numbers accept a leading `-` so that a negative number reaches these checks
//! instead of being read as an unknown flag.

use shading_study::report::limit_out_of_range;
use shading_study::{Metric, ShadingModel};

fn number(text: &str) -> Result<f64, String> {
    text.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("`{text}` is not a number"))
}

/// A finite number above zero (a colour scale, a threshold).
pub fn parse_positive(text: &str) -> Result<f64, String> {
    match number(text)? {
        v if v > 0.0 => Ok(v),
        v if v < 0.0 => Err(format!("{v} is negative; give a number above 0")),
        _ => Err("0 is not above 0; give a number above 0".to_owned()),
    }
}

/// An error or fraction limit: 0..1.
pub fn parse_limit_value(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    limit_out_of_range(v).map_or(Ok(v), Err)
}

/// A count in `lo..=hi`.
pub fn parse_count_in(text: &str, lo: u32, hi: u32) -> Result<u32, String> {
    let v = number(text)?;
    if v.fract() != 0.0 {
        Err(format!("{v} is not a whole number; give one in {lo}..={hi}"))
    } else if v < 0.0 {
        Err(format!("{v} is negative; give a whole number in {lo}..={hi}"))
    } else if v < f64::from(lo) || v > f64::from(hi) {
        Err(format!("{v} is out of range; give a whole number in {lo}..={hi}"))
    } else {
        Ok(v as u32)
    }
}

/// A count of highlights the budget allows: 0 or more.
pub fn parse_count(text: &str) -> Result<u32, String> {
    parse_count_in(text, 0, u32::MAX)
}

/// A gate of `diff --fail-above`: `METRIC=VALUE`, the metric one of [`Metric::GATES`], the
/// value at least 0.
pub fn parse_limit(text: &str) -> Result<(Metric, f64), String> {
    let (name, value) = text.split_once('=').ok_or_else(|| format!("`{text}` is not METRIC=VALUE, e.g. p99=0.0078"))?;
    let metric = Metric::parse_among(name, &Metric::GATES)?;
    match number(value)? {
        v if v < 0.0 => Err(format!("{name}={v}: {v} is negative; a limit is 0 or more")),
        v => Ok((metric, v)),
    }
}

/// The names `render --model` takes.
pub const MODEL_CHOICES: [&str; 3] = ["gouraud", "phong", "both"];

/// The models a `render --model` name stands for (one of [`MODEL_CHOICES`]).
pub fn models_named(name: &str) -> &'static [ShadingModel] {
    match name {
        "gouraud" => &[ShadingModel::Gouraud],
        "phong" => &[ShadingModel::Phong],
        _ => &ShadingModel::ALL,
    }
}

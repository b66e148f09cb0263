//! Command-line values the binary's parser hands to the library to check: each returns
//! the value or a message saying what is wrong with the text.

use crate::metric::Metric;
use crate::shading::ShadingModel;

/// A finite number above zero.
pub fn parse_positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{text}` is not a positive number")),
    }
}

/// A gate of `diff --fail-above`: `METRIC=VALUE`, the metric one of [`Metric::GATES`].
pub fn parse_limit(text: &str) -> Result<(Metric, f64), String> {
    let (name, value) = text.split_once('=').ok_or_else(|| format!("`{text}` is not METRIC=VALUE, e.g. p99=0.0078"))?;
    let metric = Metric::parse_among(name, &Metric::GATES)?;
    let value: f64 =
        value.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| format!("`{value}` is not a number"))?;
    Ok((metric, value))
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

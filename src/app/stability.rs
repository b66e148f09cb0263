//! `stability`: the lighting function probed at the extremes, written and tabulated.

use std::path::Path;

use crate::app::Outcome;
use crate::error::Error;
use crate::gpu::{Context, Probe};
use crate::io::{create_dir, write_atomic};
use crate::report::to_json;
use crate::stability::stability;

/// Probes, writes the report to `out`, prints the table: exit 1 when a case exceeds its
/// tolerance or gives a non-finite value.
pub fn stability_command(out: &Path) -> Result<Outcome, Error> {
    let ctx = Context::new()?;
    let report = stability(&Probe::new(&ctx)?, &ctx.report)?;
    if let Some(folder) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir(folder)?;
    }
    write_atomic(out, to_json(&report).as_bytes())?;
    println!(
        "{:<24} {:>11} {:>11} {:>11} {:>11} {:>11}  verdict",
        "case", "colour", "diffuse", "specular", "n·l", "tolerance"
    );
    for c in &report.cases {
        let verdict = match (c.passed, c.finite) {
            (true, _) => "ok",
            (false, true) => "over tolerance",
            (false, false) => "NOT FINITE",
        };
        println!(
            "{:<24} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e}  {verdict}",
            c.name, c.color_error, c.diffuse_error, c.specular_error, c.n_dot_l_error, c.tolerance
        );
    }
    Ok(Outcome::from_ok(report.cases.iter().all(|c| c.passed)))
}

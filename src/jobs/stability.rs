//! `stability`: the lighting function probed at the extremes, written and tabulated.

use std::path::Path;

use crate::error::Error;
use crate::gpu::{Context, Probe};
use crate::io::{create_dir, write_atomic};
use crate::report::{to_json, StabilityReport};
use crate::stability::stability;

/// Probes the lighting at the extremes and writes the report to `out`. A case that exceeds
/// its tolerance or gives a non-finite value is not `passed`.
pub fn probe_stability(out: &Path) -> Result<StabilityReport, Error> {
    let ctx = Context::new()?;
    let report = stability(&Probe::new(&ctx)?, &ctx.report)?;
    if let Some(folder) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir(folder)?;
    }
    write_atomic(out, to_json(&report).as_bytes())?;
    Ok(report)
}

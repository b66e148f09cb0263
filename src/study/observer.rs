//! What a running study tells whoever started it: one observer for a suite's cases and a
//! refinement's meshes, so the caller decides what to keep, show or write.

use crate::diff::Diff;
use crate::error::Error;
use crate::frame::Frame;
use crate::pictured::Shown;
use crate::report::{BoundReport, Certificate, DiffReport, FinalistRound, MeshSize, Stages, ViewJudged, ViewSearch};

/// A case that ran, before its frames and diff are dropped.
pub struct CaseArtifacts<'a> {
    /// Case id.
    pub id: &'a str,
    /// The Gouraud frame, as shown.
    pub gouraud: &'a Shown,
    /// The Phong frame, as shown.
    pub phong: &'a Shown,
    /// The float frames (Gouraud, Phong) where the case kept them whole: judged against
    /// another case's reference, another's reference itself, or of several objects. A
    /// case diffed band by band as it was drawn has none.
    pub frames: Option<(&'a Frame, &'a Frame)>,
    /// Gouraud against Phong on the same mesh.
    pub diff: &'a Diff,
    /// Its report.
    pub report: &'a DiffReport,
    /// A scene of several objects: their names and each pixel's object + 1.
    pub objects: Option<(&'a [String], &'a [u32])>,
}

/// Which mesh of a refinement was judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JudgedStep {
    /// Round k of the adaptive loop (0: the mesh as given).
    Round(u32),
    /// Uniform subdivision by this many levels, for comparison.
    Uniform(u32),
}

/// A mesh a refinement judged.
pub struct MeshJudgement<'a> {
    /// Which one.
    pub step: JudgedStep,
    /// Its size.
    pub mesh: MeshSize,
    /// Gouraud on it in each view, judged.
    pub views: &'a [ViewJudged],
}

/// Hears a study as it runs. Every method has a default that does nothing.
pub trait Observer: Sync {
    /// A case ran: keep what should outlive the run (files, pictures) and fill
    /// `stages.images_ms` and `stages.write_ms` with the time it took. An error fails the
    /// case.
    fn case_ran(&self, _case: &CaseArtifacts, _stages: &mut Stages) -> Result<(), Error> {
        Ok(())
    }

    /// A case is done: it ran, or failed with `error`.
    fn case_done(&self, _id: &str, _error: Option<&str>) {}

    /// A refinement judged a mesh.
    fn mesh_judged(&self, _judgement: &MeshJudgement) {}

    /// A refinement over a range searched it for its worst view.
    fn view_searched(&self, _search: &ViewSearch) {}

    /// A round of the bound over a range: `vertices` judged, `over` leaves over its target
    /// (to be split), the largest error `worst` (0..1).
    fn bound_round(&self, _round: u32, _vertices: usize, _over: usize, _worst: f64) {}

    /// A refinement over a range split its mesh to the bound over a sample of the range.
    fn range_bounded(&self, _bound: &BoundReport) {}

    /// A refinement over a range judged views drawn at random from it.
    fn range_certified(&self, _certificate: &Certificate) {}

    /// A question's finalists are about to be measured again (`round` not measured yet).
    fn finalists(&self, _round: &FinalistRound) {}
}

/// An observer that keeps nothing and says nothing.
pub struct Silent;

impl Observer for Silent {}

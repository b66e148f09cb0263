//! One case of a suite: drawn both ways and measured, then diffed against Phong on its own
//! mesh and against its sweep's reference.

use std::sync::Arc;
use std::time::Instant;

use crate::diff::{diff, reduce_to_height, Compared, DiffOptions, ErrorMap, TermWeights};
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::{Context, PassCost, PreparedScene, Renderer};
use crate::pictured::{diff_and_show, Shown, ShownDiff};
use crate::report::{
    AgainstReference, CaseMetrics, CaseOutcome, CaseSummary, CaseTimings, DiffReport, EvaluationSource, Evaluations,
    Measured, Stages,
};
use crate::shading::{LightingParams, ShadingModel};
use crate::study::observer::{CaseArtifacts, Observer};
use crate::study::options::StudyOptions;
use crate::study::suite::CaseSpec;

/// Tallest filmstrip thumbnail.
const THUMBNAIL_SIDE: u32 = 128;

/// Both models' error against the case's reference, reduced to thumbnail size (each block
/// keeping its largest error): what a sweep's filmstrip shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Thumbnails {
    /// Gouraud against the reference.
    pub gouraud: ErrorMap,
    /// Phong against the reference (no error where the case is its own reference).
    pub phong: ErrorMap,
}

/// A reference case's Phong frame and, for a scene of several objects, its object ids.
#[derive(Clone)]
pub(crate) struct ReferenceFrame {
    pub frame: Arc<Frame>,
    pub objects: Option<Arc<Vec<u32>>>,
}

/// A finished case: its summary, timings and the filmstrip's thumbnails.
pub(crate) type Finished = (CaseSummary, CaseTimings, Option<Thumbnails>);

pub(crate) fn millis(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// A case's frames as its diffs need them.
enum Drawn {
    /// Both frames whole: the case is another's reference, is judged against another's,
    /// or has several objects, whose diffs need the frames again.
    Whole { gouraud: Frame, phong: Arc<Frame> },
    /// Diffed against Phong band by band as it was drawn, keeping the per-pixel values the
    /// diff needs and each frame as shown, never a whole float frame.
    Banded { diff: Box<ShownDiff>, diff_ms: f64 },
    /// A banded case whose diff is finished: nothing is left of its frames.
    Finished,
}

/// A case drawn (and, once `costs` is filled, measured), waiting for its diffs.
pub(crate) struct Rendered {
    drawn: Drawn,
    /// Gouraud's and Phong's pass costs; empty until measured.
    pub(crate) costs: Vec<PassCost>,
    weights: TermWeights,
    vertices: u32,
    triangles: u32,
    degenerate: u32,
    edge_angle_deg: f64,
    specialization: crate::shading::Specialization,
    /// A scene of several objects: their names and each pixel's object + 1.
    pub(crate) objects: Option<(Vec<String>, Arc<Vec<u32>>)>,
    /// Each object's import notes.
    notes: Vec<Vec<String>>,
}

impl Drawn {
    /// The time the band-by-band diff took while the case was drawn.
    fn band_diff_ms(&self) -> f64 {
        match self {
            Drawn::Banded { diff_ms, .. } => *diff_ms,
            Drawn::Whole { .. } | Drawn::Finished => 0.0,
        }
    }
}

impl Rendered {
    /// The Phong frame, where the case kept its frames.
    pub(crate) fn phong(&self) -> Option<&Arc<Frame>> {
        match &self.drawn {
            Drawn::Whole { phong, .. } => Some(phong),
            Drawn::Banded { .. } | Drawn::Finished => None,
        }
    }

    /// Both frames (Gouraud, Phong), where the case kept them.
    fn frames(&self) -> Result<(&Frame, &Frame), Error> {
        match &self.drawn {
            Drawn::Whole { gouraud, phong } => Ok((gouraud, phong)),
            Drawn::Banded { .. } | Drawn::Finished => {
                Err(Error::Input("the case was diffed in bands and kept no frame".into()))
            }
        }
    }
}

/// Whether a case keeps its frames whole for later diffs: `referenced` (another case is
/// judged against it), judged against another's, or of several objects.
fn keeps_frames(case: &CaseSpec, scene: &crate::scene::Scene, referenced: bool) -> bool {
    referenced || case.reference != case.id || scene.object_count() > 1
}

/// A case's scene and mesh, checked against the device's limits and the memory here (for
/// whole frames when `referenced`: see [`keeps_frames`]).
pub(crate) fn load_case(
    ctx: &Context,
    case: &CaseSpec,
    referenced: bool,
) -> Result<(crate::scene::Scene, crate::mesh::Mesh), Error> {
    let scene = case.scene.clone()?;
    scene.check_image_limit(&case.id, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = crate::io::available_memory() {
        scene.check_memory(&case.id, available, keeps_frames(case, &scene, referenced))?;
    }
    let mesh = crate::load::load_mesh(&scene)?;
    let degenerate = mesh.degenerate_triangle_count();
    if degenerate == mesh.triangle_count() {
        return Err(crate::mesh::MeshError::new(
            &case.id,
            String::new(),
            format!(
                "draws nothing: all {degenerate} of its triangles are degenerate (zero area); give a mesh with area"
            ),
        )
        .into());
    }
    Ok((scene, mesh))
}

/// Loads a case's mesh and draws it both ways; the prepared scene is for measuring. A
/// case whose frames no later diff needs (see [`keeps_frames`]; `referenced`: another
/// case is judged against it) is diffed against Phong band by band as it is drawn.
pub(crate) fn draw_case(
    ctx: &Context,
    renderer: &Renderer,
    case: &CaseSpec,
    options: &StudyOptions,
    referenced: bool,
    stages: &mut Stages,
) -> Result<(Rendered, PreparedScene), Error> {
    let start = Instant::now();
    let (scene, mesh) = load_case(ctx, case, referenced)?;
    stages.load_ms = millis(start);
    let start = Instant::now();
    let prepared = renderer.prepare(&scene, &mesh)?;
    let gouraud_specialization = options.gouraud_specialization.unwrap_or(prepared.specialization);
    let weights = TermWeights::from_params(&LightingParams::from_scene(&scene));
    let (drawn, readback, covered) = if keeps_frames(case, &scene, referenced) {
        let (gouraud, gouraud_readback) =
            renderer.render_timed(&prepared, ShadingModel::Gouraud, gouraud_specialization)?;
        let (phong, phong_readback) = renderer.render_timed(&prepared, ShadingModel::Phong, prepared.specialization)?;
        let covered = phong.covered_count();
        (Drawn::Whole { gouraud, phong: Arc::new(phong) }, gouraud_readback + phong_readback, covered)
    } else {
        let (diff, readback, diff_ms) =
            draw_banded(renderer, &prepared, gouraud_specialization, &options.diff, weights)?;
        let covered = diff.coverage().reference as usize;
        (Drawn::Banded { diff, diff_ms }, readback, covered)
    };
    covers_something(case, covered)?;
    stages.readback_ms = readback.as_secs_f64() * 1e3;
    let objects = object_ids(renderer, &scene, &mesh)?.map(|ids| (scene.object_names(), ids));
    stages.render_ms = millis(start) - stages.readback_ms - drawn.band_diff_ms();
    let rendered = Rendered {
        drawn,
        costs: Vec::new(),
        weights,
        vertices: mesh.vertex_count() as u32,
        triangles: mesh.triangle_count() as u32,
        degenerate: mesh.degenerate_triangle_count() as u32,
        edge_angle_deg: mesh.mean_edge_angle_deg(),
        specialization: prepared.specialization,
        objects,
        notes: scene.objects.iter().map(|o| o.notes.clone()).collect(),
    };
    Ok((rendered, prepared))
}

/// Draws a case band by band, diffing Gouraud against Phong on each band as it arrives;
/// also returns how long the readbacks and the bands' diffs took.
fn draw_banded(
    renderer: &Renderer,
    prepared: &PreparedScene,
    gouraud_specialization: crate::shading::Specialization,
    options: &DiffOptions,
    weights: TermWeights,
) -> Result<(Box<ShownDiff>, std::time::Duration, f64), Error> {
    let (width, height) = prepared.size();
    let mut diff = Box::new(ShownDiff::new(width, height, options, Some(weights), true));
    let (mut readback, mut diff_ms) = (std::time::Duration::ZERO, 0.0);
    for rows in renderer.bands(prepared) {
        let (gouraud, gouraud_readback) =
            renderer.render_rows(prepared, &[ShadingModel::Gouraud], gouraud_specialization, rows.clone())?;
        let (phong, phong_readback) =
            renderer.render_rows(prepared, &[ShadingModel::Phong], prepared.specialization, rows)?;
        readback += gouraud_readback + phong_readback;
        let start = Instant::now();
        diff.add_band(&phong, &gouraud)?;
        diff_ms += millis(start);
    }
    Ok((diff, readback, diff_ms))
}

/// A case's Phong frame and object ids alone, drawn as [`draw_case`] draws them: what a
/// case of another shard needs of its reference.
pub(crate) fn draw_reference(ctx: &Context, renderer: &Renderer, case: &CaseSpec) -> Result<ReferenceFrame, Error> {
    let (scene, mesh) = load_case(ctx, case, true)?;
    let prepared = renderer.prepare(&scene, &mesh)?;
    let (phong, _) = renderer.render_timed(&prepared, ShadingModel::Phong, prepared.specialization)?;
    covers_something(case, phong.covered_count())?;
    Ok(ReferenceFrame { frame: Arc::new(phong), objects: object_ids(renderer, &scene, &mesh)? })
}

/// A case whose Phong frame covers no pixel (of `covered`) fails: there is nothing to
/// compare.
fn covers_something(case: &CaseSpec, covered: usize) -> Result<(), Error> {
    if covered > 0 {
        return Ok(());
    }
    Err(crate::scene::SceneError {
        file: case.id.clone(),
        field: "camera".into(),
        message: "draws nothing: the object covers no pixel; aim the camera at it or move it into view".into(),
    }
    .into())
}

/// Each pixel's object + 1, for a scene of several objects.
fn object_ids(
    renderer: &Renderer,
    scene: &crate::scene::Scene,
    mesh: &crate::mesh::Mesh,
) -> Result<Option<Arc<Vec<u32>>>, Error> {
    match scene.object_count() {
        1 => Ok(None),
        _ => Ok(Some(Arc::new(crate::study::object_ids(renderer, scene, mesh)?))),
    }
}

fn summary(case: &CaseSpec, outcome: CaseOutcome) -> CaseSummary {
    CaseSummary {
        id: case.id.clone(),
        sweep: case.sweep.clone(),
        parameter: case.parameter.as_ref().map(|p| p.0.clone()),
        value: case.parameter.as_ref().map(|p| p.1),
        series_parameter: case.series.as_ref().map(|s| s.0.clone()),
        series_value: case.series.as_ref().map(|s| s.1),
        outcome,
    }
}

/// A case that failed, for `error`.
pub(crate) fn failed(case: &CaseSpec, error: String) -> CaseSummary {
    summary(case, CaseOutcome::Failed(error))
}

/// An error map of the same size and mask with no error: a reference against itself.
fn zero_map(map: &ErrorMap) -> ErrorMap {
    ErrorMap { max_channel: vec![0.0; map.max_channel.len()], euclidean: vec![0.0; map.euclidean.len()], ..map.clone() }
}

/// Both models against the case's reference: itself (Phong exact), or the sweep's
/// reference frame on the pixels both cover.
fn against_reference(
    case: &CaseSpec,
    r: &Rendered,
    own: &crate::diff::Diff,
    reference: Option<&ReferenceFrame>,
    options: &DiffOptions,
    flip: bool,
) -> Result<(AgainstReference, Thumbnails), Error> {
    let Some(reference) = reference else {
        let against = AgainstReference {
            reference: case.id.clone(),
            gouraud: Measured::of(own),
            phong: Measured::exact(),
            objects: Vec::new(),
            models: Vec::new(),
        };
        let thumbnails = Thumbnails {
            gouraud: reduce_to_height(&own.error, THUMBNAIL_SIDE),
            phong: reduce_to_height(&zero_map(&own.error), THUMBNAIL_SIDE),
        };
        return Ok((against, thumbnails));
    };
    let options = DiffOptions { flip, compared: Compared::Both, ..*options };
    let (gouraud, phong) = r.frames()?;
    let g = diff(&reference.frame, gouraud, &options, None)?;
    let p = diff(&reference.frame, phong, &options, None)?;
    let mut objects = Vec::new();
    if let (Some(before), Some((names, ids))) = (&reference.objects, &r.objects) {
        for (k, name) in names.iter().enumerate() {
            let id = k as u32 + 1;
            let base = reference.frame.masked(|i| before[i] == id);
            let measure = |test: &Frame| -> Result<Measured, Error> {
                Ok(Measured::of(&diff(&base, &test.masked(|i| ids[i] == id), &options, None)?))
            };
            objects.push(crate::report::ObjectAgainst {
                name: name.clone(),
                gouraud: measure(gouraud)?,
                phong: measure(phong)?,
            });
        }
    }
    let against = AgainstReference {
        reference: case.reference.clone(),
        gouraud: Measured::of(&g),
        phong: Measured::of(&p),
        objects,
        models: Vec::new(),
    };
    let thumbnails = Thumbnails {
        gouraud: reduce_to_height(&g.error, THUMBNAIL_SIDE),
        phong: reduce_to_height(&p.error, THUMBNAIL_SIDE),
    };
    Ok((against, thumbnails))
}

/// Diffs a case against Phong on its own mesh (the shading-only error, handed to the
/// observer with its frames) and, where the sweep has one reference, both models against
/// it on the pixels both cover.
pub(crate) fn finish_case(
    case: &CaseSpec,
    mut r: Rendered,
    reference: Option<ReferenceFrame>,
    options: &StudyOptions,
    observer: &dyn Observer,
    mut stages: Stages,
) -> Finished {
    let timings =
        |stages: Stages, passes: Vec<PassCost>| CaseTimings { id: case.id.clone(), wall_ms: 0.0, stages, passes };
    let start = Instant::now();
    let band_diff_ms = r.drawn.band_diff_ms();
    let (own, shown) = match own_diff(&mut r, options) {
        Ok(d) => d,
        Err(e) => return (failed(case, e.to_string()), timings(stages, r.costs.to_vec()), None),
    };
    let report = DiffReport::new(&own, "phong", "gouraud", &options.diff, options.heatmap_scale);
    let (against, thumbnails) =
        match against_reference(case, &r, &own, reference.as_ref(), &options.diff, options.budget.needs_flip()) {
            Ok(a) => a,
            Err(e) => {
                let message = format!("against its reference {}: {e}", case.reference);
                return (failed(case, message), timings(stages, r.costs.to_vec()), None);
            }
        };
    let objects = match object_metrics(&r, options) {
        Ok(o) => o,
        Err(e) => return (failed(case, e.to_string()), timings(stages, r.costs.to_vec()), None),
    };
    stages.diff_ms = millis(start) + band_diff_ms;
    let artifacts = CaseArtifacts {
        id: &case.id,
        gouraud: &shown[0],
        phong: &shown[1],
        frames: r.frames().ok(),
        diff: &own,
        report: &report,
        objects: r.objects.as_ref().map(|(names, ids)| (names.as_slice(), ids.as_slice())),
    };
    if let Err(e) = observer.case_ran(&artifacts, &mut stages) {
        return (failed(case, e.to_string()), timings(stages, r.costs.to_vec()), None);
    }
    let mut metrics = metrics(&r, own.coverage.reference, &report, against);
    metrics.objects = objects;
    metrics.differing_pixels = crate::fuzzy::measure(&own.error.max_channel, &own.error.mask).1;
    (summary(case, CaseOutcome::Ran(Box::new(metrics))), timings(stages, r.costs.to_vec()), Some(thumbnails))
}

/// Gouraud against Phong on the case's own mesh, and both frames as shown (Gouraud,
/// Phong): finished from the bands, or diffed from the whole frames.
fn own_diff(r: &mut Rendered, options: &StudyOptions) -> Result<(crate::diff::Diff, [Shown; 2]), Error> {
    // Phong is the reference of the case's own diff, Gouraud the test.
    if let Drawn::Whole { gouraud, phong } = &r.drawn {
        let (own, phong, gouraud) = diff_and_show(phong, gouraud, &options.diff, Some(r.weights))?;
        return Ok((own, [gouraud, phong]));
    }
    match std::mem::replace(&mut r.drawn, Drawn::Finished) {
        Drawn::Banded { diff, .. } => {
            let (own, phong, gouraud) = diff.finish()?;
            Ok((own, [gouraud, phong]))
        }
        _ => Err(Error::Input("the case's diff was already finished".into())),
    }
}

/// Gouraud against Phong on each object's pixels, for a scene of several objects.
fn object_metrics(r: &Rendered, options: &StudyOptions) -> Result<Vec<crate::report::ObjectMetrics>, Error> {
    let Some((names, ids)) = &r.objects else { return Ok(Vec::new()) };
    let (gouraud, phong) = r.frames()?;
    let diff_options = DiffOptions { flip: options.budget.needs_flip(), ..options.diff };
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let own = |i: usize| ids[i] == k as u32 + 1;
            let d = diff(&phong.masked(own), &gouraud.masked(own), &diff_options, None)?;
            let gouraud = Measured::of(&d);
            let failures = crate::study::failures(&gouraud, &options.budget);
            let pixels = ids.iter().filter(|&&id| id == k as u32 + 1).count() as u64;
            let notes = r.notes.get(k).cloned().unwrap_or_default();
            let (rmse, mean) = (d.max_channel.rmse, d.max_channel.mean);
            Ok(crate::report::ObjectMetrics { name: name.clone(), notes, pixels, rmse, mean, gouraud, failures })
        })
        .collect()
}

/// The numbers `summary.json` keeps of a case that ran.
fn metrics(r: &Rendered, covered: u64, report: &DiffReport, against_reference: AgainstReference) -> CaseMetrics {
    let counted = r.costs[0].lighting_evaluations().zip(r.costs[1].lighting_evaluations());
    let evaluations = match counted {
        Some((gouraud, phong)) => Evaluations { gouraud, phong, source: EvaluationSource::PipelineStatistics },
        None => Evaluations { gouraud: u64::from(r.vertices), phong: covered, source: EvaluationSource::LowerBound },
    };
    let s = &report.color.max_channel;
    let (highlight_max, highlights) =
        report.highlights.as_ref().expect("rendered frames have terms").with_pools(report.light_pools.as_ref());
    CaseMetrics {
        vertices: r.vertices,
        triangles: r.triangles,
        degenerate_triangles: r.degenerate,
        edge_angle_deg: r.edge_angle_deg,
        covered_pixels: covered,
        differing_pixels: 0,
        specialization: r.specialization,
        p99: s.p99,
        rmse: s.rmse,
        mean: s.mean,
        max: s.max,
        highlight_max,
        flip: report.flip.as_ref().map(|f| f.mean),
        highlights,
        specular_share: report.attribution.as_ref().and_then(|a| a.specular_share),
        evaluations,
        against_reference,
        objects: Vec::new(),
    }
}

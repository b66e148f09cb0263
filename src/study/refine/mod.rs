//! Refinement where vertex lighting fails: render Gouraud on the current mesh, compare it
//! with the fixed reference (Phong on the original mesh), attribute each pixel that breaks
//! the budget to the triangle that drew it, split those triangles (conformingly, in
//! [`Refiner`]), and repeat until the budget holds or the vertex cap would be passed.

use std::time::Instant;

use crate::diff::{diff, Compared, Diff, DiffOptions, ErrorMap};
use crate::frame::Frame;
use crate::gpu::{Context, Renderer};
use crate::mesh::{subdivide, Mesh, Refiner};
use crate::metric::Metric;
use crate::report::{
    Budget, Failure, Measured, MeshSize, RangeReport, RefineIteration, RefineReport, RefineVerdict, StillFailing,
    UniformLevel, ViewJudged, REFINE_SCHEMA,
};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::study::answer::failures;
use crate::study::observer::{JudgedStep, MeshJudgement, Observer};
use crate::Error;

mod range;

pub use range::{judge_range_views, random_views, DeclaredViews, RangeOptions};

/// Settings of a refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// What every view must meet.
    pub budget: Budget,
    /// The most vertices the refined mesh may have.
    pub max_vertices: u32,
    /// The most splitting rounds.
    pub max_iterations: u32,
    /// The most levels of uniform subdivision tried for comparison.
    pub max_uniform_level: u32,
    /// τ of the highlight regions.
    pub threshold: f64,
    /// Top of the heatmaps' colour scale.
    pub heatmap_scale: f64,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            budget: Budget::default(),
            max_vertices: 1_000_000,
            max_iterations: 16,
            max_uniform_level: 6,
            threshold: DiffOptions::default().threshold,
            heatmap_scale: crate::diff::DEFAULT_HEATMAP_SCALE,
        }
    }
}

/// One view the mesh must meet the budget in: a scene (camera, light, material) of the
/// mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Its name in reports.
    pub name: String,
    /// The scene; its mesh is replaced by the mesh being refined.
    pub scene: Scene,
}

/// What to refine: a mesh and the views it must meet the budget in.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineTarget {
    /// Its name in reports (the output folder of a suite's refinement).
    pub name: String,
    /// Where it comes from, for the report: a scene file, a suite and sweep.
    pub source: String,
    /// The views; each one's reference is Phong on `mesh` there.
    pub views: Vec<View>,
    /// The mesh as given.
    pub mesh: Mesh,
    /// The range of views the mesh must hold in, searched and certified; `views` is then
    /// ignored (the refined views are found in the range).
    pub range: Option<DeclaredViews>,
}

/// What the pictures of one view are drawn from.
pub struct ViewPictures {
    /// The view's name.
    pub name: String,
    /// Gouraud on the original mesh against the reference.
    pub before: ErrorMap,
    /// Gouraud on the refined mesh against the reference.
    pub after: ErrorMap,
    /// The Gouraud render on the refined mesh.
    pub render: Frame,
    /// Which triangle of the refined mesh drew each pixel of `render` (0: none, else
    /// index + 1).
    pub triangle_ids: Vec<u32>,
}

/// What a refinement made.
pub struct Refinement {
    /// `refine.json`; its `statement` is the presentation's to write.
    pub report: RefineReport,
    /// The refined mesh.
    pub mesh: Mesh,
    /// Per triangle of `mesh`, the triangle of the original mesh it lies in.
    pub origin: Vec<u32>,
    /// Per view: the errors before and after, the refined render and its triangles.
    pub pictures: Vec<ViewPictures>,
    /// Wall time of the adaptive loop, ms.
    pub refine_ms: f64,
    /// Wall time of the uniform comparison, ms.
    pub uniform_ms: f64,
}

fn size(mesh: &Mesh) -> MeshSize {
    MeshSize { vertices: mesh.vertex_count() as u32, triangles: mesh.triangle_count() as u32 }
}

/// A view's reference: Phong on the original mesh, and which surface each of its pixels
/// shows: for a scene of several objects, the object; for one, the original triangle.
pub(crate) struct Reference {
    frame: Frame,
    shows: Surfaces,
}

/// Which surface each pixel of a reference shows.
enum Surfaces {
    /// Per pixel, its object + 1 (0: none).
    Objects(Vec<u32>),
    /// Per pixel, its original triangle + 1 (0: none), and each original triangle's corners
    /// welded by position, so triangles meeting at a seam count as neighbours.
    Triangles { ids: Vec<u32>, corners: Vec<[u32; 3]> },
}

/// Each triangle's corners as ids of distinct positions.
fn welded_corners(mesh: &Mesh) -> Vec<[u32; 3]> {
    let mut ids: std::collections::HashMap<[u32; 3], u32> = std::collections::HashMap::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = ids.len() as u32;
            *ids.entry(p.map(f32::to_bits)).or_insert(next)
        })
        .collect();
    mesh.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|k| welded[t[k] as usize])).collect()
}

impl Reference {
    /// Phong on `mesh` (the mesh as given) in `scene`.
    pub(crate) fn of(renderer: &Renderer, scene: &Scene, mesh: &Mesh) -> Result<Reference, Error> {
        let frame = renderer.render(&renderer.prepare(scene, mesh)?, ShadingModel::Phong)?;
        let shows = match scene.object_count() {
            1 => Surfaces::Triangles { ids: renderer.triangle_ids(scene, mesh)?, corners: welded_corners(mesh) },
            _ => Surfaces::Objects(crate::study::object_ids(renderer, scene, mesh)?),
        };
        Ok(Reference { frame, shows })
    }

    /// Whether pixel `i`, drawn by original triangle `now` + 1 (0: none) in the test,
    /// shows the reference's surface: the same triangle or one across an edge from it
    /// (there the two agree on the edge's normals). Anything else is another sheet of the
    /// mesh (where sheets cross or fold over each other, the depth test's rounding picks
    /// either), which is coverage, not shading.
    fn same_surface(&self, i: usize, now: u32, objects_now: Option<&[u32]>) -> bool {
        match &self.shows {
            Surfaces::Objects(before) => objects_now.is_none_or(|o| before[i] == o[i]),
            Surfaces::Triangles { ids, corners } => {
                let before = ids[i];
                if before == 0 || now == 0 || before == now {
                    return true;
                }
                let (a, b) = (corners[before as usize - 1], corners[now as usize - 1]);
                a.iter().filter(|c| b.contains(c)).count() >= 2
            }
        }
    }
}

/// A mesh being judged: the mesh, and the original triangle each of its triangles lies in.
#[derive(Clone, Copy)]
pub(crate) struct Tested<'a> {
    pub(crate) mesh: &'a Mesh,
    pub(crate) origin: &'a [u32],
}

/// Gouraud on a mesh in every view, diffed against the views' references, and which of
/// its triangles drew each pixel (+ 1; 0: none).
pub(crate) struct Judgement {
    pub(crate) frames: Vec<Frame>,
    pub(crate) diffs: Vec<Diff>,
    pub(crate) views: Vec<ViewJudged>,
    pub(crate) ids: Vec<Vec<u32>>,
}

impl Judgement {
    pub(crate) fn meets(&self) -> bool {
        self.views.iter().all(|v| v.failures.is_empty())
    }
}

/// One view of a [`Judgement`].
pub(crate) struct ViewJudgement {
    pub(crate) frame: Frame,
    pub(crate) diff: Diff,
    pub(crate) judged: ViewJudged,
    pub(crate) ids: Vec<u32>,
}

/// Gouraud on `mesh` in one view against its reference, on the pixels where both show the
/// same surface (the rest count as coverage mismatch).
pub(crate) fn judge_view(
    renderer: &Renderer,
    view: &View,
    reference: &Reference,
    mesh: Tested,
    options: &RefineOptions,
) -> Result<ViewJudgement, Error> {
    let diff_options = DiffOptions {
        threshold: options.threshold,
        flip: options.budget.needs_flip(),
        compared: Compared::Both,
        ..DiffOptions::default()
    };
    let prepared = renderer.prepare(&view.scene, mesh.mesh)?;
    let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
    let ids = renderer.triangle_ids(&view.scene, mesh.mesh)?;
    let objects_now = match reference.shows {
        Surfaces::Objects(_) => Some(crate::study::object_ids(renderer, &view.scene, mesh.mesh)?),
        Surfaces::Triangles { .. } => None,
    };
    let origin_of = |id: u32| if id == 0 { 0 } else { mesh.origin[id as usize - 1] + 1 };
    let reference_frame =
        reference.frame.masked(|i| reference.same_surface(i, origin_of(ids[i]), objects_now.as_deref()));
    let d = diff(&reference_frame, &gouraud, &diff_options, None)?;
    let measured = Measured::of(&d);
    let failures = failures(&measured, &options.budget);
    Ok(ViewJudgement {
        frame: gouraud,
        diff: d,
        judged: ViewJudged { view: view.name.clone(), measured, failures },
        ids,
    })
}

pub(crate) fn judge(
    renderer: &Renderer,
    views: &[View],
    references: &[&Reference],
    mesh: Tested,
    options: &RefineOptions,
) -> Result<Judgement, Error> {
    let mut judgement = Judgement { frames: Vec::new(), diffs: Vec::new(), views: Vec::new(), ids: Vec::new() };
    for (view, reference) in views.iter().zip(references) {
        let j = judge_view(renderer, view, reference, mesh, options)?;
        judgement.views.push(j.judged);
        judgement.frames.push(j.frame);
        judgement.diffs.push(j.diff);
        judgement.ids.push(j.ids);
    }
    Ok(judgement)
}

/// The pixels of one view that break the budget: above the p99 limit (when p99 fails),
/// inside a reference highlight or lit pool and above the highlight limit (when that
/// fails), in a spurious one (when those fail), and the whole footprint of a highlight or
/// pool whose verdict the budget rejects: its box, widened by half its size (at least
/// [`FOOTPRINT_MARGIN`] pixels) each way. A distorted highlight's wrong shape lies partly
/// outside the reference region, where no pixel's error alone would split a triangle, so
/// marking only the region's own pixels can stall.
fn breaking_pixels(d: &Diff, failures: &[Failure], budget: &Budget) -> Vec<bool> {
    let fails = |criterion: Metric| failures.iter().any(|f| f.criterion == criterion);
    let verdict_fails = |region: &crate::diff::Region| match region.verdict {
        Some(crate::diff::Verdict::Missed) => fails(Metric::Missed),
        Some(crate::diff::Verdict::Attenuated) => fails(Metric::Attenuated),
        Some(crate::diff::Verdict::Distorted) => fails(Metric::Distorted),
        _ => false,
    };
    // Highlights and lit pools alike: the budget counts both.
    let analyses: Vec<&crate::diff::HighlightAnalysis> =
        [d.highlights.as_ref(), d.light_pools.as_ref()].into_iter().flatten().collect();
    let (width, height) = (d.error.width as i64, d.error.height as i64);
    let footprints: Vec<[i64; 4]> = analyses
        .iter()
        .flat_map(|a| a.highlights.regions.iter().filter(|r| verdict_fails(r)))
        .map(|r| {
            let [x0, y0, x1, y1] = r.bbox.map(i64::from);
            let (mx, my) = (((x1 - x0) / 2).max(FOOTPRINT_MARGIN), ((y1 - y0) / 2).max(FOOTPRINT_MARGIN));
            [(x0 - mx).max(0), (y0 - my).max(0), (x1 + mx).min(width - 1), (y1 + my).min(height - 1)]
        })
        .collect();
    let (p99, highlight, spurious) = (fails(Metric::P99), fails(Metric::HighlightMax), fails(Metric::Spurious));
    (0..d.error.mask.len())
        .map(|i| {
            if !d.error.mask[i] {
                return false;
            }
            let e = f64::from(d.error.max_channel[i]);
            let in_region =
                highlight && e > budget.highlight_max && analyses.iter().any(|a| a.reference_labels[i] != 0);
            let (x, y) = (i as i64 % width, i as i64 / width);
            let in_footprint =
                footprints.iter().any(|&[x0, y0, x1, y1]| (x0..=x1).contains(&x) && (y0..=y1).contains(&y));
            let in_spurious = spurious && analyses.iter().any(|a| a.spurious_labels[i] != 0);
            (p99 && e > budget.p99) || in_region || in_footprint || in_spurious
        })
        .collect()
}

/// The least a rejected highlight's footprint is widened by, in pixels.
const FOOTPRINT_MARGIN: i64 = 2;

/// The adaptive loop's end: why it stopped, the last mesh and its judgement.
pub(crate) struct Adapted {
    pub(crate) verdict: RefineVerdict,
    pub(crate) mesh: Mesh,
    /// Per triangle of `mesh`, the original triangle it lies in.
    pub(crate) origin: Vec<u32>,
    pub(crate) judgement: Judgement,
}

fn judged(step: JudgedStep, mesh: &Mesh, views: &[ViewJudged], observer: &dyn Observer) {
    observer.mesh_judged(&MeshJudgement { step, mesh: size(mesh), views });
}

/// The triangles of the current mesh that draw a pixel breaking the budget in some view,
/// as leaves of the refiner.
fn marked_leaves(leaf: &[u32], judgement: &Judgement, refiner: &Refiner, budget: &Budget) -> Vec<bool> {
    let mut marked = vec![false; refiner.leaf_count()];
    for ((d, judged), ids) in judgement.diffs.iter().zip(&judgement.views).zip(&judgement.ids) {
        if judged.failures.is_empty() {
            continue;
        }
        let breaking = breaking_pixels(d, &judged.failures, budget);
        for (&bad, &id) in breaking.iter().zip(ids) {
            if bad && id != 0 {
                marked[leaf[id as usize - 1] as usize] = true;
            }
        }
    }
    marked
}

/// Splits `refiner`'s mesh where the budget breaks in some view until every view meets
/// it, a limit stops it, or nothing is left to split. Each judged mesh is appended to
/// `iterations`, numbered on from the last there; `options.max_iterations` bounds the
/// rounds of this call.
pub(crate) fn adapt(
    renderer: &Renderer,
    views: &[View],
    references: &[&Reference],
    refiner: &mut Refiner,
    iterations: &mut Vec<RefineIteration>,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Adapted, Error> {
    let first = iterations.len() as u32;
    loop {
        let conforming = refiner.conforming();
        let current = conforming.mesh;
        let judging = Tested { mesh: &current, origin: &conforming.origin };
        let judgement = judge(renderer, views, references, judging, options)?;
        let k = iterations.len() as u32;
        judged(JudgedStep::Round(k), &current, &judgement.views, observer);
        iterations.push(RefineIteration {
            iteration: k,
            mesh: size(&current),
            views: judgement.views.clone(),
            meets_budget: judgement.meets(),
            marked: 0,
        });
        let verdict = if judgement.meets() {
            Some(RefineVerdict::MeetsBudget)
        } else if k - first >= options.max_iterations {
            Some(RefineVerdict::IterationLimit)
        } else {
            None
        };
        if let Some(verdict) = verdict {
            return Ok(Adapted { verdict, mesh: current, origin: conforming.origin, judgement });
        }
        let marked = marked_leaves(&conforming.leaf, &judgement, refiner, &options.budget);
        let count = marked.iter().filter(|&&m| m).count() as u32;
        if count == 0 {
            return Ok(Adapted {
                verdict: RefineVerdict::NothingToSplit,
                mesh: current,
                origin: conforming.origin,
                judgement,
            });
        }
        let mut next = refiner.clone();
        next.split(&marked);
        if next.vertex_count() > options.max_vertices as usize {
            return Ok(Adapted {
                verdict: RefineVerdict::VertexCap,
                mesh: current,
                origin: conforming.origin,
                judgement,
            });
        }
        iterations.last_mut().expect("just pushed").marked = count;
        *refiner = next;
    }
}

/// Uniform subdivision of the original mesh from level 0 (the first round, already judged)
/// up to the first level that meets the budget or the most allowed.
fn uniform_levels(
    renderer: &Renderer,
    mesh: &Mesh,
    views: &[View],
    references: &[&Reference],
    original: &RefineIteration,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Vec<UniformLevel>, Error> {
    let mut uniform = vec![UniformLevel {
        subdivide: 0,
        mesh: original.mesh,
        views: original.views.clone(),
        meets_budget: original.meets_budget,
    }];
    for level in 1..=options.max_uniform_level {
        if uniform.last().is_some_and(|u| u.meets_budget) {
            break;
        }
        // From the original each time: subdividing a subdivided mesh would renormalize
        // its normals in between.
        let subdivided = subdivide(mesh, level);
        // Each level puts a triangle's four children in its place.
        let origin: Vec<u32> = (0..subdivided.triangle_count() as u32).map(|t| t >> (2 * level)).collect();
        let judgement = judge(renderer, views, references, Tested { mesh: &subdivided, origin: &origin }, options)?;
        judged(JudgedStep::Uniform(level), &subdivided, &judgement.views, observer);
        uniform.push(UniformLevel {
            subdivide: level,
            mesh: size(&subdivided),
            views: judgement.views.clone(),
            meets_budget: judgement.meets(),
        });
    }
    Ok(uniform)
}

/// The criteria still broken at the end, each with the views that break it.
fn still_failing(views: &[ViewJudged]) -> Vec<StillFailing> {
    Metric::BUDGET
        .into_iter()
        .filter_map(|criterion| {
            let failing: Vec<String> = views
                .iter()
                .filter(|v| v.failures.iter().any(|f| f.criterion == criterion))
                .map(|v| v.view.clone())
                .collect();
            (!failing.is_empty()).then_some(StillFailing { criterion, views: failing })
        })
        .collect()
}

/// Views of a range's starting grid pictured beside its worst view.
const PICTURED_GRID_VIEWS: usize = 4;

/// What the loop ended with, at fixed views or over a range.
struct Ended {
    verdict: RefineVerdict,
    adapted: Adapted,
    views: Vec<View>,
    references: Vec<Reference>,
    range: Option<RangeReport>,
    /// The worst view of a range, on the refined mesh.
    worst: Option<(View, range::Judged)>,
}

/// Refines the target's mesh until Gouraud meets `options.budget` in every view (or, with
/// a declared range, in every view of the range) against Phong on the original mesh there.
/// The observer hears every mesh judged.
pub fn refine(
    ctx: &Context,
    renderer: &Renderer,
    target: &RefineTarget,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Refinement, Error> {
    let started = Instant::now();
    let mut refiner = Refiner::new(&target.mesh);
    let mut iterations = Vec::new();
    let ended = match &target.range {
        None => {
            let references: Vec<Reference> = target
                .views
                .iter()
                .map(|v| Reference::of(renderer, &v.scene, &target.mesh))
                .collect::<Result<_, _>>()?;
            let refs: Vec<&Reference> = references.iter().collect();
            let adapted = adapt(renderer, &target.views, &refs, &mut refiner, &mut iterations, options, observer)?;
            Ended {
                verdict: adapted.verdict,
                adapted,
                views: target.views.clone(),
                references,
                range: None,
                worst: None,
            }
        }
        Some(declared) => {
            let r = range::refine_over_range(
                renderer,
                declared,
                &target.mesh,
                &mut refiner,
                &mut iterations,
                options,
                observer,
            )?;
            let (views, references) = r.refined.into_iter().map(|p| (p.view, p.reference)).unzip();
            Ended {
                verdict: r.verdict,
                adapted: r.adapted,
                views,
                references,
                range: Some(r.report),
                worst: Some(r.worst),
            }
        }
    };
    let refs: Vec<&Reference> = ended.references.iter().collect();
    let identity: Vec<u32> = (0..target.mesh.triangle_count() as u32).collect();
    let original_mesh = Tested { mesh: &target.mesh, origin: &identity };
    // Over a range: pictures of four views of the starting grid, the uniform comparison
    // on the whole grid.
    let (pictured, compared_views): (Vec<usize>, usize) = match &target.range {
        Some(declared) => {
            let grid = ended.views.len().min(declared.options.start_views);
            ((0..PICTURED_GRID_VIEWS).map(|k| k * grid / PICTURED_GRID_VIEWS).collect(), grid)
        }
        None => ((0..ended.views.len()).collect(), ended.views.len()),
    };
    let before = judge(renderer, &ended.views[..compared_views], &refs[..compared_views], original_mesh, options)?;
    let mut pictures = Vec::new();
    if let Some((view, judged)) = &ended.worst {
        let reference = Reference::of(renderer, &view.scene, &target.mesh)?;
        let original = judge_view(renderer, view, &reference, original_mesh, options)?.diff;
        pictures.push(ViewPictures {
            name: format!("worst view ({})", view.name),
            before: original.error,
            after: judged.diff.error.clone(),
            render: judged.frame.clone(),
            triangle_ids: renderer.triangle_ids(&view.scene, &ended.adapted.mesh)?,
        });
    }
    for &k in &pictured {
        let view = &ended.views[k];
        pictures.push(ViewPictures {
            name: view.name.clone(),
            before: before.diffs[k].error.clone(),
            after: ended.adapted.judgement.diffs[k].error.clone(),
            render: ended.adapted.judgement.frames[k].clone(),
            triangle_ids: renderer.triangle_ids(&view.scene, &ended.adapted.mesh)?,
        });
    }
    let refine_ms = started.elapsed().as_secs_f64() * 1e3;

    let started = Instant::now();
    let original = RefineIteration {
        iteration: 0,
        mesh: size(&target.mesh),
        views: before.views.clone(),
        meets_budget: before.meets(),
        marked: 0,
    };
    let uniform = uniform_levels(
        renderer,
        &target.mesh,
        &ended.views[..compared_views],
        &refs[..compared_views],
        &original,
        options,
        observer,
    )?;
    let uniform_ms = started.elapsed().as_secs_f64() * 1e3;
    let uniform_meeting = uniform.iter().find(|u| u.meets_budget).map(|u| u.subdivide);
    let compared = uniform.iter().find(|u| u.meets_budget).or(uniform.last()).expect("level 0 is always tried");
    let refined = size(&ended.adapted.mesh);
    let vertex_ratio = f64::from(refined.vertices) / f64::from(compared.mesh.vertices.max(1));
    let meets_budget = ended.adapted.judgement.meets()
        && ended.range.as_ref().is_none_or(|r| r.certificate.holds && r.worst.judged.failures.is_empty());
    let mut failing = ended.adapted.judgement.views.clone();
    if let Some(r) = &ended.range {
        failing.extend(r.certificate.views.iter().map(|v| v.judged.clone()));
        failing.push(r.worst.judged.clone());
    }
    let report = RefineReport {
        schema: REFINE_SCHEMA.to_owned(),
        name: target.name.clone(),
        source: target.source.clone(),
        adapter: ctx.report.clone(),
        budget: options.budget,
        max_vertices: options.max_vertices,
        views: ended.views.iter().map(|v| v.name.clone()).collect(),
        original: size(&target.mesh),
        meets_budget,
        iterations,
        verdict: ended.verdict,
        refined,
        uniform,
        uniform_meeting,
        vertex_ratio,
        range: ended.range,
        still_failing: if meets_budget { Vec::new() } else { still_failing(&failing) },
        statement: String::new(),
    };
    Ok(Refinement { report, mesh: ended.adapted.mesh, origin: ended.adapted.origin, pictures, refine_ms, uniform_ms })
}

impl Adapted {
    /// Its mesh, to judge.
    pub(crate) fn tested(&self) -> Tested<'_> {
        Tested { mesh: &self.mesh, origin: &self.origin }
    }
}

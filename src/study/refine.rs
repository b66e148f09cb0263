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
    Budget, Failure, Measured, MeshSize, RefineIteration, RefineReport, RefineVerdict, UniformLevel, ViewJudged,
    REFINE_SCHEMA,
};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::study::answer::failures;
use crate::study::observer::{JudgedStep, MeshJudgement, Observer};
use crate::Error;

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

/// A view's reference: Phong on the original mesh and, for a scene of several objects,
/// which object each of its pixels shows.
struct Reference {
    frame: Frame,
    objects: Option<Vec<u32>>,
}

/// Gouraud on `mesh` in every view, diffed against the views' references.
struct Judgement {
    frames: Vec<Frame>,
    diffs: Vec<Diff>,
    views: Vec<ViewJudged>,
}

impl Judgement {
    fn meets(&self) -> bool {
        self.views.iter().all(|v| v.failures.is_empty())
    }
}

fn judge(
    renderer: &Renderer,
    views: &[View],
    references: &[Reference],
    mesh: &Mesh,
    options: &RefineOptions,
) -> Result<Judgement, Error> {
    let diff_options = DiffOptions {
        threshold: options.threshold,
        flip: options.budget.needs_flip(),
        compared: Compared::Both,
        ..DiffOptions::default()
    };
    let mut judgement = Judgement { frames: Vec::new(), diffs: Vec::new(), views: Vec::new() };
    for (view, reference) in views.iter().zip(references) {
        let prepared = renderer.prepare(&view.scene, mesh)?;
        let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
        // A pixel a split hands from one object to another is coverage the mesh changed,
        // not an error of either object's shading: off the reference, it counts as
        // coverage mismatch.
        let d = match &reference.objects {
            Some(before) => {
                let now = crate::study::object_ids(renderer, &view.scene, mesh)?;
                diff(&reference.frame.masked(|i| before[i] == now[i]), &gouraud, &diff_options, None)?
            }
            None => diff(&reference.frame, &gouraud, &diff_options, None)?,
        };
        let measured = Measured::of(&d);
        let failures = failures(&measured, &options.budget);
        judgement.views.push(ViewJudged { view: view.name.clone(), measured, failures });
        judgement.frames.push(gouraud);
        judgement.diffs.push(d);
    }
    Ok(judgement)
}

/// The pixels of one view that break the budget: above the p99 limit (when p99 fails),
/// inside a reference highlight or lit pool and above the highlight limit (when that
/// fails), in a highlight or pool whose verdict the budget rejects, in a spurious one (when
/// those fail).
fn breaking_pixels(d: &Diff, failures: &[Failure], budget: &Budget) -> Vec<bool> {
    let fails = |criterion: Metric| failures.iter().any(|f| f.criterion == criterion);
    let verdict_fails = |region: &crate::diff::Region| match region.verdict {
        Some(crate::diff::Verdict::Missed) => fails(Metric::Missed),
        Some(crate::diff::Verdict::Attenuated) => fails(Metric::Attenuated),
        Some(crate::diff::Verdict::Distorted) => fails(Metric::Distorted),
        _ => false,
    };
    // Highlights and lit pools alike: the budget counts both.
    let analyses: Vec<(&crate::diff::HighlightAnalysis, Vec<bool>)> = [d.highlights.as_ref(), d.light_pools.as_ref()]
        .into_iter()
        .flatten()
        .map(|a| (a, a.highlights.regions.iter().map(verdict_fails).collect()))
        .collect();
    let (p99, highlight, spurious) = (fails(Metric::P99), fails(Metric::HighlightMax), fails(Metric::Spurious));
    (0..d.error.mask.len())
        .map(|i| {
            if !d.error.mask[i] {
                return false;
            }
            let e = f64::from(d.error.max_channel[i]);
            let in_region = analyses.iter().any(|(a, rejected)| {
                let region = a.reference_labels[i];
                region != 0 && ((highlight && e > budget.highlight_max) || rejected[region as usize - 1])
            });
            let in_spurious = analyses.iter().any(|(a, _)| a.spurious_labels[i] != 0);
            (p99 && e > budget.p99) || in_region || (spurious && in_spurious)
        })
        .collect()
}

/// The adaptive loop's end: why it stopped, the last mesh and its judgement.
struct Adapted {
    verdict: RefineVerdict,
    mesh: Mesh,
    judgement: Judgement,
    iterations: Vec<RefineIteration>,
    /// Each view's error on the original mesh.
    before: Vec<ErrorMap>,
}

fn judged(step: JudgedStep, mesh: &Mesh, views: &[ViewJudged], observer: &dyn Observer) {
    observer.mesh_judged(&MeshJudgement { step, mesh: size(mesh), views });
}

/// The triangles of the current mesh that draw a pixel breaking the budget in some view,
/// as leaves of the refiner.
fn marked_leaves(
    renderer: &Renderer,
    views: &[View],
    current: &Mesh,
    leaf: &[u32],
    judgement: &Judgement,
    refiner: &Refiner,
    budget: &Budget,
) -> Result<Vec<bool>, Error> {
    let mut marked = vec![false; refiner.leaf_count()];
    for ((view, d), judged) in views.iter().zip(&judgement.diffs).zip(&judgement.views) {
        let breaking = breaking_pixels(d, &judged.failures, budget);
        let ids = renderer.triangle_ids(&view.scene, current)?;
        for (&bad, &id) in breaking.iter().zip(&ids) {
            if bad && id != 0 {
                marked[leaf[id as usize - 1] as usize] = true;
            }
        }
    }
    Ok(marked)
}

/// Splits where the budget breaks until it holds, a limit stops it, or nothing is left to
/// split.
fn adapt(
    renderer: &Renderer,
    target: &RefineTarget,
    references: &[Reference],
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Adapted, Error> {
    let mut refiner = Refiner::new(&target.mesh);
    let mut iterations: Vec<RefineIteration> = Vec::new();
    let mut before: Vec<ErrorMap> = Vec::new();
    loop {
        let conforming = refiner.conforming();
        let current = conforming.mesh;
        let judgement = judge(renderer, &target.views, references, &current, options)?;
        let k = iterations.len() as u32;
        judged(JudgedStep::Round(k), &current, &judgement.views, observer);
        if k == 0 {
            before = judgement.diffs.iter().map(|d| d.error.clone()).collect();
        }
        iterations.push(RefineIteration {
            iteration: k,
            mesh: size(&current),
            views: judgement.views.clone(),
            meets_budget: judgement.meets(),
            marked: 0,
        });
        let verdict = if judgement.meets() {
            Some(RefineVerdict::MeetsBudget)
        } else if k >= options.max_iterations {
            Some(RefineVerdict::IterationLimit)
        } else {
            None
        };
        if let Some(verdict) = verdict {
            return Ok(Adapted { verdict, mesh: current, judgement, iterations, before });
        }
        let marked =
            marked_leaves(renderer, &target.views, &current, &conforming.leaf, &judgement, &refiner, &options.budget)?;
        let count = marked.iter().filter(|&&m| m).count() as u32;
        if count == 0 {
            return Ok(Adapted {
                verdict: RefineVerdict::NothingToSplit,
                mesh: current,
                judgement,
                iterations,
                before,
            });
        }
        let mut next = refiner.clone();
        next.split(&marked);
        if next.vertex_count() > options.max_vertices as usize {
            return Ok(Adapted { verdict: RefineVerdict::VertexCap, mesh: current, judgement, iterations, before });
        }
        iterations.last_mut().expect("just pushed").marked = count;
        refiner = next;
    }
}

/// Uniform subdivision of the original mesh from level 0 (the first round, already judged)
/// up to the first level that meets the budget or the most allowed.
fn uniform_levels(
    renderer: &Renderer,
    target: &RefineTarget,
    references: &[Reference],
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
        let subdivided = subdivide(&target.mesh, level);
        let judgement = judge(renderer, &target.views, references, &subdivided, options)?;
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

/// Refines the target's mesh until Gouraud meets `options.budget` in every view against
/// Phong on the original mesh there. The observer hears every mesh judged.
pub fn refine(
    ctx: &Context,
    renderer: &Renderer,
    target: &RefineTarget,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Refinement, Error> {
    let started = Instant::now();
    let references: Vec<Reference> = target
        .views
        .iter()
        .map(|v| {
            let frame = renderer.render(&renderer.prepare(&v.scene, &target.mesh)?, ShadingModel::Phong)?;
            let objects = match v.scene.object_count() {
                1 => None,
                _ => Some(crate::study::object_ids(renderer, &v.scene, &target.mesh)?),
            };
            Ok::<_, Error>(Reference { frame, objects })
        })
        .collect::<Result<_, _>>()?;
    let adapted = adapt(renderer, target, &references, options, observer)?;
    let mut pictures = Vec::new();
    for ((view, before), (render, d)) in
        target.views.iter().zip(&adapted.before).zip(adapted.judgement.frames.iter().zip(&adapted.judgement.diffs))
    {
        pictures.push(ViewPictures {
            name: view.name.clone(),
            before: before.clone(),
            after: d.error.clone(),
            render: render.clone(),
            triangle_ids: renderer.triangle_ids(&view.scene, &adapted.mesh)?,
        });
    }
    let refine_ms = started.elapsed().as_secs_f64() * 1e3;

    let started = Instant::now();
    let uniform = uniform_levels(renderer, target, &references, &adapted.iterations[0], options, observer)?;
    let uniform_ms = started.elapsed().as_secs_f64() * 1e3;
    let uniform_meeting = uniform.iter().find(|u| u.meets_budget).map(|u| u.subdivide);
    let compared = uniform.iter().find(|u| u.meets_budget).or(uniform.last()).expect("level 0 is always tried");
    let refined = size(&adapted.mesh);
    let vertex_ratio = f64::from(refined.vertices) / f64::from(compared.mesh.vertices.max(1));
    let report = RefineReport {
        schema: REFINE_SCHEMA.to_owned(),
        name: target.name.clone(),
        source: target.source.clone(),
        adapter: ctx.report.clone(),
        budget: options.budget,
        max_vertices: options.max_vertices,
        views: target.views.iter().map(|v| v.name.clone()).collect(),
        original: size(&target.mesh),
        meets_budget: adapted.judgement.meets(),
        iterations: adapted.iterations,
        verdict: adapted.verdict,
        refined,
        uniform,
        uniform_meeting,
        vertex_ratio,
        statement: String::new(),
    };
    Ok(Refinement { report, mesh: adapted.mesh, pictures, refine_ms, uniform_ms })
}

//! Refinement where vertex lighting fails: render Gouraud on the current mesh, compare it
//! with the fixed reference (Phong on the original mesh), attribute each pixel that breaks
//! the budget to the triangle that drew it, split those triangles (conformingly, in
//! [`Refiner`]), and repeat until the budget holds or the vertex cap would be passed.

use std::time::Instant;

use crate::diff::{DiffOptions, ErrorMap};
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::{Context, Renderer};
use crate::mesh::{subdivide, subdivided_origins, Mesh, Refiner};
use crate::metric::Metric;
use crate::report::{
    Budget, MeshSize, RangeReport, RefineIteration, RefineReport, RefineVerdict, StillFailing, UniformLevel,
    ViewJudged, REFINE_SCHEMA,
};
use crate::scene::Scene;
use crate::study::observer::{JudgedStep, Observer};

mod adapt;
mod bound;
mod judge;
mod range;

use adapt::{adapt, judged, Adapted};
use judge::{judge, judge_view, Judgement, Reference, Tested};

pub use bound::BoundOptions;
pub(crate) use range::load;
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
        let origin = subdivided_origins(mesh, level);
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
    worst: Option<(range::Probe, range::Judged)>,
}

/// The loop, at fixed views or over a range.
fn run_loop(
    renderer: &Renderer,
    target: &RefineTarget,
    iterations: &mut Vec<RefineIteration>,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Ended, Error> {
    let mut refiner = Refiner::new(&target.mesh);
    let Some(declared) = &target.range else {
        let references: Vec<Reference> =
            target.views.iter().map(|v| Reference::of(renderer, &v.scene, &target.mesh)).collect::<Result<_, _>>()?;
        let refs: Vec<&Reference> = references.iter().collect();
        let adapted = adapt(renderer, &target.views, &refs, &mut refiner, iterations, options, observer)?;
        let (verdict, views) = (adapted.verdict, target.views.clone());
        return Ok(Ended { verdict, adapted, views, references, range: None, worst: None });
    };
    let r = range::refine_over_range(renderer, declared, &target.mesh, &mut refiner, iterations, options, observer)?;
    let (views, references) = r.refined.into_iter().map(|p| (p.view, p.reference)).unzip();
    Ok(Ended { verdict: r.verdict, adapted: r.adapted, views, references, range: Some(r.report), worst: Some(r.worst) })
}

/// The pictures: over a range, its worst view, then views `pictured` of the refined ones;
/// `before` is the original mesh judged in those views.
fn pictures(
    renderer: &Renderer,
    ended: &Ended,
    pictured: &[usize],
    before: &Judgement,
    original_mesh: Tested,
    options: &RefineOptions,
) -> Result<Vec<ViewPictures>, Error> {
    let mut pictures = Vec::new();
    if let Some((probe, judged)) = &ended.worst {
        let original = judge_view(renderer, &probe.view, &probe.reference, original_mesh, options)?.diff;
        pictures.push(ViewPictures {
            name: format!("worst view ({})", probe.view.name),
            before: original.error,
            after: judged.diff.error.clone(),
            render: judged.frame.clone(),
            triangle_ids: judged.ids.clone(),
        });
    }
    let after = &ended.adapted.judgement;
    for &k in pictured {
        pictures.push(ViewPictures {
            name: ended.views[k].name.clone(),
            before: before.diffs[k].error.clone(),
            after: after.diffs[k].error.clone(),
            render: after.frames[k].clone(),
            triangle_ids: after.ids[k].clone(),
        });
    }
    Ok(pictures)
}

/// Refines the target's mesh until Gouraud meets `options.budget` in every view (or, with
/// a declared range, in every view of the range) against Phong on the original mesh there.
/// The observer hears every mesh judged.
///
/// ```
/// use shading_study::study::{Silent, View};
/// use shading_study::{load_mesh, refine, Context, RefineOptions, RefineTarget, Renderer, Scene};
///
/// let (ctx, scene) = (Context::new()?, Scene::default()); // Suzanne, as the exercise draws it
/// let renderer = Renderer::new(&ctx)?;
/// let target = RefineTarget {
///     name: "suzanne".into(),
///     source: "the exercise".into(),
///     views: vec![View { name: "scene".into(), scene: scene.clone() }],
///     mesh: load_mesh(&scene)?,
///     range: None, // or the views a turning scene declares: every one must hold
/// };
/// let options = RefineOptions { max_uniform_level: 0, ..RefineOptions::default() }; // no uniform comparison
/// let refined = refine(&ctx, &renderer, &target, &options, &Silent)?;
/// assert!(refined.report.meets_budget, "{}", refined.report.verdict.name());
/// assert!(refined.mesh.vertex_count() > target.mesh.vertex_count());
/// # Ok::<(), shading_study::Error>(())
/// ```
pub fn refine(
    ctx: &Context,
    renderer: &Renderer,
    target: &RefineTarget,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Refinement, Error> {
    let started = Instant::now();
    let mut iterations = Vec::new();
    let ended = run_loop(renderer, target, &mut iterations, options, observer)?;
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
    let pictures = pictures(renderer, &ended, &pictured, &before, original_mesh, options)?;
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
        pictured: if target.range.is_some() { pictures.iter().map(|p| p.name.clone()).collect() } else { Vec::new() },
        statement: String::new(),
    };
    Ok(Refinement { report, mesh: ended.adapted.mesh, origin: ended.adapted.origin, pictures, refine_ms, uniform_ms })
}

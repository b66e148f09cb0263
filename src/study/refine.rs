//! Refinement where vertex lighting fails: render Gouraud on the current mesh, compare it
//! with the fixed reference (Phong on the original mesh), attribute each pixel that breaks
//! the budget to the triangle that drew it, split those triangles (conformingly, in
//! [`Refiner`]), and repeat until the budget holds or the vertex cap would be passed.

use std::time::Instant;

use image::{Rgb, RgbImage};

use crate::diff::{diff, heatmap_image, Compared, Diff, DiffOptions};
use crate::frame::Frame;
use crate::gpu::{Context, Renderer};
use crate::mesh::{subdivide, Mesh, Refiner};
use crate::report::{
    Budget, Failure, Measured, MeshSize, RefineIteration, RefineReport, UniformLevel, ViewJudged, REFINE_SCHEMA,
};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::study::tradeoff::{describe, failures};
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
            heatmap_scale: 0.25,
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

/// A view's pictures.
pub struct ViewPictures {
    /// The view's name.
    pub name: String,
    /// Gouraud on the original mesh against the reference, as a heatmap.
    pub before: RgbImage,
    /// Gouraud on the refined mesh against the reference.
    pub after: RgbImage,
    /// The Gouraud render on the refined mesh with its visible triangle edges drawn.
    pub wireframe: RgbImage,
}

/// What a refinement made.
pub struct Refinement {
    /// `refine.json`.
    pub report: RefineReport,
    /// The refined mesh.
    pub mesh: Mesh,
    /// Per view: heatmaps before and after, the wireframe.
    pub pictures: Vec<ViewPictures>,
    /// Wall time of the adaptive loop, ms.
    pub refine_ms: f64,
    /// Wall time of the uniform comparison, ms.
    pub uniform_ms: f64,
}

fn size(mesh: &Mesh) -> MeshSize {
    MeshSize { vertices: mesh.vertex_count() as u32, triangles: mesh.triangle_count() as u32 }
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
    references: &[Frame],
    mesh: &Mesh,
    options: &RefineOptions,
) -> Result<Judgement, Error> {
    let diff_options =
        DiffOptions { threshold: options.threshold, flip: false, compared: Compared::Both, ..DiffOptions::default() };
    let mut judgement = Judgement { frames: Vec::new(), diffs: Vec::new(), views: Vec::new() };
    for (view, reference) in views.iter().zip(references) {
        let prepared = renderer.prepare(&view.scene, mesh)?;
        let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
        let d = diff(reference, &gouraud, &diff_options, None)?;
        let measured = Measured::of(&d);
        let failures = failures(&measured, &options.budget);
        judgement.views.push(ViewJudged { view: view.name.clone(), measured, failures });
        judgement.frames.push(gouraud);
        judgement.diffs.push(d);
    }
    Ok(judgement)
}

/// The pixels of one view that break the budget: above the p99 limit (when p99 fails),
/// inside a reference highlight and above the highlight limit (when that fails), in a
/// highlight whose verdict the budget rejects, in a spurious highlight (when those fail).
fn breaking_pixels(d: &Diff, failures: &[Failure], budget: &Budget) -> Vec<bool> {
    let fails = |name: &str| failures.iter().any(|f| f.criterion == name);
    let analysis = d.highlights.as_ref();
    let verdict_fails = |region: &crate::diff::Region| match region.verdict {
        Some(crate::diff::Verdict::Missed) => fails("missed"),
        Some(crate::diff::Verdict::Attenuated) => fails("attenuated"),
        Some(crate::diff::Verdict::Distorted) => fails("distorted"),
        _ => false,
    };
    let rejected: Vec<bool> = analysis.map_or(Vec::new(), |a| a.highlights.regions.iter().map(verdict_fails).collect());
    let (p99, highlight, spurious) = (fails("p99"), fails("highlight_max"), fails("spurious"));
    (0..d.error.mask.len())
        .map(|i| {
            if !d.error.mask[i] {
                return false;
            }
            let e = f64::from(d.error.max_channel[i]);
            let region = analysis.map_or(0, |a| a.reference_labels[i]);
            let in_spurious = analysis.is_some_and(|a| a.spurious_labels[i] != 0);
            (p99 && e > budget.p99)
                || (region != 0 && ((highlight && e > budget.highlight_max) || rejected[region as usize - 1]))
                || (spurious && in_spurious)
        })
        .collect()
}

/// The Gouraud render with the visible edges of its triangles drawn, half white: pixels
/// whose triangle differs from the one right of or below them.
fn wireframe(frame: &Frame, ids: &[u32]) -> RgbImage {
    let (w, h) = (frame.width, frame.height);
    let rgb = frame.to_rgb8();
    let mut image = RgbImage::from_raw(w, h, rgb).expect("frame buffer matches its size");
    let at = |x: u32, y: u32| ids[(y * w + x) as usize];
    for y in 0..h {
        for x in 0..w {
            let id = at(x, y);
            if (x + 1 < w && at(x + 1, y) != id) || (y + 1 < h && at(x, y + 1) != id) {
                let Rgb(p) = *image.get_pixel(x, y);
                image.put_pixel(x, y, Rgb(p.map(|c| ((u16::from(c) + 255) / 2) as u8)));
            }
        }
    }
    image
}

/// Refines the target's mesh until Gouraud meets `options.budget` in every view against
/// Phong on the original mesh there. `progress` hears a line per mesh judged.
pub fn refine(
    ctx: &Context,
    renderer: &Renderer,
    target: &RefineTarget,
    options: &RefineOptions,
    progress: &dyn Fn(&str),
) -> Result<Refinement, Error> {
    let RefineTarget { name, source, views, mesh } = target;
    let started = Instant::now();
    let references: Vec<Frame> = views
        .iter()
        .map(|v| renderer.render(&renderer.prepare(&v.scene, mesh)?, ShadingModel::Phong))
        .collect::<Result<_, _>>()?;
    let mut refiner = Refiner::new(mesh);
    let mut iterations: Vec<RefineIteration> = Vec::new();
    let mut before: Vec<RgbImage> = Vec::new();
    let summary = |views: &[ViewJudged]| -> String {
        let failing: Vec<String> = views.iter().flat_map(|v| v.failures.iter().map(describe)).collect();
        if failing.is_empty() {
            "meets the budget".to_owned()
        } else {
            failing.join(", ")
        }
    };
    let (verdict, last_mesh, last) = loop {
        let conforming = refiner.conforming();
        let current = conforming.mesh;
        let judgement = judge(renderer, views, &references, &current, options)?;
        let k = iterations.len() as u32;
        progress(&format!(
            "iteration {k}: {} vertices, {} triangles: {}",
            current.vertex_count(),
            current.triangle_count(),
            summary(&judgement.views)
        ));
        if k == 0 {
            before = judgement.diffs.iter().map(|d| heatmap_image(&d.error, options.heatmap_scale as f32)).collect();
        }
        iterations.push(RefineIteration {
            iteration: k,
            mesh: size(&current),
            views: judgement.views.clone(),
            meets_budget: judgement.meets(),
            marked: 0,
        });
        if judgement.meets() {
            break ("meets the budget", current, judgement);
        }
        if k >= options.max_iterations {
            break ("iteration limit", current, judgement);
        }
        let mut marked = vec![false; refiner.leaf_count()];
        for ((view, d), judged) in views.iter().zip(&judgement.diffs).zip(&judgement.views) {
            let breaking = breaking_pixels(d, &judged.failures, &options.budget);
            let ids = renderer.triangle_ids(&view.scene, &current)?;
            for (&bad, &id) in breaking.iter().zip(&ids) {
                if bad && id != 0 {
                    marked[conforming.leaf[id as usize - 1] as usize] = true;
                }
            }
        }
        let count = marked.iter().filter(|&&m| m).count() as u32;
        if count == 0 {
            break ("nothing left to split", current, judgement);
        }
        let mut next = refiner.clone();
        next.split(&marked);
        if next.vertex_count() > options.max_vertices as usize {
            break ("vertex cap reached", current, judgement);
        }
        iterations.last_mut().expect("just pushed").marked = count;
        refiner = next;
    };
    let meets_budget = last.meets();
    let mut pictures = Vec::new();
    for (k, view) in views.iter().enumerate() {
        let ids = renderer.triangle_ids(&view.scene, &last_mesh)?;
        pictures.push(ViewPictures {
            name: view.name.clone(),
            before: before[k].clone(),
            after: heatmap_image(&last.diffs[k].error, options.heatmap_scale as f32),
            wireframe: wireframe(&last.frames[k], &ids),
        });
    }
    let refine_ms = started.elapsed().as_secs_f64() * 1e3;

    let started = Instant::now();
    // Level 0 is the original mesh, judged as the first round.
    let original = &iterations[0];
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
        let judgement = judge(renderer, views, &references, &subdivided, options)?;
        progress(&format!(
            "uniform subdivide {level}: {} vertices: {}",
            subdivided.vertex_count(),
            summary(&judgement.views)
        ));
        uniform.push(UniformLevel {
            subdivide: level,
            mesh: size(&subdivided),
            views: judgement.views.clone(),
            meets_budget: judgement.meets(),
        });
    }
    let uniform_ms = started.elapsed().as_secs_f64() * 1e3;
    let uniform_meeting = uniform.iter().find(|u| u.meets_budget).map(|u| u.subdivide);
    let compared = uniform.iter().find(|u| u.meets_budget).or(uniform.last()).expect("level 0 is always tried");
    let refined = size(&last_mesh);
    let vertex_ratio = f64::from(refined.vertices) / f64::from(compared.mesh.vertices.max(1));
    let rounds = iterations.len() - 1;
    let statement = match (meets_budget, uniform_meeting) {
        (true, Some(level)) => format!(
            "Gouraud meets the budget on the refined mesh after {rounds} rounds of splitting: {} vertices, {:.1} % of \
             the {} of the coarsest uniform subdivision that meets it (subdivide {level})",
            refined.vertices,
            100.0 * vertex_ratio,
            compared.mesh.vertices
        ),
        (true, None) => format!(
            "Gouraud meets the budget on the refined mesh after {rounds} rounds of splitting: {} vertices; no uniform \
             subdivision up to {} levels ({} vertices) does",
            refined.vertices, compared.subdivide, compared.mesh.vertices
        ),
        (false, _) => format!(
            "Gouraud does not meet the budget on the refined mesh ({verdict} after {rounds} rounds, {} vertices: {}); \
             uniform subdivision {}",
            refined.vertices,
            summary(&last.views),
            match uniform_meeting {
                Some(level) => format!("meets it at subdivide {level} ({} vertices)", compared.mesh.vertices),
                None => format!("meets it at no level up to {}", compared.subdivide),
            }
        ),
    };
    progress(&statement);
    let report = RefineReport {
        schema: REFINE_SCHEMA.to_owned(),
        name: name.clone(),
        source: source.clone(),
        adapter: ctx.report.clone(),
        budget: options.budget,
        max_vertices: options.max_vertices,
        views: views.iter().map(|v| v.name.clone()).collect(),
        original: size(mesh),
        iterations,
        verdict: verdict.to_owned(),
        meets_budget,
        refined,
        uniform,
        uniform_meeting,
        vertex_ratio,
        statement,
    };
    Ok(Refinement { report, mesh: last_mesh, pictures, refine_ms, uniform_ms })
}

//! A shading plan: for a scene of several objects, the cheapest shading of each object
//! that meets the budget on its own pixels — Gouraud as authored, Gouraud on the mesh
//! subdivided, Gouraud on the mesh refined where it fails, or Phong — then the plan drawn
//! as one image (each object with its own pipeline), judged against all-Phong and
//! measured against all-Phong and all-Gouraud.

use crate::diff::{diff, Compared, DiffOptions};
use crate::frame::Frame;
use crate::gpu::{Context, Renderer};
use crate::mesh::Mesh;
use crate::report::{
    Budget, Failure, Measured, ObjectPlan, PlanOption, PlanReport, PlanShading, PlanTiming, WholeImage, PLAN_SCHEMA,
};
use crate::scene::{Scene, MAX_SUBDIVIDE};
use crate::shading::ShadingModel;
use crate::study::refine::load;
use crate::study::{failures, refine, DeclaredViews, RefineOptions, RefineTarget, Silent, View};
use crate::Error;

/// Extra subdivision levels a plan tries for Gouraud unless told otherwise.
pub const DEFAULT_PLAN_LEVELS: u32 = 3;

/// Views of a scene's declared range (a grid over it) each option is judged in.
pub const PLAN_RANGE_VIEWS: usize = 8;

/// The views an option must hold in: with declared views, a grid over them (named as the
/// range names them), else the scene's own.
fn judged_views(scene: &Scene) -> Vec<(String, Scene)> {
    match &scene.views {
        Some(range) => {
            range.grid(PLAN_RANGE_VIEWS).iter().map(|point| (range.name_of(point), range.apply(scene, point))).collect()
        }
        None => vec![("scene".to_owned(), scene.clone())],
    }
}

/// One object's judgement over every view: the worst view's, by its share of the budget
/// (a failing view's share is above 1, a passing one's at most 1).
fn worst_view(judged: Vec<(Measured, Vec<Failure>)>, budget: &Budget) -> (Measured, Vec<Failure>) {
    judged.into_iter().max_by(|a, b| load(&a.0, budget).0.total_cmp(&load(&b.0, budget).0)).expect("at least one view")
}

/// A plan and its GPU times.
pub struct Planned {
    /// The deterministic part, for `summary.json` / `plan.json`.
    pub report: PlanReport,
    /// GPU times, for `timings.json`.
    pub timing: PlanTiming,
    /// The plan's image and the reference, for pictures.
    pub frames: (Frame, Frame),
    /// Each pixel's object + 1 (0: none).
    pub object_ids: Vec<u32>,
}

/// The scene with every object subdivided `extra` more levels (within the limit).
fn subdivided(scene: &Scene, extra: u32) -> Scene {
    let mut scene = scene.clone();
    scene.object.subdivide = (scene.object.subdivide + extra).min(MAX_SUBDIVIDE);
    for object in &mut scene.objects {
        object.subdivide = (object.subdivide + extra).min(MAX_SUBDIVIDE);
    }
    scene
}

/// Which object each pixel of `scene` shows (object + 1, 0 where nothing is drawn).
pub fn object_ids(renderer: &Renderer, scene: &Scene, mesh: &Mesh) -> Result<Vec<u32>, Error> {
    let parts = mesh.triangle_parts();
    let triangles = renderer.triangle_ids(scene, mesh)?;
    Ok(triangles.iter().map(|&t| if t == 0 { 0 } else { parts[(t - 1) as usize] + 1 }).collect())
}

/// Judged on the pixels both cover, as renders of different meshes of one surface are: a
/// subdivided mesh's edges can hand a silhouette pixel to a neighbouring object, which
/// counts as coverage mismatch rather than as that object's error.
fn judge(reference: &Frame, test: &Frame, budget: &Budget) -> Result<(Measured, Vec<crate::report::Failure>), Error> {
    let options = DiffOptions { flip: budget.needs_flip(), compared: Compared::Both, ..DiffOptions::default() };
    let d = diff(reference, test, &options, None)?;
    let measured = Measured::of(&d);
    let failed = failures(&measured, budget);
    Ok((measured, failed))
}

/// Plans `scene`: Gouraud at 0..=`levels` extra subdivision levels, Gouraud on the mesh
/// refined where it fails, and Phong for each object, each judged on the pixels the object
/// covers in the reference; the cheapest option by lighting evaluations that meets
/// `budget` is chosen (Phong, the reference itself, always does; a tie goes to the option
/// listed first). `rounds` interleaved repetitions measure the three images.
pub fn plan(
    ctx: &Context,
    renderer: &Renderer,
    name: &str,
    scene: &Scene,
    budget: &Budget,
    levels: u32,
    rounds: u32,
) -> Result<Planned, Error> {
    let mesh = crate::io::load_mesh(scene)?;
    let n = scene.object_count();
    let prepared = renderer.prepare(scene, &mesh)?;
    let reference = renderer.render(&prepared, ShadingModel::Phong)?;
    let ids = object_ids(renderer, scene, &mesh)?;
    let own = |frame: &Frame, ids: &[u32], k: usize| frame.masked(|i| ids[i] == k as u32 + 1);
    let pixels: Vec<u64> = (0..n).map(|k| ids.iter().filter(|&&id| id == k as u32 + 1).count() as u64).collect();
    let authored = mesh.part_vertex_counts();
    let mut options: Vec<Vec<PlanOption>> = vec![Vec::new(); n];
    let mut meshes: Vec<Mesh> = Vec::new();
    let mut all_gouraud = None;
    let views = judged_views(scene);
    // Each view's reference and object ids; the scene's own are those above.
    let references: Vec<(Frame, Vec<u32>)> = if scene.views.is_none() {
        vec![(reference.clone(), ids.clone())]
    } else {
        views
            .iter()
            .map(|(_, v)| {
                let frame = renderer.render(&renderer.prepare(v, &mesh)?, ShadingModel::Phong)?;
                Ok((frame, object_ids(renderer, v, &mesh)?))
            })
            .collect::<Result<_, Error>>()?
    };
    // Each object's judgement of a mesh over every view.
    let judge_in_views = |mesh: &Mesh, subdivide: u32| -> Result<Vec<(Measured, Vec<Failure>)>, Error> {
        let mut per_object: Vec<Vec<(Measured, Vec<Failure>)>> = vec![Vec::new(); n];
        for ((_, view), (reference, ids)) in views.iter().zip(&references) {
            let at = subdivided(view, subdivide);
            let gouraud = renderer.render(&renderer.prepare(&at, mesh)?, ShadingModel::Gouraud)?;
            let ids_at = object_ids(renderer, &at, mesh)?;
            for (k, judged) in per_object.iter_mut().enumerate() {
                judged.push(judge(&own(reference, ids, k), &own(&gouraud, &ids_at, k), budget)?);
            }
        }
        Ok(per_object.into_iter().map(|j| worst_view(j, budget)).collect())
    };
    for extra in 0..=levels {
        let at = subdivided(scene, extra);
        let mesh_at = if extra == 0 { mesh.clone() } else { crate::io::load_mesh(&at)? };
        let judged = judge_in_views(&mesh_at, extra)?;
        let vertices = mesh_at.part_vertex_counts();
        for (k, (measured, failed)) in judged.into_iter().enumerate() {
            options[k].push(PlanOption {
                shading: PlanShading::Gouraud { subdivide: extra },
                evaluations: vertices[k] as u64,
                measured,
                failures: failed,
            });
        }
        if extra == 0 {
            let gouraud = renderer.render(&prepared, ShadingModel::Gouraud)?;
            let (measured, failed) = judge(&reference, &gouraud, budget)?;
            let evaluations = authored.iter().map(|&v| v as u64).sum();
            all_gouraud = Some(WholeImage { evaluations, measured, failures: failed });
        }
        meshes.push(mesh_at);
        // More levels help nobody once every object meets the budget.
        if options.iter().all(|o| o.last().is_some_and(|o| o.failures.is_empty())) {
            break;
        }
    }
    // Refinement splits only where Gouraud breaks the budget, so each failing object gains
    // vertices where it fails and the others keep theirs; with declared views, over their
    // whole range.
    let target = RefineTarget {
        name: name.to_owned(),
        source: format!("plan {name}"),
        views: vec![View { name: "scene".to_owned(), scene: scene.clone() }],
        mesh: mesh.clone(),
        range: DeclaredViews::of_scene(scene),
    };
    let refine_options = RefineOptions { budget: *budget, max_uniform_level: 0, ..RefineOptions::default() };
    let refined = refine(ctx, renderer, &target, &refine_options, &Silent)?.mesh;
    let refined_judged = judge_in_views(&refined, 0)?;
    let refined_vertices = refined.part_vertex_counts();
    for (k, (measured, failed)) in refined_judged.into_iter().enumerate() {
        options[k].push(PlanOption {
            shading: PlanShading::GouraudRefined,
            evaluations: refined_vertices[k] as u64,
            measured,
            failures: failed,
        });
    }
    for k in 0..n {
        let (measured, failed) = judge(&own(&reference, &ids, k), &own(&reference, &ids, k), budget)?;
        options[k].push(PlanOption { shading: PlanShading::Phong, evaluations: pixels[k], measured, failures: failed });
    }
    let chosen: Vec<&PlanOption> = options
        .iter()
        .map(|o| {
            o.iter()
                .filter(|o| o.failures.is_empty())
                .min_by_key(|o| o.evaluations)
                .unwrap_or_else(|| o.last().expect("Phong is an option"))
        })
        .collect();
    // The plan's mesh: each object at its chosen level (Phong's as authored).
    let parts: Vec<Mesh> = chosen
        .iter()
        .enumerate()
        .map(|(k, o)| match o.shading {
            PlanShading::Gouraud { subdivide } => meshes[subdivide as usize].part(k),
            PlanShading::GouraudRefined => refined.part(k),
            PlanShading::Phong => meshes[0].part(k),
        })
        .collect();
    let plan_mesh = Mesh::concatenate(&parts);
    let plan_scene = {
        let mut s = scene.clone();
        for (k, o) in chosen.iter().enumerate() {
            let extra = match o.shading {
                PlanShading::Gouraud { subdivide } => subdivide,
                PlanShading::GouraudRefined | PlanShading::Phong => 0,
            };
            match s.objects.get_mut(k) {
                Some(object) => object.subdivide = (object.subdivide + extra).min(MAX_SUBDIVIDE),
                None => s.object.subdivide = (s.object.subdivide + extra).min(MAX_SUBDIVIDE),
            }
        }
        s
    };
    let models: Vec<ShadingModel> = chosen
        .iter()
        .map(|o| match o.shading {
            PlanShading::Gouraud { .. } | PlanShading::GouraudRefined => ShadingModel::Gouraud,
            PlanShading::Phong => ShadingModel::Phong,
        })
        .collect();
    let plan_prepared = renderer.prepare(&plan_scene, &plan_mesh)?;
    let plan_frame = renderer.render_plan(&plan_prepared, &models)?;
    // A pixel another object takes in the plan (its edges split differently) is coverage
    // the plan changed, not an error of either object's shading.
    let plan_ids = object_ids(renderer, &plan_scene, &plan_mesh)?;
    let same_object = reference.masked(|i| ids[i] == plan_ids[i]);
    let (measured, failed) = judge(&same_object, &plan_frame, budget)?;
    let plan_whole = WholeImage { evaluations: chosen.iter().map(|o| o.evaluations).sum(), measured, failures: failed };
    let (measured, failed) = judge(&reference, &reference, budget)?;
    let all_phong = WholeImage { evaluations: pixels.iter().sum(), measured, failures: failed };
    let names = scene.object_names();
    let objects = (0..n)
        .map(|k| ObjectPlan {
            name: names[k].clone(),
            notes: scene.objects.get(k).map_or(Vec::new(), |o| o.notes.clone()),
            vertices: authored[k] as u64,
            pixels: pixels[k],
            chosen: chosen[k].shading,
            options: options[k].clone(),
        })
        .collect();
    let measured = renderer.measure_plans(
        &[(&plan_prepared, models), (&prepared, vec![ShadingModel::Gouraud]), (&prepared, vec![ShadingModel::Phong])],
        rounds,
    )?;
    let time = |k: usize| measured.costs[k].gpu_time_ms.clone();
    Ok(Planned {
        report: PlanReport {
            schema: PLAN_SCHEMA.into(),
            name: name.to_owned(),
            objects,
            plan: plan_whole,
            all_gouraud: all_gouraud.expect("level 0 is judged"),
            all_phong,
            views: if scene.views.is_some() {
                views.iter().map(|(name, _)| name.clone()).collect()
            } else {
                Vec::new()
            },
            statement: String::new(),
        },
        timing: PlanTiming { name: name.to_owned(), plan_ms: time(0), all_gouraud_ms: time(1), all_phong_ms: time(2) },
        frames: (plan_frame, reference),
        object_ids: ids,
    })
}

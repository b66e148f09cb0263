//! A shading plan: for a scene of several objects, the cheapest shading of each object
//! that meets the budget on its own pixels — Gouraud as authored, Gouraud on the mesh
//! subdivided, Gouraud on the mesh refined where it fails, or Phong — then the plan drawn
//! as one image (each object with its own pipeline), judged against all-Phong and
//! measured against all-Phong and all-Gouraud.

use crate::diff::{diff, Compared, DiffOptions};
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::{Context, PreparedScene, Renderer};
use crate::mesh::Mesh;
use crate::report::{
    Budget, Failure, Measured, ObjectPlan, PlanOption, PlanReport, PlanShading, PlanTiming, WholeImage, PLAN_SCHEMA,
};
use crate::scene::{Scene, MAX_SUBDIVIDE};
use crate::shading::ShadingModel;
use crate::study::refine::load;
use crate::study::{failures, refine, tightest, DeclaredViews, RefineOptions, RefineTarget, Silent, View};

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

/// One view an option must hold in: Phong there (the reference), the object each pixel
/// shows, and Gouraud on the mesh as authored.
struct ViewFrames {
    reference: Frame,
    ids: Vec<u32>,
    authored: Frame,
}

/// How a plan judges an object's option: its pixels in the reference of every view it
/// must hold in, against the same pixels of the option's Gouraud render there.
struct Judging<'a> {
    renderer: &'a Renderer,
    budget: &'a Budget,
    views: Vec<(String, Scene)>,
    frames: Vec<ViewFrames>,
    objects: usize,
}

/// `frame`'s pixels of object `k` alone.
fn own(frame: &Frame, ids: &[u32], k: usize) -> Frame {
    frame.masked(|i| ids[i] == k as u32 + 1)
}

impl Judging<'_> {
    /// Each object's judgement of Gouraud renders, one per view with the object each of
    /// its pixels shows, the worst view deciding.
    fn judged(&self, gouraud: &[(&Frame, &[u32])]) -> Result<Vec<(Measured, Vec<Failure>)>, Error> {
        let mut per_object: Vec<Vec<(Measured, Vec<Failure>)>> = vec![Vec::new(); self.objects];
        for (view, (frame, ids_at)) in self.frames.iter().zip(gouraud) {
            for (k, judged) in per_object.iter_mut().enumerate() {
                judged.push(judge(&own(&view.reference, &view.ids, k), &own(frame, ids_at, k), self.budget)?);
            }
        }
        Ok(per_object.into_iter().map(|j| worst_view(j, self.budget)).collect())
    }

    /// Each object's judgement of Gouraud on `mesh` (the scene subdivided `subdivide` more
    /// levels); the mesh as authored was drawn with the references.
    fn in_views(&self, mesh: &Mesh, subdivide: u32) -> Result<Vec<(Measured, Vec<Failure>)>, Error> {
        let mut drawn = Vec::new();
        for (_, view) in &self.views {
            let at = subdivided(view, subdivide);
            let gouraud = self.renderer.render(&self.renderer.prepare(&at, mesh)?, ShadingModel::Gouraud)?;
            drawn.push((gouraud, object_ids(self.renderer, &at, mesh)?));
        }
        self.judged(&drawn.iter().map(|(f, ids)| (f, ids.as_slice())).collect::<Vec<_>>())
    }

    /// Each object's judgement of Gouraud on the mesh as authored.
    fn as_authored(&self) -> Result<Vec<(Measured, Vec<Failure>)>, Error> {
        self.judged(&self.frames.iter().map(|v| (&v.authored, v.ids.as_slice())).collect::<Vec<_>>())
    }

    /// Each object's option of `shading`, judged as `judged`, on a mesh of `vertices` per
    /// object.
    fn options(
        &self,
        judged: Vec<(Measured, Vec<Failure>)>,
        vertices: Vec<usize>,
        shading: PlanShading,
    ) -> Vec<PlanOption> {
        judged
            .into_iter()
            .zip(vertices)
            .map(|((measured, failed), vertices)| PlanOption {
                tightest: tightest(&measured, self.budget),
                shading,
                evaluations: vertices as u64,
                measured,
                failures: failed,
            })
            .collect()
    }
}

/// The frames of every view in `views`: the scene's own where it declares none (its
/// reference and ids already drawn: `own`, with `prepared`).
fn view_frames(
    renderer: &Renderer,
    scene: &Scene,
    mesh: &Mesh,
    views: &[(String, Scene)],
    own: (&PreparedScene, &Frame, &[u32]),
) -> Result<Vec<ViewFrames>, Error> {
    if scene.views.is_none() {
        let authored = renderer.render(own.0, ShadingModel::Gouraud)?;
        return Ok(vec![ViewFrames { reference: own.1.clone(), ids: own.2.to_vec(), authored }]);
    }
    views
        .iter()
        .map(|(_, v)| {
            let prepared = renderer.prepare(v, mesh)?;
            Ok(ViewFrames {
                reference: renderer.render(&prepared, ShadingModel::Phong)?,
                authored: renderer.render(&prepared, ShadingModel::Gouraud)?,
                ids: object_ids(renderer, v, mesh)?,
            })
        })
        .collect()
}

/// The plan drawn as one image: each object's chosen mesh (Phong's as authored, the
/// others already subdivided or refined, so the scene is drawn as it is) and its model.
fn plan_drawing(chosen: &[&PlanOption], meshes: &[Mesh], refined: &Mesh) -> (Mesh, Vec<ShadingModel>) {
    let parts: Vec<Mesh> = chosen
        .iter()
        .enumerate()
        .map(|(k, o)| match o.shading {
            PlanShading::Gouraud { subdivide } => meshes[subdivide as usize].part(k),
            PlanShading::GouraudRefined => refined.part(k),
            PlanShading::Phong => meshes[0].part(k),
        })
        .collect();
    let models = chosen
        .iter()
        .map(|o| match o.shading {
            PlanShading::Gouraud { .. } | PlanShading::GouraudRefined => ShadingModel::Gouraud,
            PlanShading::Phong => ShadingModel::Phong,
        })
        .collect();
    (Mesh::concatenate(&parts), models)
}

/// The mesh refined where Gouraud breaks the budget, so each failing object gains
/// vertices where it fails and the others keep theirs; with declared views, over their
/// whole range.
fn refined_mesh(
    ctx: &Context,
    renderer: &Renderer,
    name: &str,
    scene: &Scene,
    mesh: &Mesh,
    budget: &Budget,
) -> Result<Mesh, Error> {
    let target = RefineTarget {
        name: name.to_owned(),
        source: format!("plan {name}"),
        views: vec![View { name: "scene".to_owned(), scene: scene.clone() }],
        mesh: mesh.clone(),
        range: DeclaredViews::of_scene(scene),
    };
    let options = RefineOptions { budget: *budget, max_uniform_level: 0, ..RefineOptions::default() };
    Ok(refine(ctx, renderer, &target, &options, &Silent)?.mesh)
}

/// `test` judged as one image against `reference`.
fn whole_image(reference: &Frame, test: &Frame, evaluations: u64, budget: &Budget) -> Result<WholeImage, Error> {
    let (measured, failures) = judge(reference, test, budget)?;
    Ok(WholeImage { evaluations, measured, failures })
}

/// An object's Phong option: its own pixels of the reference, judged against themselves.
fn phong_option(pixels_of: &Frame, pixels: u64, budget: &Budget) -> Result<PlanOption, Error> {
    let (measured, failures) = judge(pixels_of, pixels_of, budget)?;
    Ok(PlanOption {
        shading: PlanShading::Phong,
        evaluations: pixels,
        tightest: tightest(&measured, budget),
        measured,
        failures,
    })
}

/// Each object's Gouraud options at 0, 1, … extra levels, stopping once every object
/// meets the budget, with the mesh of each level.
fn gouraud_options(
    judging: &Judging,
    scene: &Scene,
    mesh: &Mesh,
    levels: u32,
) -> Result<(Vec<Vec<PlanOption>>, Vec<Mesh>), Error> {
    let mut options: Vec<Vec<PlanOption>> = vec![Vec::new(); judging.objects];
    let mut meshes: Vec<Mesh> = Vec::new();
    for extra in 0..=levels {
        let (mesh_at, judged) = if extra == 0 {
            (mesh.clone(), judging.as_authored()?)
        } else {
            let at = crate::load::load_mesh(&subdivided(scene, extra))?;
            let judged = judging.in_views(&at, extra)?;
            (at, judged)
        };
        let shading = PlanShading::Gouraud { subdivide: extra };
        for (k, option) in judging.options(judged, mesh_at.part_vertex_counts(), shading).into_iter().enumerate() {
            options[k].push(option);
        }
        meshes.push(mesh_at);
        // More levels help nobody once every object meets the budget.
        if options.iter().all(|o| o.last().is_some_and(|o| o.failures.is_empty())) {
            break;
        }
    }
    Ok((options, meshes))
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
    let mesh = crate::load::load_mesh(scene)?;
    let n = scene.object_count();
    let prepared = renderer.prepare(scene, &mesh)?;
    let reference = renderer.render(&prepared, ShadingModel::Phong)?;
    let ids = object_ids(renderer, scene, &mesh)?;
    let pixels: Vec<u64> = (0..n).map(|k| ids.iter().filter(|&&id| id == k as u32 + 1).count() as u64).collect();
    let views = judged_views(scene);
    let frames = view_frames(renderer, scene, &mesh, &views, (&prepared, &reference, &ids))?;
    let judging = Judging { renderer, budget, views, frames, objects: n };
    let (mut options, meshes) = gouraud_options(&judging, scene, &mesh, levels)?;
    let refined = refined_mesh(ctx, renderer, name, scene, &mesh, budget)?;
    let judged = judging.in_views(&refined, 0)?;
    let refined_options = judging.options(judged, refined.part_vertex_counts(), PlanShading::GouraudRefined);
    for (k, option) in refined_options.into_iter().enumerate() {
        options[k].push(option);
    }
    for (k, object_options) in options.iter_mut().enumerate() {
        object_options.push(phong_option(&own(&reference, &ids, k), pixels[k], budget)?);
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
    let (plan_mesh, models) = plan_drawing(&chosen, &meshes, &refined);
    let plan_prepared = renderer.prepare(scene, &plan_mesh)?;
    let plan_frame = renderer.render_plan(&plan_prepared, &models)?;
    // A pixel another object takes in the plan (its edges split differently) is coverage
    // the plan changed, not an error of either object's shading.
    let plan_ids = object_ids(renderer, scene, &plan_mesh)?;
    let same_object = reference.masked(|i| ids[i] == plan_ids[i]);
    let evaluations = chosen.iter().map(|o| o.evaluations).sum();
    let plan_whole = whole_image(&same_object, &plan_frame, evaluations, budget)?;
    // In its own view the scene's Gouraud is the first judged view's where it declares
    // none.
    let own_view;
    let gouraud = match scene.views {
        None => &judging.frames[0].authored,
        Some(_) => {
            own_view = renderer.render(&prepared, ShadingModel::Gouraud)?;
            &own_view
        }
    };
    let authored = mesh.part_vertex_counts();
    let all_gouraud = whole_image(&reference, gouraud, authored.iter().map(|&v| v as u64).sum(), budget)?;
    let all_phong = whole_image(&reference, &reference, pixels.iter().sum(), budget)?;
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
    let views =
        if scene.views.is_some() { judging.views.iter().map(|(name, _)| name.clone()).collect() } else { Vec::new() };
    Ok(Planned {
        report: PlanReport {
            schema: PLAN_SCHEMA.into(),
            name: name.to_owned(),
            objects,
            plan: plan_whole,
            all_gouraud,
            all_phong,
            views,
            statement: String::new(),
        },
        timing: PlanTiming { name: name.to_owned(), plan_ms: time(0), all_gouraud_ms: time(1), all_phong_ms: time(2) },
        frames: (plan_frame, reference),
        object_ids: ids,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10×10 frame of a grey object where `covered` says, the background (black) elsewhere.
    fn grey(covered: impl Fn(usize) -> bool) -> Frame {
        let color = (0..100).map(|i| if covered(i) { [0.5, 0.5, 0.5, 1.0] } else { [0.0; 4] }).collect();
        Frame { width: 10, height: 10, color, terms: None }
    }

    #[test]
    fn an_option_is_judged_on_the_pixels_both_frames_cover() {
        // The option shades every pixel it covers exactly as the reference does, but leaves
        // 3 of the object's 100 pixels to the background (a split edge's silhouette). Those
        // 3 are coverage mismatch (3 %), not shading error: over the pixels both cover, the
        // error is 0. Judged on the pixels either covers, the 3 would be 0.5 off, past p99.
        let reference = grey(|_| true);
        let option = grey(|i| !(i == 0 || i == 9 || i == 90));
        let (measured, _) = judge(&reference, &option, &Budget::default()).unwrap();
        assert_eq!((measured.p99, measured.max), (0.0, 0.0));
        assert!((measured.coverage_mismatch - 0.03).abs() < 1e-12, "{}", measured.coverage_mismatch);
    }
}

//! Writing what the commands produce, each file where the layout says, atomically.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use crate::asset::{to_glb, GlbObject};
use crate::error::Error;
use crate::io::{copy_atomic, create_dir, remove_if_present, write_atomic, write_png, IoError};
use crate::layout::{is_inside, CaseLayout, DiffLayout, RefineLayout, RunLayout};
use crate::mesh::Mesh;
use crate::pictured::Shown;
use crate::presentation::{filmstrips, findings, images, index, object_map, plots, refine_pictures, DiffImages};
use crate::report::{to_json, DiffReport, ShardReport, StabilityReport, Stages};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::study::{CaseArtifacts, Refinement, SuiteOutcome};

/// `path` if it lies inside the run's folder: the second line of defence behind the
/// suite's name rule, so no name, however it got there, writes elsewhere.
pub fn inside<'a>(layout: &RunLayout, path: &'a Path) -> Result<&'a Path, Error> {
    if is_inside(layout.root(), path) {
        Ok(path)
    } else {
        Err(Error::Input(format!(
            "{}: outside the output folder {}; a sweep, case or refinement name must be one plain name",
            path.display(),
            layout.root().display()
        )))
    }
}

/// Writes a diff's report and pictures: `diff.json`, `heatmap.png`, `composite.png` and,
/// when the inputs had terms, `highlights.png`. A picture not written (all of them without
/// `images`) is removed where an earlier diff left it: it would not show this one.
pub fn write_diff_outputs(
    layout: &DiffLayout,
    report: &DiffReport,
    images: Option<&DiffImages>,
) -> Result<(), IoError> {
    create_dir(layout.dir())?;
    let pictures = [
        (layout.heatmap(), images.map(|i| &i.heatmap)),
        (layout.highlights(), images.and_then(|i| i.highlights.as_ref())),
        (layout.composite(), images.map(|i| &i.composite)),
    ];
    let mut written = Vec::new();
    for (path, image) in pictures {
        match image {
            Some(image) => written.push((path, image)),
            None => remove_if_present(&path)?,
        }
    }
    // Encoding dominates writing: the pictures are encoded in parallel, while the report is
    // written.
    let (report, pictures) = rayon::join(
        || write_atomic(&layout.report(), to_json(report).as_bytes()),
        || written.par_iter().try_for_each(|(path, image)| write_png(path, image)),
    );
    report.and(pictures)
}

/// Writes each model's render into the layout's folder.
pub fn write_renders(case: &CaseLayout, frames: &[(ShadingModel, &Shown)]) -> Result<(), IoError> {
    create_dir(case.dir())?;
    for (model, frame) in frames {
        write_png(&case.render(*model), &frame.image)?;
    }
    Ok(())
}

/// A case's renders, its diff's report and pictures (drawn on 0..`scale`); fills the
/// stages' picture and write times.
pub fn write_case(layout: &RunLayout, case: &CaseArtifacts, scale: f64, stages: &mut Stages) -> Result<(), Error> {
    let start = Instant::now();
    let pictures = images(case.diff, case.phong, case.gouraud, scale, ["gouraud", "phong"]);
    stages.images_ms = start.elapsed().as_secs_f64() * 1e3;
    let start = Instant::now();
    let files = layout.case(case.id);
    inside(layout, files.dir())?;
    write_renders(&files, &[(ShadingModel::Gouraud, case.gouraud), (ShadingModel::Phong, case.phong)])?;
    write_diff_outputs(&files.diff(), case.report, Some(&pictures))?;
    if let Some((names, ids)) = case.objects {
        let (width, height) = case.phong.image.dimensions();
        write_png(&files.objects(), &object_map(names, ids, width, height))?;
    }
    stages.write_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(())
}

/// A refinement's files: refined.obj, refined.glb, refine.json and each view's pictures
/// (heatmaps on 0..`scale`). For a scene of several objects (`scene`, the first view's)
/// refined.glb has each object its own node and refined.obj is in world space.
pub fn write_refinement(
    layout: &RefineLayout,
    refinement: &Refinement,
    scene: &Scene,
    scale: f64,
) -> Result<(), IoError> {
    create_dir(layout.dir())?;
    let report = &refinement.report;
    let comment = format!(
        "shading-study refine: {}\n{} vertices, {} triangles",
        report.source, report.refined.vertices, report.refined.triangles
    );
    let names = scene.object_names();
    let parts: Vec<(Mesh, Scene)> =
        (0..scene.object_count()).map(|k| (refinement.mesh.part(k), scene.object_scene(k))).collect();
    let objects: Vec<GlbObject> = parts
        .iter()
        .zip(&names)
        .map(|((mesh, own), name)| GlbObject { name, mesh, matrix: own.model_matrix(), material: &own.material })
        .collect();
    write_atomic(&layout.glb(), &to_glb(&objects, "shading-study refine"))?;
    if scene.objects.is_empty() {
        write_atomic(&layout.mesh(), crate::mesh::to_obj(&refinement.mesh, &comment).as_bytes())?;
    } else {
        let world: Vec<Mesh> = parts.iter().map(|(mesh, own)| in_world(mesh, own.model_matrix())).collect();
        write_atomic(&layout.mesh(), crate::mesh::to_obj(&Mesh::concatenate(&world), &comment).as_bytes())?;
    }
    write_atomic(&layout.report(), to_json(report).as_bytes())?;
    let views = refinement.pictures.len();
    for (k, view) in refinement.pictures.iter().enumerate() {
        let pictures = refine_pictures(view, scale);
        write_png(&layout.heatmap_before(k, views), &pictures.before)?;
        write_png(&layout.heatmap_after(k, views), &pictures.after)?;
        write_png(&layout.wireframe(k, views), &pictures.wireframe)?;
    }
    Ok(())
}

/// `mesh` placed by `matrix`: positions moved, normals by the inverse transpose, unit.
fn in_world(mesh: &Mesh, matrix: glam::DMat4) -> Mesh {
    let mut out = mesh.clone();
    out.parts.clear();
    // Renormalizing would move the normals by an ulp where nothing moves them.
    if matrix == glam::DMat4::IDENTITY {
        return out;
    }
    let normal = glam::DMat3::from_mat4(matrix).inverse().transpose();
    for p in &mut out.positions {
        *p = matrix.transform_point3(glam::Vec3::from(*p).as_dvec3()).as_vec3().to_array();
    }
    for n in &mut out.normals {
        *n = (normal * glam::Vec3::from(*n).as_dvec3()).normalize_or_zero().as_vec3().to_array();
    }
    out
}

/// A shard's own files beside its cases: `thumbnails.bin`, then `shard.json`, last, so
/// a shard that stopped early has none and `merge` calls it missing.
pub fn write_shard(
    layout: &RunLayout,
    report: &ShardReport,
    thumbnails: &[Option<crate::study::Thumbnails>],
) -> Result<(), Error> {
    write_atomic(&layout.thumbnails(), &crate::study::thumbnails_to_bytes(thumbnails))?;
    write_atomic(&layout.shard_report(), to_json(report).as_bytes())?;
    Ok(())
}

/// A suite run's own files beside its cases: summary.json, timings.json, the plots and
/// filmstrips, index.html, the figures and FINDINGS.md.
pub fn write_run(layout: &RunLayout, outcome: &SuiteOutcome, stability: &StabilityReport) -> Result<(), Error> {
    let (summary, timings) = (&outcome.summary, &outcome.timings);
    write_atomic(&layout.summary(), to_json(summary).as_bytes())?;
    write_atomic(&layout.timings(), to_json(timings).as_bytes())?;
    let mut figures: Vec<(String, image::RgbImage)> =
        plots(summary, timings).into_iter().map(|p| (p.file, p.image)).collect();
    let strips = filmstrips(summary, &outcome.thumbnails);
    figures.extend(strips.into_iter().map(|f| (f.file, f.image)));
    if !figures.is_empty() {
        create_dir(&layout.plots())?;
    }
    for (file, image) in &figures {
        write_png(inside(layout, &layout.plot(file))?, image)?;
    }
    let files: Vec<String> = figures.into_iter().map(|(file, _)| file).collect();
    write_atomic(&layout.page(), index(summary, timings, &files).as_bytes())?;
    // FINDINGS.md links figures/…, beside it here and in reports/ where its copy is kept.
    if let Some(exercise) = summary.cases.iter().find(|c| c.sweep == "exercise" && c.ran()) {
        create_dir(&layout.figures())?;
        let composite = layout.case(&exercise.id).diff().composite();
        copy_atomic(inside(layout, &composite)?, &layout.exercise_figure())?;
    }
    for r in &summary.refinements {
        let wireframe = layout.refinement(&r.name).wireframe(0, r.pictured_views().len());
        create_dir(&layout.figures())?;
        copy_atomic(inside(layout, &wireframe)?, inside(layout, &layout.wireframe_figure(&r.name))?)?;
    }
    let text = findings(summary, timings, stability);
    write_atomic(&layout.findings(), text.as_bytes())?;
    Ok(())
}

/// A plan's three images: the plan, all-Phong and which object each pixel shows.
pub(crate) fn write_plan_images(
    files: &crate::layout::PlanLayout,
    planned: &crate::study::Planned,
    scene: &crate::scene::Scene,
) -> Result<(), Error> {
    crate::io::write_frame_png(&files.image(), &planned.frames.0)?;
    crate::io::write_frame_png(&files.reference(), &planned.frames.1)?;
    let (width, height) = (planned.frames.1.width, planned.frames.1.height);
    let map = crate::presentation::object_map(&scene.object_names(), &planned.object_ids, width, height);
    crate::io::write_png(&files.objects(), &map)?;
    Ok(())
}

//! `render`: one scene drawn with one or both models into PNGs.

use std::path::Path;

use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::{Context, Renderer};
use crate::jobs::inputs::load_scene_and_mesh;
use crate::jobs::progress::Progress;
use crate::jobs::within;
use crate::jobs::write::write_renders;
use crate::layout::CaseLayout;
use crate::pictured::Shown;
use crate::shading::ShadingModel;

/// Renders the scene file with each model into `out` (`gouraud.png`, `phong.png`).
pub fn render_scene(scene: &Path, models: &[ShadingModel], out: &Path, progress: &dyn Progress) -> Result<(), Error> {
    // Bad input is reported before the GPU is opened: it needs no driver to diagnose.
    let loaded = load_scene_and_mesh(scene, progress)?;
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    let file = loaded.path.display().to_string();
    loaded.scene.check_image_limit(&file, ctx.max_image_dimension(), &ctx.report.name)?;
    if let Some(available) = crate::io::available_memory() {
        loaded.scene.check_memory(&file, available, true)?;
    }
    let prepared = within(renderer.prepare(&loaded.scene, &loaded.mesh), || file.clone())?;
    let frames: Vec<(ShadingModel, Frame)> = models
        .iter()
        .map(|&model| Ok((model, within(renderer.render(&prepared, model), || format!("{file}: {model}"))?)))
        .collect::<Result<_, Error>>()?;
    let shown: Vec<(ShadingModel, Shown)> = frames.iter().map(|(m, f)| (*m, Shown::of(f))).collect();
    let borrowed: Vec<(ShadingModel, &Shown)> = shown.iter().map(|(m, f)| (*m, f)).collect();
    Ok(write_renders(&CaseLayout::at(out), &borrowed)?)
}

//! Judging a mesh against the references: Gouraud on it in each view, diffed against
//! Phong on the original mesh there, on the pixels where both show the same surface.

use crate::diff::{diff, Compared, Diff, DiffOptions};
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::Renderer;
use crate::mesh::Mesh;
use crate::report::{Measured, ViewJudged};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::study::answer::failures;

use super::{RefineOptions, View};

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

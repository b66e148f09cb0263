//! A suite's libraries of glTF assets: each asset a plan of the suite, and each library's
//! table built from those plans' reports.

use std::path::Path;

use serde_json::Value;

use super::suite::{LibrarySpec, PlanSpec, SceneSource};
use crate::report::{AssetRow, LibraryReport, PlanReport, PlanShading, ShadingCounts, SkippedAsset, WorstObject};

/// A library as listed and checked: its assets (path, plan name) in order, and the ones
/// left out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LibraryListing {
    /// The library's name.
    pub name: String,
    /// Each asset studied: its path from the suite's folder and its plan's name.
    pub assets: Vec<(String, String)>,
    /// The assets left out, and why.
    pub skipped: Vec<SkippedAsset>,
}

/// The plan name of `asset` in `library`: `<library>-<file stem>`, under the rule of
/// every name (it becomes a folder).
pub fn asset_plan_name(library: &str, asset: &str) -> Result<String, String> {
    let stem = Path::new(asset).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = format!("{library}-{stem}");
    super::check_name(&name).map_err(|m| format!("its plan's name: {m}; rename the file"))?;
    Ok(name)
}

/// The plan of one asset: the library's scene with `gltf` the asset.
pub fn asset_plan(library: &LibrarySpec, asset: &str, name: String) -> PlanSpec {
    let mut scene = library.scene.clone();
    scene.insert("gltf".into(), Value::String(asset.to_owned()));
    PlanSpec { name, scene: SceneSource::Inline(scene), levels: library.levels }
}

/// Each library's table from the plans run: a row for every asset whose plan is among
/// `plans` (a shard holds some), in the library's order.
pub fn library_tables(listings: &[LibraryListing], plans: &[PlanReport]) -> Vec<LibraryReport> {
    listings
        .iter()
        .map(|listing| LibraryReport {
            name: listing.name.clone(),
            assets: listing
                .assets
                .iter()
                .filter_map(|(asset, plan)| Some(asset_row(asset, plans.iter().find(|p| &p.name == plan)?)))
                .collect(),
            skipped: listing.skipped.clone(),
        })
        .collect()
}

/// One asset's row from its plan.
pub fn asset_row(asset: &str, plan: &PlanReport) -> AssetRow {
    let mut shading = ShadingCounts::default();
    for o in &plan.objects {
        match o.chosen {
            PlanShading::Gouraud { subdivide: 0 } => shading.gouraud += 1,
            PlanShading::Gouraud { .. } => shading.subdivided += 1,
            PlanShading::GouraudRefined => shading.refined += 1,
            PlanShading::Phong => shading.phong += 1,
        }
    }
    // Gouraud as authored is every object's first option.
    let as_authored = |o: &crate::report::ObjectPlan| {
        o.options.iter().find(|p| p.shading == PlanShading::Gouraud { subdivide: 0 }).map(|p| p.measured.highlight_max)
    };
    let mut worst: Option<WorstObject> = None;
    for o in &plan.objects {
        if let Some(error) = as_authored(o) {
            if worst.as_ref().is_none_or(|w| error > w.highlight_max) {
                worst = Some(WorstObject { name: o.name.clone(), highlight_max: error, chosen: o.chosen });
            }
        }
    }
    let (evaluations, all_phong) = (plan.plan.evaluations, plan.all_phong.evaluations);
    AssetRow {
        asset: asset.to_owned(),
        plan: plan.name.clone(),
        objects: plan.objects.len(),
        shading,
        evaluations,
        all_phong_evaluations: all_phong,
        cost_ratio: (all_phong > 0).then(|| evaluations as f64 / all_phong as f64),
        meets_budget: plan.plan.failures.is_empty(),
        worst_object: worst,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{Measured, ObjectPlan, PlanOption, WholeImage, PLAN_SCHEMA};

    /// An object whose plan chose `chosen`, with `highlight_max` per vertex as authored.
    fn object(name: &str, chosen: PlanShading, highlight_max: f64) -> ObjectPlan {
        let option = |shading, highlight_max| PlanOption {
            shading,
            evaluations: 10,
            measured: Measured { highlight_max, ..Measured::exact() },
            failures: vec![],
            tightest: None,
        };
        ObjectPlan {
            name: name.into(),
            notes: vec![],
            vertices: 10,
            pixels: 100,
            options: vec![
                option(PlanShading::Gouraud { subdivide: 0 }, highlight_max),
                option(PlanShading::Phong, 0.0),
            ],
            chosen,
        }
    }

    fn plan(objects: Vec<ObjectPlan>, evaluations: u64, all_phong: u64) -> PlanReport {
        let image = |evaluations| WholeImage { evaluations, measured: Measured::exact(), failures: vec![] };
        PlanReport {
            schema: PLAN_SCHEMA.into(),
            name: "lib-a".into(),
            objects,
            plan: image(evaluations),
            all_gouraud: image(1),
            all_phong: image(all_phong),
            views: vec![],
            statement: String::new(),
        }
    }

    #[test]
    fn an_assets_row_counts_each_shading_and_names_the_first_of_its_worst_objects() {
        let objects = vec![
            object("a", PlanShading::Gouraud { subdivide: 0 }, 0.01),
            object("b", PlanShading::Gouraud { subdivide: 2 }, 0.2),
            object("c", PlanShading::GouraudRefined, 0.2),
            object("d", PlanShading::GouraudRefined, 0.1),
            object("e", PlanShading::Phong, 0.05),
        ];
        let row = asset_row("lib/a.glb", &plan(objects, 300, 1200));
        assert_eq!(row.shading, ShadingCounts { gouraud: 1, subdivided: 1, refined: 2, phong: 1 });
        assert_eq!((row.objects, row.evaluations, row.all_phong_evaluations), (5, 300, 1200));
        assert_eq!(row.cost_ratio, Some(0.25));
        // b and c tie at 0.2, the largest: b comes first in the scene.
        let worst = row.worst_object.unwrap();
        assert_eq!(
            (worst.name.as_str(), worst.highlight_max, worst.chosen),
            ("b", 0.2, PlanShading::Gouraud { subdivide: 2 })
        );
        // Errors growing in scene order: the last is the worst.
        let rising = vec![object("x", PlanShading::Phong, 0.1), object("y", PlanShading::Phong, 0.3)];
        assert_eq!(asset_row("lib/b.glb", &plan(rising, 1, 2)).worst_object.unwrap().name, "y");
    }

    #[test]
    fn an_asset_that_covers_no_pixel_has_no_cost_ratio() {
        let row = asset_row("lib/a.glb", &plan(vec![object("a", PlanShading::Phong, 0.0)], 0, 0));
        assert_eq!(row.cost_ratio, None);
        assert_eq!(asset_row("lib/a.glb", &plan(vec![], 1, 1)).cost_ratio, Some(1.0));
    }
}

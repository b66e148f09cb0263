//! A suite's libraries of glTF assets as input: each library's files listed, every asset
//! read and checked before any work, each good one a plan of the suite.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::jobs::inputs::LoadedSuite;
use crate::report::SkippedAsset;
use crate::scene::Scene;
use crate::study::{LibraryListing, LibrarySpec, PlanSpec};

impl LoadedSuite {
    /// Lists each library's assets and reads and checks every one before any work, each
    /// good one becoming a plan of the suite. The bad ones are refused together, or, with
    /// `skip_bad` (or the library's own), left out and listed in its table.
    pub fn with_libraries(mut self, skip_bad: bool) -> Result<LoadedSuite, Error> {
        let base = self.path.parent().unwrap_or(Path::new("")).to_owned();
        let mut bad = Vec::new();
        let libraries = self.suite.libraries.clone();
        for (k, library) in libraries.iter().enumerate() {
            let assets = list_assets(&base, &library.assets)
                .map_err(|m| Error::Input(format!("{}: libraries[{k}].assets: {m}", self.path.display())))?;
            let mut listing = LibraryListing { name: library.name.clone(), ..LibraryListing::default() };
            for asset in assets {
                match self.checked_asset(library, &asset) {
                    Ok((spec, scene)) => {
                        listing.assets.push((asset, spec.name.clone()));
                        self.library_scenes.insert(spec.name.clone(), scene);
                        self.suite.plans.push(spec);
                    }
                    Err(reason) => {
                        // Paths from the suite's folder, so the table reads the same wherever it runs from.
                        let reason = match base.to_str() {
                            Some(dir) if !dir.is_empty() => reason.replace(&format!("{dir}/"), ""),
                            _ => reason,
                        };
                        let reason = if reason.starts_with(&asset) { reason } else { format!("{asset}: {reason}") };
                        if skip_bad || library.skip_bad {
                            listing.skipped.push(SkippedAsset { asset, reason });
                        } else {
                            bad.push(reason);
                        }
                    }
                }
            }
            self.libraries.push(listing);
        }
        if !bad.is_empty() {
            // One line, as every refusal: each asset then what is wrong with it.
            return Err(Error::Input(format!(
                "{}: {} of the libraries' assets cannot be studied: {}; fix them, or run with --skip-bad to study \
                 the others and list these",
                self.path.display(),
                bad.len(),
                bad.join("; ")
            )));
        }
        Ok(self)
    }

    /// One asset as a plan of the suite, with its scene built and its meshes read.
    fn checked_asset(&self, library: &LibrarySpec, asset: &str) -> Result<(PlanSpec, Scene), String> {
        let name = crate::study::asset_plan_name(&library.name, asset)?;
        if self.suite.plans.iter().any(|p| p.name == name) {
            return Err(format!(
                "its plan's name `{name}` is taken (by an asset of the same file stem or a plan of the suite); rename one"
            ));
        }
        let spec = crate::study::asset_plan(library, asset, name);
        let scene = self.suite.plan_scene(&spec, &self.path, |p| self.read(p)).map_err(|e| e.to_string())?;
        crate::load::load_mesh(&scene).map_err(|e| e.to_string())?;
        Ok((spec, scene))
    }
}

/// The `.gltf` and `.glb` files of a folder (not its subfolders), or those a glob matches,
/// sorted, as paths from `base` with `/` between parts.
fn list_assets(base: &Path, pattern: &str) -> Result<Vec<String>, String> {
    let is_asset = |p: &Path| {
        p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
    };
    let folder = base.join(pattern);
    let mut found: Vec<PathBuf> = if folder.is_dir() {
        std::fs::read_dir(&folder)
            .map_err(|e| format!("cannot read the folder {}: {e}", folder.display()))?
            .filter_map(|entry| entry.ok().map(|e| e.path()))
            .filter(|p| is_asset(p))
            .collect()
    } else {
        let prefix = base.to_str().ok_or_else(|| format!("the suite's folder {} is not UTF-8", base.display()))?;
        let escaped = if prefix.is_empty() { String::new() } else { format!("{}/", glob::Pattern::escape(prefix)) };
        glob::glob(&format!("{escaped}{pattern}"))
            .map_err(|e| format!("`{pattern}` is not a glob ({e}); give a folder or a pattern such as `props/*.glb`"))?
            .filter_map(Result::ok)
            .filter(|p| is_asset(p))
            .collect()
    };
    found.sort();
    if found.is_empty() {
        return Err(format!(
            "`{pattern}` names no .gltf or .glb file; give a folder of assets or a glob that matches some"
        ));
    }
    Ok(found
        .iter()
        .map(|p| {
            let relative = p.strip_prefix(base).unwrap_or(p);
            relative.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
        })
        .collect())
}

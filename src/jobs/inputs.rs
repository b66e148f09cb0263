//! A command's inputs, loaded and checked before any GPU work: scene files with their
//! meshes, suites (built in or from a file) with their cases and refinements.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::jobs::progress::Progress;
use crate::jobs::within;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::study::{CaseSpec, LibraryListing, RefineSpec, SuiteFile};

/// A scene file with its mesh, both validated.
pub struct LoadedScene {
    /// The file.
    pub path: PathBuf,
    /// The scene.
    pub scene: Scene,
    /// Its object's mesh.
    pub mesh: Mesh,
}

/// Reads a scene file and builds its mesh; notes degenerate triangles to `progress`.
pub fn load_scene_and_mesh(scene_path: &Path, progress: &dyn Progress) -> Result<LoadedScene, Error> {
    let scene = crate::load::load_scene(scene_path)?;
    let mesh = within(crate::load::load_mesh(&scene), || format!("{}: object.mesh", scene_path.display()))?;
    let degenerate = mesh.degenerate_triangle_count();
    if degenerate > 0 {
        progress.note(&format!(
            "note: {}: {degenerate} of {} triangles are degenerate (zero area) and draw nothing",
            scene_path.display(),
            mesh.triangle_count()
        ));
    }
    Ok(LoadedScene { path: scene_path.to_owned(), scene, mesh })
}

/// A parsed suite, where it is, and how to read the scene files it names: built-in suites
/// read built-in scenes, suite files read files relative to themselves.
pub struct LoadedSuite {
    /// Where it is (for a built-in suite, where it sits among the built-in assets).
    pub path: PathBuf,
    /// The suite; after [`LoadedSuite::with_libraries`], each library asset is one of its
    /// plans.
    pub suite: SuiteFile,
    /// Its libraries as listed and checked by [`LoadedSuite::with_libraries`].
    pub libraries: Vec<LibraryListing>,
    /// The scenes of the library plans, built once when their assets were checked.
    pub(super) library_scenes: std::collections::HashMap<String, Scene>,
    builtin: bool,
    text: String,
}

impl LoadedSuite {
    /// A scene file the suite names, as text.
    pub fn read(&self, path: &Path) -> Result<String, String> {
        if self.builtin {
            crate::io::builtin_scene(path)
                .map(str::to_owned)
                .ok_or_else(|| format!("{} is not a built-in scene", path.display()))
        } else {
            crate::io::read_text(path).map_err(|e| e.to_string())
        }
    }

    /// The suite's name: its file stem.
    pub fn name(&self) -> String {
        self.path.file_stem().map_or("suite".to_owned(), |s| s.to_string_lossy().into_owned())
    }

    /// SHA-256 of the suite's text and of every case's scene as built (so the scene files
    /// it reads count too), in hex: what shards of one study must share.
    pub fn content_hash(&self, cases: &[CaseSpec]) -> String {
        let mut bytes = self.text.clone().into_bytes();
        // A changed shader is another study, though the suite's text is the same.
        let base = self.path.parent().unwrap_or(Path::new("."));
        for spec in self.suite.models.values() {
            bytes.extend(std::fs::read(base.join(&spec.vertex)).unwrap_or_default());
        }
        for (asset, _) in self.libraries.iter().flat_map(|l| &l.assets) {
            bytes.extend(asset.as_bytes());
            bytes.extend(std::fs::read(base.join(asset)).unwrap_or_default());
        }
        for case in cases {
            bytes.extend(case.id.as_bytes());
            if let Ok(scene) = &case.scene {
                bytes.extend(serde_json::to_vec(scene).expect("a scene serializes"));
            }
        }
        crate::shard::sha256_hex(&bytes)
    }

    /// Every case, each scene built; the first that cannot be is an error naming the
    /// sweep, the case and the field.
    pub fn checked_cases(&self) -> Result<Vec<CaseSpec>, Error> {
        let cases = self.suite.cases(&self.path, |p| self.read(p));
        check_cases(&self.path, &cases)?;
        Ok(cases)
    }

    /// Every refinement with its views, each built and sharing one mesh.
    pub fn checked_refinements(&self) -> Result<Vec<CheckedRefinement<'_>>, Error> {
        self.suite
            .refine
            .iter()
            .enumerate()
            .map(|(k, spec)| {
                let views = self.suite.refine_views(spec, &self.path, |p| self.read(p))?;
                let where_ = || format!("{}: refine[{k}] ({})", self.path.display(), spec.name);
                let mesh = within(shared_mesh(&views), where_)?;
                Ok(CheckedRefinement { spec, views, mesh })
            })
            .collect()
    }
}

impl LoadedSuite {
    /// Every model of the suite: its shader read (relative to the suite file) and compiled
    /// for both uses, so a shader that cannot run is refused before any work starts.
    pub fn checked_models(&self) -> Result<Vec<(String, crate::shader::Compiled)>, Error> {
        let base = self.path.parent().unwrap_or(Path::new("."));
        self.suite
            .models
            .iter()
            .map(|(name, spec)| {
                let where_ = || format!("{}: models.{name}", self.path.display());
                let shader = within(crate::shader::UserShader::read(&base.join(&spec.vertex)), where_)?;
                Ok((name.clone(), within(shader.compile_both(), where_)?))
            })
            .collect()
    }

    /// Every plan with its scene built and checked (a library's, as its check built it).
    pub fn checked_plans(&self) -> Result<Vec<(&crate::study::PlanSpec, Scene)>, Error> {
        self.suite
            .plans
            .iter()
            .enumerate()
            .map(|(k, spec)| {
                if let Some(scene) = self.library_scenes.get(&spec.name) {
                    return Ok((spec, scene.clone()));
                }
                let scene = self.suite.plan_scene(spec, &self.path, |p| self.read(p))?;
                let where_ = || format!("{}: plans[{k}] ({})", self.path.display(), spec.name);
                within(crate::load::load_mesh(&scene), where_)?;
                Ok((spec, scene))
            })
            .collect()
    }
}

/// A suite's refinement, ready to run.
pub struct CheckedRefinement<'a> {
    /// As the suite gives it.
    pub spec: &'a RefineSpec,
    /// Its views by name, each scene built.
    pub views: Vec<(String, Scene)>,
    /// The mesh they share.
    pub mesh: Mesh,
}

/// A suite by name (built in: `default`, `quick`) or by path to a suite file.
pub fn builtin_or_file_suite(suite: &str) -> Result<LoadedSuite, Error> {
    let file = Path::new(suite);
    let (path, text, builtin) = match crate::io::builtin_suite(suite) {
        Some((path, text)) if !file.is_file() => (path, text.to_owned(), true),
        _ => {
            let text = within(crate::io::read_text(file), || {
                format!(
                    "suite `{suite}`: not a built-in suite ({}) nor a suite file",
                    crate::io::builtin_suite_names().join(", ")
                )
            })?;
            (file.to_owned(), text, false)
        }
    };
    let parsed = SuiteFile::from_json(&text, &path)?;
    Ok(LoadedSuite { path, suite: parsed, libraries: Vec::new(), library_scenes: Default::default(), builtin, text })
}

/// A suite is input: every case's scene must build before anything renders.
fn check_cases(path: &Path, cases: &[CaseSpec]) -> Result<(), Error> {
    for case in cases {
        if let Err(e) = &case.scene {
            let scene =
                if e.file == path.display().to_string() { String::new() } else { format!(" (scene {})", e.file) };
            return Err(Error::Input(format!(
                "{}: sweep `{}`, case {}{scene}: {}: {}",
                path.display(),
                case.sweep,
                case.id,
                e.field,
                e.message
            )));
        }
    }
    Ok(())
}

/// The mesh every view shares: views may differ in light, camera, material or placement,
/// not in the mesh itself.
pub(crate) fn shared_mesh(views: &[(String, Scene)]) -> Result<Mesh, Error> {
    let (first_name, first) = views.first().ok_or_else(|| Error::Input("no views to refine for".into()))?;
    for (name, scene) in &views[1..] {
        if scene.object.mesh != first.object.mesh || scene.object.subdivide != first.object.subdivide {
            return Err(Error::Input(format!(
                "{name}: its mesh differs from {first_name}'s; refine one mesh seen in several views (sweep the \
                 light, the camera or the material, not object.mesh or object.subdivide)"
            )));
        }
    }
    within(crate::load::load_mesh(first), || format!("{first_name}: object.mesh"))
}

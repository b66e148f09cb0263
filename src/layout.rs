//! Where every output file goes: the one place names become paths (pure: no I/O), so the
//! files written and the links the page makes to them cannot disagree.
//!
//! A run's folder holds `summary.json`, `timings.json`, `index.html`, `FINDINGS.md`,
//! `plots/`, `figures/`, one folder per case (its id, `sweep/parameter-value…`) and
//! `refine/<name>/` per refinement.

use std::path::{Path, PathBuf};

use crate::shading::ShadingModel;

/// The names a run's folder uses for its own files and folders: no sweep or refinement may
/// take one (compared without case, for case-insensitive file systems).
pub const RESERVED: [&str; 10] = [
    "plots",
    "figures",
    "refine",
    "plan",
    "summary.json",
    "timings.json",
    "index.html",
    "FINDINGS.md",
    "shard.json",
    "thumbnails.bin",
];

/// Whether `path` lies inside `root`: below it by plain names only (no `..`, no root, no
/// drive), judged on the text of the paths, before anything touches the disk.
pub fn is_inside(root: &Path, path: &Path) -> bool {
    use std::path::Component;
    match path.strip_prefix(root) {
        Ok(rest) => rest.components().all(|c| matches!(c, Component::Normal(_))),
        Err(_) => false,
    }
}

/// A suite run's output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunLayout {
    root: PathBuf,
}

impl RunLayout {
    /// The layout under `root`.
    pub fn new(root: &Path) -> RunLayout {
        RunLayout { root: root.to_owned() }
    }

    /// The output folder itself.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `summary.json`.
    pub fn summary(&self) -> PathBuf {
        self.root.join("summary.json")
    }

    /// `timings.json`.
    pub fn timings(&self) -> PathBuf {
        self.root.join("timings.json")
    }

    /// A shard's `shard.json`.
    pub fn shard_report(&self) -> PathBuf {
        self.root.join("shard.json")
    }

    /// A shard's `thumbnails.bin`.
    pub fn thumbnails(&self) -> PathBuf {
        self.root.join("thumbnails.bin")
    }

    /// `index.html`.
    pub fn page(&self) -> PathBuf {
        self.root.join("index.html")
    }

    /// `FINDINGS.md`.
    pub fn findings(&self) -> PathBuf {
        self.root.join("FINDINGS.md")
    }

    /// The folder of plots and filmstrips, which the page links as `plots/<file>`.
    pub fn plots(&self) -> PathBuf {
        self.root.join("plots")
    }

    /// The folder of the figures FINDINGS.md links as `figures/<file>`.
    pub fn figures(&self) -> PathBuf {
        self.root.join("figures")
    }

    /// A plot or filmstrip.
    pub fn plot(&self, file: &str) -> PathBuf {
        self.plots().join(file)
    }

    /// The exercise's composite, copied among the figures.
    pub fn exercise_figure(&self) -> PathBuf {
        self.figures().join("exercise-composite.png")
    }

    /// A refinement's first wireframe, copied among the figures.
    pub fn wireframe_figure(&self, refinement: &str) -> PathBuf {
        self.figures().join(format!("{refinement}-refined-wireframe.png"))
    }

    /// The layout relative to the run's folder: the paths the page and FINDINGS.md link.
    pub fn relative() -> RunLayout {
        RunLayout::new(Path::new(""))
    }

    /// A case's folder.
    pub fn case(&self, id: &str) -> CaseLayout {
        CaseLayout { dir: self.root.join(id) }
    }

    /// A refinement's folder.
    pub fn refinement(&self, name: &str) -> RefineLayout {
        RefineLayout { dir: self.root.join("refine").join(name) }
    }

    /// The folder of the suite plan `name`: its images.
    pub fn plan(&self, name: &str) -> PlanLayout {
        PlanLayout { dir: self.root.join("plan").join(name) }
    }
}

/// A sweep's filmstrip's file name among the plots: `<sweep>-filmstrip.png`.
pub fn filmstrip_file(sweep: &str) -> String {
    format!("{sweep}-{FILMSTRIP_SUFFIX}")
}

/// How a filmstrip's file name ends (plots carry text to size on the page; filmstrips none).
pub const FILMSTRIP_SUFFIX: &str = "filmstrip.png";

/// The tolerance file `check` reads beside a baseline unless told another.
pub fn tolerances_beside(baseline: &Path) -> PathBuf {
    baseline.with_file_name("tolerances.json")
}

/// A plan's folder: `plan.json` and `timings.json` (the `plan` command's), and its images.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanLayout {
    dir: PathBuf,
}

impl PlanLayout {
    /// A plan's files in `dir` (the `plan` command's output folder).
    pub fn at(dir: &Path) -> PlanLayout {
        PlanLayout { dir: dir.to_owned() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `plan.json`: the plan's report.
    pub fn report(&self) -> PathBuf {
        self.dir.join("plan.json")
    }

    /// `timings.json`: the GPU times of its three images.
    pub fn timings(&self) -> PathBuf {
        self.dir.join("timings.json")
    }

    /// `plan.png`: the plan drawn as one image, each object with its own pipeline.
    pub fn image(&self) -> PathBuf {
        self.dir.join("plan.png")
    }

    /// `phong.png`: all-Phong, the reference.
    pub fn reference(&self) -> PathBuf {
        render_file(&self.dir, ShadingModel::Phong)
    }

    /// `objects.png`: which object each pixel shows.
    pub fn objects(&self) -> PathBuf {
        self.dir.join("objects.png")
    }
}

/// A case's folder: its renders and its diff's files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseLayout {
    dir: PathBuf,
}

impl CaseLayout {
    /// A case's files in `dir` (the `render` command's output folder).
    pub fn at(dir: &Path) -> CaseLayout {
        CaseLayout { dir: dir.to_owned() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// A model's render.
    pub fn render(&self, model: ShadingModel) -> PathBuf {
        render_file(&self.dir, model)
    }

    /// `objects.png`: which object each pixel shows (scenes of several objects).
    pub fn objects(&self) -> PathBuf {
        self.dir.join("objects.png")
    }

    /// The diff's files in the same folder.
    pub fn diff(&self) -> DiffLayout {
        DiffLayout::new(&self.dir)
    }
}

/// A relative path as a link: `/`-separated, whatever the platform.
pub fn link(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// A model's render in `dir`: `gouraud.png` or `phong.png`.
pub fn render_file(dir: &Path, model: ShadingModel) -> PathBuf {
    dir.join(format!("{model}.png"))
}

/// A diff's files: `diff.json`, `heatmap.png`, `highlights.png`, `composite.png`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DiffLayout {
    dir: PathBuf,
}

impl DiffLayout {
    /// The files in `dir`.
    pub fn new(dir: &Path) -> DiffLayout {
        DiffLayout { dir: dir.to_owned() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `diff.json`.
    pub fn report(&self) -> PathBuf {
        self.dir.join("diff.json")
    }

    /// `heatmap.png`.
    pub fn heatmap(&self) -> PathBuf {
        self.dir.join("heatmap.png")
    }

    /// `highlights.png`.
    pub fn highlights(&self) -> PathBuf {
        self.dir.join("highlights.png")
    }

    /// `composite.png`.
    pub fn composite(&self) -> PathBuf {
        self.dir.join("composite.png")
    }
}

/// A refinement's folder: `refined.obj`, `refine.json`, `timings.json` (the command's)
/// and per view `heatmap-before`, `heatmap-after` and `wireframe` PNGs, suffixed `-k` for
/// view k when there are several.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RefineLayout {
    dir: PathBuf,
}

impl RefineLayout {
    /// The files in `dir`.
    pub fn new(dir: &Path) -> RefineLayout {
        RefineLayout { dir: dir.to_owned() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `refined.obj`.
    pub fn mesh(&self) -> PathBuf {
        self.dir.join("refined.obj")
    }

    /// `refined.glb`: the refined mesh as glTF, one node per object.
    pub fn glb(&self) -> PathBuf {
        self.dir.join("refined.glb")
    }

    /// `refine.json`.
    pub fn report(&self) -> PathBuf {
        self.dir.join("refine.json")
    }

    /// `timings.json`.
    pub fn timings(&self) -> PathBuf {
        self.dir.join("timings.json")
    }

    fn view_file(&self, stem: &str, view: usize, views: usize) -> PathBuf {
        let suffix = if views > 1 { format!("-{view}") } else { String::new() };
        self.dir.join(format!("{stem}{suffix}.png"))
    }

    /// View `view` of `views`: the heatmap on the original mesh.
    pub fn heatmap_before(&self, view: usize, views: usize) -> PathBuf {
        self.view_file("heatmap-before", view, views)
    }

    /// The heatmap on the refined mesh.
    pub fn heatmap_after(&self, view: usize, views: usize) -> PathBuf {
        self.view_file("heatmap-after", view, views)
    }

    /// The refined wireframe.
    pub fn wireframe(&self, view: usize, views: usize) -> PathBuf {
        self.view_file("wireframe", view, views)
    }
}

#[cfg(test)]
mod tests {
    use super::{is_inside, RunLayout};
    use std::path::Path;

    #[test]
    fn every_route_out_of_the_folder_is_caught() {
        let layout = RunLayout::new(Path::new("/tmp/out"));
        assert!(is_inside(layout.root(), layout.case("sweep/level-3").dir()));
        assert!(is_inside(layout.root(), layout.refinement("exercise").dir()));
        for escape in ["../../etc", "a/../../b", "/etc", "..", "a/.."] {
            assert!(!is_inside(layout.root(), layout.case(escape).dir()), "case {escape}");
            assert!(!is_inside(layout.root(), &layout.refinement(escape).report()), "refinement {escape}");
            assert!(!is_inside(layout.root(), &layout.plot(escape)), "plot {escape}");
        }
        assert!(!is_inside(layout.root(), Path::new("/tmp/outside")));
    }
}

/// Where `grade` writes: one folder for one shader.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GradeLayout {
    dir: PathBuf,
}

impl GradeLayout {
    /// The grade in `dir`.
    pub fn new(dir: &Path) -> GradeLayout {
        GradeLayout { dir: dir.to_owned() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `grade.json`.
    pub fn report(&self) -> PathBuf {
        self.dir.join("grade.json")
    }

    /// `grade.md`: what a student reads.
    pub fn summary(&self) -> PathBuf {
        self.dir.join("grade.md")
    }

    /// `vertex-error.png`: each vertex's error against the equations, over the mesh.
    pub fn vertex_error(&self) -> PathBuf {
        self.dir.join("vertex-error.png")
    }

    /// `user.png`: the user's shader's render.
    pub fn render(&self) -> PathBuf {
        self.dir.join("user.png")
    }

    /// The diff of the user's render against the built-in Gouraud's.
    pub fn against_gouraud(&self) -> DiffLayout {
        DiffLayout::new(&self.dir.join("against-gouraud"))
    }

    /// The diff of the user's render against Phong.
    pub fn against_phong(&self) -> DiffLayout {
        DiffLayout::new(&self.dir.join("against-phong"))
    }

    /// The diff of the built-in Gouraud's render against Phong, beside it.
    pub fn builtin_against_phong(&self) -> DiffLayout {
        DiffLayout::new(&self.dir.join("builtin-against-phong"))
    }
}

//! Suites: lists of sweeps declared in data (`assets/suites/*.json`), each a scene and
//! the parameter it varies, expanded into cases.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::report::Budget;
use crate::report::ReferencePer;
use crate::scene::{Scene, SceneError};

/// A suite file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// The error budget of the answers; fields left out keep their defaults, and `run`'s
    /// `--budget-*` flags override fields given here.
    #[serde(default)]
    pub budget: Budget,
    /// The sweeps, run in order.
    pub sweeps: Vec<Sweep>,
    /// Meshes to refine where vertex lighting fails, after the sweeps.
    #[serde(default)]
    pub refine: Vec<RefineSpec>,
    /// Scenes of several objects to plan, shading per object, after the refinements.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plans: Vec<PlanSpec>,
    /// Users' vertex shaders judged beside Gouraud in every case of one object, by name.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub models: std::collections::BTreeMap<String, ModelSpec>,
    /// Folders (or globs) of glTF assets, each asset planned as one of `plans`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub libraries: Vec<LibrarySpec>,
}

/// A library of glTF assets: every `.gltf` and `.glb` of a folder, or the files a glob
/// matches, each planned (`shading-study plan`) as the plan `<name>-<file stem>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibrarySpec {
    /// Name: the start of each asset's plan name.
    pub name: String,
    /// A folder, or a glob such as `props/*.glb`, relative to the suite file.
    pub assets: String,
    /// The scene every asset is placed in (image, lights, materials), inline; its `gltf`
    /// is each asset in turn.
    #[serde(default)]
    pub scene: serde_json::Map<String, Value>,
    /// Extra subdivision levels Gouraud may use on an object (default 3).
    #[serde(default)]
    pub levels: Option<u32>,
    /// Study the good assets and list the bad ones in the library's table, instead of
    /// refusing the suite (also `run --skip-bad`).
    #[serde(default)]
    pub skip_bad: bool,
}

/// A user's vertex shader as a model of a suite (see `shading-study grade`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The shader file, relative to the suite file: `.wgsl` is WGSL, anything else
    /// three.js GLSL.
    pub vertex: std::path::PathBuf,
}

/// A scene to plan (`shading-study plan`) as part of a suite's run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// Name: the output folder under `plan/`.
    pub name: String,
    /// The scene: a path relative to the suite file, or an inline scene object.
    pub scene: SceneSource,
    /// Extra subdivision levels Gouraud may use on an object (default 3).
    #[serde(default)]
    pub levels: Option<u32>,
}

/// A mesh to refine where vertex lighting fails (`shading-study refine`), as part of a
/// suite's run: one scene, or every case of one of the suite's sweeps as views of one mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineSpec {
    /// Name: the output folder under `refine/`.
    pub name: String,
    /// The scene: a path relative to the suite file, or an inline scene object.
    #[serde(default)]
    pub scene: Option<SceneSource>,
    /// Or a sweep of this suite, whose cases (the light or the camera moved around one
    /// mesh) must all meet the budget.
    #[serde(default)]
    pub sweep: Option<String>,
    /// The most vertices the refined mesh may have (default 1 000 000).
    #[serde(default)]
    pub max_vertices: Option<u32>,
    /// The most levels of uniform subdivision to compare with (default 6).
    #[serde(default)]
    pub max_uniform_level: Option<u32>,
}

/// One sweep: a base scene and the values of one parameter (optionally crossed with a
/// second, drawn as separate series in plots).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Name, used as the output folder.
    pub name: String,
    /// The base scene: a path relative to the suite file, or an inline scene object.
    pub scene: SceneSource,
    /// Dotted path of the varied field in the scene JSON, e.g. `object.subdivide`; none
    /// for a single case.
    #[serde(default)]
    pub parameter: Option<String>,
    /// Its values.
    #[serde(default)]
    pub values: Vec<f64>,
    /// A second parameter, crossed with the first.
    #[serde(default)]
    pub series: Option<Series>,
    /// For a sweep that changes the mesh: the value whose Phong render is every
    /// configuration's reference (default: `object.subdivide` 0, the mesh as authored; for a
    /// shape's tessellation, the last value, the finest).
    #[serde(default)]
    pub reference: Option<f64>,
}

impl Sweep {
    /// Whether every value has its own reference or the sweep (each series) has one.
    pub fn reference_per(&self) -> ReferencePer {
        match &self.parameter {
            Some(p) if changes_mesh(p) => ReferencePer::Sweep,
            _ => ReferencePer::Value,
        }
    }

    /// Its cases' (value, series value) pairs, series by series.
    pub fn case_keys(&self) -> Vec<(Option<f64>, Option<f64>)> {
        let values: Vec<Option<f64>> =
            if self.values.is_empty() { vec![None] } else { self.values.iter().copied().map(Some).collect() };
        let series: Vec<Option<f64>> = match &self.series {
            Some(s) => s.values.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        series.iter().flat_map(|&s| values.iter().map(move |&v| (v, s))).collect()
    }

    /// The id of the case at `value` (and `series_value`): the sweep's name, or
    /// `sweep/parameter-value[_series-value]`. It is also the case's folder.
    pub fn case_id(&self, value: Option<f64>, series_value: Option<f64>) -> String {
        let parameter = self.parameter.as_deref().zip(value);
        let series = self.series.as_ref().map(|s| s.parameter.as_str()).zip(series_value);
        let parts: Vec<String> = [parameter, series]
            .iter()
            .flatten()
            .map(|(path, v)| format!("{}-{}", parameter_name(path), value_text(*v)))
            .collect();
        if parts.is_empty() {
            self.name.clone()
        } else {
            format!("{}/{}", self.name, parts.join("_"))
        }
    }

    /// The reference value of a sweep with one reference.
    pub fn reference_value(&self) -> Option<f64> {
        if self.reference_per() != ReferencePer::Sweep {
            return None;
        }
        self.reference.or_else(|| match self.parameter.as_deref() {
            Some("object.subdivide") => Some(0.0),
            _ => self.values.last().copied(),
        })
    }
}

/// Whether a parameter changes the tessellation of one surface (subdivision, a shape's
/// resolution) rather than what the scene looks like.
pub fn changes_mesh(path: &str) -> bool {
    // `objects.N.…` names one object of several.
    let object = match path.strip_prefix("objects.") {
        Some(rest) => rest.split_once('.').filter(|(k, _)| k.parse::<usize>().is_ok()).map_or("", |(_, field)| field),
        None => path.strip_prefix("object.").unwrap_or(""),
    };
    object == "subdivide" || object.starts_with("mesh.")
}

/// The second parameter of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Series {
    /// Dotted path of the field.
    pub parameter: String,
    /// Its values.
    pub values: Vec<f64>,
    /// Fields that change with it, one value per series value: e.g. a light's intensity
    /// scaled with its height.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub with: std::collections::BTreeMap<String, Vec<f64>>,
}

impl Series {
    /// The linked fields' values at `series_value`.
    pub fn linked(&self, series_value: f64) -> Vec<(String, f64)> {
        let Some(k) = self.values.iter().position(|&v| v == series_value) else { return vec![] };
        self.with.iter().filter_map(|(path, values)| values.get(k).map(|&v| (path.clone(), v))).collect()
    }
}

/// Where a sweep's base scene comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SceneSource {
    /// A scene file, relative to the suite file.
    File(PathBuf),
    /// A scene written inline.
    Inline(serde_json::Map<String, Value>),
}

/// One case of a suite: a scene and where it sits in its sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSpec {
    /// Unique id, also the output folder: `sweep/parameter-value[_series-value]`.
    pub id: String,
    /// The sweep it belongs to.
    pub sweep: String,
    /// The varied parameter and value, if any.
    pub parameter: Option<(String, f64)>,
    /// The series parameter and value, if any.
    pub series: Option<(String, f64)>,
    /// The scene, or why it could not be built.
    pub scene: Result<Scene, SceneError>,
    /// Id of the case whose Phong render is this case's reference: itself where each value
    /// is its own reference.
    pub reference: String,
    /// Whether the sweep has one reference per series or one per value.
    pub reference_per: ReferencePer,
}

/// A scene source's JSON object and the file that names it in errors (and anchors its
/// relative paths): the scene file, or the suite for an inline scene.
fn base_scene(
    source: &SceneSource,
    suite_file: &Path,
    read: &impl Fn(&Path) -> Result<String, String>,
) -> (Result<serde_json::Map<String, Value>, String>, PathBuf) {
    match source {
        SceneSource::File(path) => {
            let path = suite_file.parent().unwrap_or(Path::new("")).join(path);
            let base = read(&path).and_then(|text| {
                serde_json::from_str::<serde_json::Map<String, Value>>(&text).map_err(|e| e.to_string())
            });
            (base, path)
        }
        SceneSource::Inline(map) => (Ok(map.clone()), suite_file.to_owned()),
    }
}

fn scene_error(origin: &Path, message: String) -> SceneError {
    SceneError {
        file: origin.display().to_string(),
        field: "scene".into(),
        message: format!("cannot read the scene: {message}"),
    }
}

/// A parameter value as written in a suite, and in case ids: whole numbers without a
/// decimal point.
pub fn value_text(value: f64) -> String {
    if value.fract() == 0.0 && value.abs() < 1e15 {
        format!("{}", value as i64)
    } else {
        format!("{value}")
    }
}

/// A parameter's short name: the last part of its dotted path, with the list it indexes
/// (`direction.0` for `directional_light.direction.0`).
pub fn parameter_name(path: &str) -> &str {
    let mut cuts = path.rmatch_indices('.').map(|(i, _)| i);
    let last = cuts.next();
    let tail = last.map_or(path, |i| &path[i + 1..]);
    match (tail.parse::<usize>(), last) {
        (Ok(_), Some(_)) => cuts.next().map_or(path, |i| &path[i + 1..]),
        _ => tail,
    }
}

/// Sets `path` (dotted; a number indexes an array, as in `directional_light.direction.0`)
/// in a scene's JSON object to `value`. A field the scene leaves out is filled from
/// `defaults` (the default scene's JSON) on the way, so any field can be swept. A whole
/// number is written as an integer, so integer fields accept it. The error says which part
/// of the path does not name a field, and what would.
fn set_path(root: &mut serde_json::Map<String, Value>, path: &str, value: f64, defaults: &Value) -> Result<(), String> {
    let number = if value.fract() == 0.0 && value.abs() < 9e15 {
        Value::from(value as i64)
    } else {
        serde_json::Number::from_f64(value).map_or(Value::Null, Value::Number)
    };
    let parts: Vec<&str> = path.split('.').collect();
    let mut current = root;
    let mut default = Some(defaults);
    for (k, part) in parts.iter().enumerate() {
        let at = parts[..=k].join(".");
        let accepted = |d: Option<&Value>| match d {
            Some(Value::Object(fields)) => fields.keys().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", "),
            _ => String::new(),
        };
        let last = k + 1 == parts.len();
        let child_default = default.and_then(|d| d.get(part));
        if default.is_some_and(Value::is_object) && child_default.is_none() {
            return Err(format!("`{at}` is not a scene field; expected one of {}", accepted(default)));
        }
        if last {
            current.insert((*part).to_owned(), number);
            return Ok(());
        }
        let entry = current.entry((*part).to_owned()).or_insert_with(|| child_default.cloned().unwrap_or_default());
        match entry {
            Value::Object(_) => {}
            Value::Array(items) => {
                let next = parts[k + 1];
                let index: usize =
                    next.parse().map_err(|_| format!("`{at}` is a list; index it by position, e.g. `{at}.0`"))?;
                let len = items.len();
                let slot = items
                    .get_mut(index)
                    .ok_or_else(|| format!("`{at}` has {len} elements; index {index} is past its end"))?;
                if k + 2 == parts.len() {
                    *slot = number;
                    return Ok(());
                }
                // A list of groups (the lights): go on inside the element; the scene's own
                // validation names any field that does not exist there.
                let rest = parts[k + 2..].join(".");
                return match slot {
                    Value::Object(element) => set_path(element, &rest, value, &Value::Null),
                    _ => Err(format!("`{at}.{next}` is a number; the path cannot go further")),
                };
            }
            other => {
                return Err(format!(
                    "`{at}` is {other} in the base scene, not a group of fields; write it out in the scene (e.g. \
                     `{{\"icosphere\": {{\"level\": 3}}}}` for a mesh) to sweep a field inside it"
                ))
            }
        }
        current = entry.as_object_mut().expect("an object");
        default = child_default;
    }
    Ok(())
}

impl SuiteFile {
    /// The views a refinement is judged in: its scene, or its sweep's cases, by name.
    pub fn refine_views(
        &self,
        spec: &RefineSpec,
        suite_file: &Path,
        read: impl Fn(&Path) -> Result<String, String>,
    ) -> Result<Vec<(String, Scene)>, SceneError> {
        match (&spec.scene, &spec.sweep) {
            (Some(source), _) => {
                let (base, origin) = base_scene(source, suite_file, &read);
                let scene = base
                    .map_err(|message| scene_error(&origin, message))
                    .and_then(|json| Scene::from_json(&Value::Object(json).to_string(), &origin))
                    .and_then(|mut scene| {
                        crate::asset::resolve(&mut scene, &origin.display().to_string()).map(|()| scene)
                    })?;
                Ok(vec![("scene".to_owned(), scene)])
            }
            (None, Some(sweep)) => self.sweep_views(sweep, suite_file, read),
            (None, None) => Err(scene_error(suite_file, "the refinement names no scene and no sweep".into())),
        }
    }

    /// The scene of a plan, built and checked.
    pub fn plan_scene(
        &self,
        spec: &PlanSpec,
        suite_file: &Path,
        read: impl Fn(&Path) -> Result<String, String>,
    ) -> Result<Scene, SceneError> {
        let (base, origin) = base_scene(&spec.scene, suite_file, &read);
        let mut scene = base
            .map_err(|message| scene_error(&origin, message))
            .and_then(|json| Scene::from_json(&Value::Object(json).to_string(), &origin))?;
        crate::asset::resolve(&mut scene, &origin.display().to_string())?;
        Ok(scene)
    }

    /// Every case of the sweep `name` as a view: (case id, scene).
    pub fn sweep_views(
        &self,
        name: &str,
        suite_file: &Path,
        read: impl Fn(&Path) -> Result<String, String>,
    ) -> Result<Vec<(String, Scene)>, SceneError> {
        let Some(sweep) = self.sweeps.iter().find(|s| s.name == name) else {
            let names: Vec<&str> = self.sweeps.iter().map(|s| s.name.as_str()).collect();
            return Err(SceneError {
                file: suite_file.display().to_string(),
                field: "sweeps".into(),
                message: format!("no sweep `{name}`; use one of {}", names.join(", ")),
            });
        };
        let one = SuiteFile {
            budget: self.budget,
            sweeps: vec![sweep.clone()],
            refine: Vec::new(),
            plans: Vec::new(),
            libraries: Vec::new(),
            models: Default::default(),
        };
        one.cases(suite_file, read).into_iter().map(|c| c.scene.map(|scene| (c.id, scene))).collect()
    }

    /// The cases, in order; `read` loads a scene file's text. A case whose scene cannot be
    /// built carries the error, so the rest of the suite still runs.
    pub fn cases(&self, suite_file: &Path, read: impl Fn(&Path) -> Result<String, String>) -> Vec<CaseSpec> {
        let mut defaults = serde_json::to_value(Scene::default()).expect("the default scene serializes");
        // The default scene has no other lights and one object, so it writes neither list.
        defaults["lights"] = Value::Array(vec![]);
        defaults["objects"] = Value::Array(vec![]);
        let mut cases = Vec::new();
        for sweep in &self.sweeps {
            let (base, origin) = base_scene(&sweep.scene, suite_file, &read);
            for (value, series_value) in sweep.case_keys() {
                let parameter = sweep.parameter.clone().zip(value);
                let series = sweep.series.as_ref().map(|s| s.parameter.clone()).zip(series_value);
                let linked = sweep.series.as_ref().zip(series_value).map_or(vec![], |(s, v)| s.linked(v));
                let id = sweep.case_id(value, series_value);
                let reference = match sweep.reference_value() {
                    Some(reference) => sweep.case_id(Some(reference), series_value),
                    None => id.clone(),
                };
                let scene = match &base {
                    Ok(base) => {
                        let mut json = base.clone();
                        let set = parameter.iter().chain(series.iter()).chain(&linked).try_for_each(|(path, v)| {
                            set_path(&mut json, path, *v, &defaults).map_err(|message| SceneError {
                                file: origin.display().to_string(),
                                field: path.clone(),
                                message,
                            })
                        });
                        set.and_then(|()| Scene::from_json(&Value::Object(json).to_string(), &origin)).and_then(
                            |mut scene| {
                                crate::asset::resolve(&mut scene, &origin.display().to_string()).map(|()| scene)
                            },
                        )
                    }
                    Err(message) => Err(scene_error(&origin, message.clone())),
                };
                cases.push(CaseSpec {
                    id,
                    sweep: sweep.name.clone(),
                    parameter,
                    series,
                    scene,
                    reference,
                    reference_per: sweep.reference_per(),
                });
            }
        }
        cases
    }
}

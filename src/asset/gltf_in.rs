//! Reading glTF 2.0: buffers loaded and every view and accessor bounds-checked before any
//! is read (a file from elsewhere must not make the reader panic), then primitives as
//! meshes, nodes as placed objects, punctual lights and the first perspective camera.

use std::path::{Component, Path};

use base64::Engine as _;
use glam::{DMat4, DVec3, Vec3};

use crate::asset::gltf_checks::{
    check_accessors, check_node_trees, check_position_indices, check_primitive_kind, check_views, fail,
};
use crate::mesh::Mesh;
use crate::scene::{
    Camera, DirectionalSpec, Light, Material, MeshSource, NamedObject, PointSpec, Rgb, Scene, SceneError, Space,
    SpotSpec,
};

/// The largest shininess a glTF roughness maps to: a roughness of 0 would give infinity.
pub const MAX_SHININESS: f64 = 5000.0;

/// What a glTF file's default scene holds, in the study's terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// One object per triangle primitive of every node, with its world matrix.
    pub objects: Vec<NamedObject>,
    /// The KHR_lights_punctual lights, placed by their nodes, in world space.
    pub lights: Vec<Light>,
    /// The first perspective camera, placed by its node.
    pub camera: Option<Camera>,
    /// World-space bounds of every object's vertices (min, max).
    pub bounds: (DVec3, DVec3),
}

/// A parsed file with its buffers, every range in it checked.
struct Loaded {
    document: gltf::Document,
    buffers: Vec<Vec<u8>>,
}

/// The assets built into the binary, as the built-in scenes name them
/// (`assets/gltf/<file>`), so the default study runs from any folder.
const BUILTIN_ASSETS: [(&str, &[u8]); 1] = [("still-life.glb", include_bytes!("../../assets/gltf/still-life.glb"))];

fn builtin_asset(path: &Path) -> Option<&'static [u8]> {
    let mut parts: Vec<&std::ffi::OsStr> = Vec::new();
    for component in path.components() {
        match component {
            Component::ParentDir => {
                parts.pop();
            }
            Component::Normal(part) => parts.push(part),
            _ => {}
        }
    }
    match parts.as_slice() {
        [.., assets, gltf, file] if *assets == "assets" && *gltf == "gltf" => {
            BUILTIN_ASSETS.iter().find(|(name, _)| std::ffi::OsStr::new(name) == *file).map(|(_, bytes)| *bytes)
        }
        _ => None,
    }
}

fn load(path: &Path) -> Result<Loaded, SceneError> {
    let bytes = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) => builtin_asset(path)
            .map(<[u8]>::to_vec)
            .ok_or_else(|| fail(path, "file", format!("cannot be read ({e}); check the `gltf` path of the scene")))?,
    };
    let invalid = |e: gltf::Error| {
        let message = e.to_string().split_whitespace().collect::<Vec<_>>().join(" ");
        fail(path, "file", format!("is not valid glTF 2.0 ({message}); re-export it, e.g. from Blender"))
    };
    // The gltf crate's validation reads each primitive's POSITION accessor before checking
    // its index: that index is checked here first.
    check_position_indices(
        path,
        gltf::Gltf::from_slice_without_validation(&bytes).map_err(invalid)?.document.as_json(),
    )?;
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(invalid)?;
    let buffers = read_buffers(path, &gltf)?;
    let document = gltf.document;
    check_views(path, &document)?;
    check_accessors(path, &document)?;
    check_node_trees(path, &document)?;
    Ok(Loaded { document, buffers })
}

/// Every buffer's bytes (the .glb's binary chunk, a `data:` URI or a file beside it), each
/// at least as long as it says.
fn read_buffers(path: &Path, gltf: &gltf::Gltf) -> Result<Vec<Vec<u8>>, SceneError> {
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut buffers = Vec::new();
    for buffer in gltf.document.buffers() {
        let at = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                fail(path, &at, "refers to the binary chunk of a .glb, which this file lacks; re-export the asset")
            })?,
            gltf::buffer::Source::Uri(uri) => read_uri(path, folder, &at, uri)?,
        };
        if data.len() < buffer.length() {
            return Err(fail(
                path,
                format!("{at}.byteLength"),
                format!("is {} but the data holds {} bytes; the buffer is truncated", buffer.length(), data.len()),
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// A buffer's bytes from a `data:` URI or a file beside the glTF (never above its folder).
fn read_uri(path: &Path, folder: &Path, at: &str, uri: &str) -> Result<Vec<u8>, SceneError> {
    if let Some(data) = uri.strip_prefix("data:") {
        let Some((_, encoded)) = data.split_once(";base64,") else {
            return Err(fail(path, format!("{at}.uri"), "is a data: URI that is not base64; encode it as base64"));
        };
        return base64::engine::general_purpose::STANDARD
            .decode(encoded)
            .map_err(|e| fail(path, format!("{at}.uri"), format!("has invalid base64 ({e})")));
    }
    let relative = Path::new(uri);
    if uri.contains("://") || !relative.components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir)) {
        return Err(fail(
            path,
            format!("{at}.uri"),
            format!(
                "`{uri}` is not a file beside the asset; put the buffer in the asset's folder and name it relatively"
            ),
        ));
    }
    let file = folder.join(relative);
    std::fs::read(&file).map_err(|e| {
        fail(
            path,
            format!("{at}.uri"),
            format!("`{}` cannot be read ({e}); put the buffer beside the asset", file.display()),
        )
    })
}

/// A glTF file read and checked once, for the meshes of its primitives.
pub struct GltfFile {
    path: std::path::PathBuf,
    loaded: Loaded,
}

impl GltfFile {
    /// Reads and checks the file and its buffers.
    pub fn open(path: &Path) -> Result<GltfFile, SceneError> {
        Ok(GltfFile { path: path.to_owned(), loaded: load(path)? })
    }

    /// The mesh of one triangle primitive, in its mesh's space, and whether it is shaded
    /// flat (the primitive has no normals: glTF says to shade it flat, so its faces are
    /// de-indexed with one normal each). Strips and fans become lists.
    pub fn primitive(&self, mesh: usize, primitive: usize) -> Result<(Mesh, bool), SceneError> {
        read_primitive(&self.path, &self.loaded, mesh, primitive)
    }
}

fn read_primitive(path: &Path, loaded: &Loaded, mesh: usize, primitive: usize) -> Result<(Mesh, bool), SceneError> {
    let at = format!("meshes[{mesh}].primitives[{primitive}]");
    let Some(p) = loaded.document.meshes().nth(mesh).and_then(|m| m.primitives().nth(primitive)) else {
        return Err(fail(path, &at, "does not exist in the file"));
    };
    check_primitive_kind(path, &at, &p)?;
    let reader = p.reader(|b| loaded.buffers.get(b.index()).map(Vec::as_slice));
    let positions: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or_else(|| fail(path, format!("{at}.attributes.POSITION"), "is missing; every primitive needs positions"))?
        .collect();
    if let Some((i, v)) = positions.iter().enumerate().find(|(_, v)| !v.iter().all(|c| c.is_finite())) {
        return Err(fail(
            path,
            format!("{at}.attributes.POSITION"),
            format!("vertex {i} is {v:?}, not finite; fix the asset"),
        ));
    }
    let n = positions.len() as u32;
    let order: Vec<u32> = match reader.read_indices() {
        Some(indices) => indices.into_u32().collect(),
        None => (0..n).collect(),
    };
    if let Some(&i) = order.iter().find(|&&i| i >= n) {
        return Err(fail(path, format!("{at}.indices"), format!("index {i} is not below the vertex count {n}")));
    }
    let indices: Vec<u32> = match p.mode() {
        gltf::mesh::Mode::TriangleStrip => (0..order.len().saturating_sub(2))
            .flat_map(|i| {
                // glTF's strip: odd triangles swap their first two corners to keep the winding.
                let (a, b) = if i % 2 == 0 { (i, i + 1) } else { (i + 1, i) };
                [order[a], order[b], order[i + 2]]
            })
            .collect(),
        gltf::mesh::Mode::TriangleFan => {
            (1..order.len().saturating_sub(1)).flat_map(|i| [order[i], order[i + 1], order[0]]).collect()
        }
        _ => {
            if !order.len().is_multiple_of(3) {
                return Err(fail(
                    path,
                    format!("{at}.indices"),
                    format!("has {} indices, not a multiple of 3", order.len()),
                ));
            }
            order
        }
    };
    match reader.read_normals() {
        Some(normals) => {
            let normals: Vec<[f32; 3]> = normals.map(|v| Vec3::from(v).normalize_or(Vec3::Z).to_array()).collect();
            if normals.len() != positions.len() {
                return Err(fail(path, format!("{at}.attributes.NORMAL"), "has a different count than POSITION"));
            }
            Ok((Mesh { positions, normals, indices, parts: Vec::new() }, false))
        }
        None => {
            let mut flat = Mesh::default();
            for t in indices.chunks_exact(3) {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from(positions[i as usize]));
                let normal = (b - a).cross(c - a).normalize_or(Vec3::Z).to_array();
                for corner in [a, b, c] {
                    flat.indices.push(flat.positions.len() as u32);
                    flat.positions.push(corner.to_array());
                    flat.normals.push(normal);
                }
            }
            Ok((flat, true))
        }
    }
}

/// A glTF metallic–roughness material in the exercise's terms: the base colour factor is
/// the material colour; kd = 1 − metallic; ks = 0.04 + 0.96 · metallic (the reflectance
/// at normal incidence of a dielectric and of a metal); and the Beckmann–Blinn-Phong
/// correspondence m = 2/α² − 2 with α = roughness², divided by 4 for the exercise's
/// reflection-vector form (r·v spans twice the angle of n·h), clamped to 1..5000.
/// Returns the notes to report (textures are not sampled).
pub fn gltf_material(material: &gltf::Material) -> (Material, Vec<String>) {
    let pbr = material.pbr_metallic_roughness();
    let [r, g, b, _] = pbr.base_color_factor().map(f64::from);
    let metallic = f64::from(pbr.metallic_factor()).clamp(0.0, 1.0);
    let alpha = f64::from(pbr.roughness_factor()).clamp(0.0, 1.0).powi(2).max(1e-3);
    let shininess = ((2.0 / (alpha * alpha) - 2.0) / 4.0).clamp(1.0, MAX_SHININESS);
    let textured = pbr.base_color_texture().is_some()
        || pbr.metallic_roughness_texture().is_some()
        || material.normal_texture().is_some()
        || material.occlusion_texture().is_some()
        || material.emissive_texture().is_some();
    let notes = if textured {
        vec!["textured: its material's factors are used, its textures are not sampled".to_owned()]
    } else {
        Vec::new()
    };
    let material = Material {
        color: Rgb([r, g, b].map(|c| c.clamp(0.0, 1.0))),
        kd: 1.0 - metallic,
        ks: 0.04 + 0.96 * metallic,
        shininess,
    };
    (material, notes)
}

fn to_dmat4(matrix: [[f32; 4]; 4]) -> DMat4 {
    DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
}

/// Reads the default scene (or the first) of a glTF file.
pub fn import(path: &Path) -> Result<Imported, SceneError> {
    let loaded = load(path)?;
    let scene = loaded
        .document
        .default_scene()
        .or_else(|| loaded.document.scenes().next())
        .ok_or_else(|| fail(path, "scenes", "is empty; the asset has nothing to draw"))?;
    let mut out = Imported {
        objects: Vec::new(),
        lights: Vec::new(),
        camera: None,
        bounds: (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
    };
    let mut stack: Vec<(gltf::Node, DMat4)> = scene.nodes().map(|n| (n, DMat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * to_dmat4(node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            let base = node.name().or(mesh.name()).map_or(format!("node {}", node.index()), str::to_owned);
            let primitives = mesh.primitives().len();
            for p in mesh.primitives() {
                let (triangles, flat) = read_primitive(path, &loaded, mesh.index(), p.index())?;
                for v in &triangles.positions {
                    let w = world.transform_point3(Vec3::from(*v).as_dvec3());
                    out.bounds = (out.bounds.0.min(w), out.bounds.1.max(w));
                }
                let (material, mut notes) = gltf_material(&p.material());
                if flat {
                    notes.push("no normals: shaded flat, as glTF specifies".to_owned());
                }
                let name = if primitives > 1 { format!("{base} #{}", p.index()) } else { base.clone() };
                out.objects.push(NamedObject {
                    name,
                    mesh: MeshSource::Gltf { file: path.to_owned(), mesh: mesh.index(), primitive: p.index() },
                    matrix: Some(world.to_cols_array()),
                    material: Some(material),
                    notes,
                    material_name: p.material().name().map(str::to_owned),
                    ..NamedObject::default()
                });
            }
        }
        if let Some(light) = node.light() {
            out.lights.push(light_of(path, &light, world)?);
        }
        if let (None, Some(camera)) = (&out.camera, node.camera()) {
            if let gltf::camera::Projection::Perspective(p) = camera.projection() {
                let eye = world.transform_point3(DVec3::ZERO);
                let forward = world.transform_vector3(DVec3::NEG_Z).normalize_or(DVec3::NEG_Z);
                let near = f64::from(p.znear());
                out.camera = Some(Camera {
                    eye: eye.to_array(),
                    target: (eye + forward).to_array(),
                    up: world.transform_vector3(DVec3::Y).normalize_or(DVec3::Y).to_array(),
                    fov_y_deg: f64::from(p.yfov()).to_degrees(),
                    near,
                    far: p.zfar().map_or(near * 1e4, f64::from),
                });
            }
        }
        let children: Vec<_> = node.children().map(|c| (c, world)).collect();
        stack.extend(children.into_iter().rev());
    }
    if out.objects.is_empty() {
        return Err(fail(
            path,
            "scenes",
            "has no triangle primitive in its default scene; the asset has nothing to draw",
        ));
    }
    Ok(out)
}

/// A punctual light in world space, refused where KHR_lights_punctual's own bounds are broken
/// (a negative or infinite intensity, a range not above 0, cones outside 0 ≤ inner < outer ≤ π/2).
fn light_of(path: &Path, light: &gltf::khr_lights_punctual::Light, world: DMat4) -> Result<Light, SceneError> {
    let at = format!("extensions.KHR_lights_punctual.lights[{}]", light.index());
    let color = Rgb(light.color().map(|c| f64::from(c).clamp(0.0, 1.0)));
    let intensity = f64::from(light.intensity());
    if !(intensity.is_finite() && intensity >= 0.0) {
        return Err(fail(path, format!("{at}.intensity"), format!("is {intensity}; give a finite intensity ≥ 0")));
    }
    let range = light.range().map(f64::from);
    if let Some(range) = range.filter(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(fail(
            path,
            format!("{at}.range"),
            format!("is {range}; give a finite distance > 0, or leave it out for an unlimited range"),
        ));
    }
    if let gltf::khr_lights_punctual::Kind::Spot { inner_cone_angle, outer_cone_angle } = light.kind() {
        let (inner, outer) = (f64::from(inner_cone_angle), f64::from(outer_cone_angle));
        if !(0.0 <= inner && inner < outer && outer <= std::f64::consts::FRAC_PI_2) {
            return Err(fail(
                path,
                format!("{at}.spot"),
                format!(
                    "innerConeAngle {inner} and outerConeAngle {outer} are not 0 ≤ inner < outer ≤ π/2 (radians); \
                     fix the cone angles"
                ),
            ));
        }
    }
    let position = world.transform_point3(DVec3::ZERO).to_array();
    // Lights point down their node's −z.
    let direction = world.transform_vector3(DVec3::NEG_Z).normalize_or(DVec3::NEG_Z).to_array();
    Ok(match light.kind() {
        gltf::khr_lights_punctual::Kind::Directional => {
            Light::Directional(DirectionalSpec { direction, color, intensity, space: Space::World })
        }
        gltf::khr_lights_punctual::Kind::Point => {
            Light::Point(PointSpec { position, color, intensity, range, space: Space::World })
        }
        gltf::khr_lights_punctual::Kind::Spot { inner_cone_angle, outer_cone_angle } => Light::Spot(SpotSpec {
            position,
            direction,
            color,
            intensity,
            range,
            inner_cone_deg: f64::from(inner_cone_angle).to_degrees(),
            outer_cone_deg: f64::from(outer_cone_angle).to_degrees(),
            space: Space::World,
        }),
    })
}

/// A camera that frames world-space bounds: looking down −z at their centre from far
/// enough that their bounding sphere fits a 45° field of view.
fn framing((min, max): (DVec3, DVec3)) -> Camera {
    let centre = 0.5 * (min + max);
    let radius = (0.5 * (max - min).length()).max(1e-3);
    let fov = 45f64;
    let distance = 1.1 * radius / (0.5 * fov.to_radians()).sin();
    Camera {
        eye: (centre + DVec3::new(0.0, 0.0, distance)).to_array(),
        target: centre.to_array(),
        up: [0.0, 1.0, 0.0],
        fov_y_deg: fov,
        near: (distance - 1.5 * radius).max(distance * 1e-3),
        far: distance + 2.0 * radius,
    }
}

/// Brings a scene's `gltf` file in: its objects after the scene's own, its lights unless
/// the scene gives some, its first camera (or a framing of its bounds) unless the scene
/// gives one; then checks the whole. A scene without `gltf` is left as it is.
pub fn resolve(scene: &mut Scene, file: &str) -> Result<(), SceneError> {
    let Some(path) = scene.gltf.take() else { return Ok(()) };
    let imported = import(&path)?;
    let mut names = scene.object_names();
    if scene.objects.is_empty() {
        names.clear();
    }
    for mut object in imported.objects {
        let base = object.name.clone();
        let mut k = 2;
        while names.contains(&object.name) {
            object.name = format!("{base} ({k})");
            k += 1;
        }
        names.push(object.name.clone());
        scene.objects.push(object);
    }
    if scene.lights.is_empty() {
        scene.lights = imported.lights;
    }
    if !scene.camera_given {
        scene.camera = imported.camera.unwrap_or_else(|| framing(imported.bounds));
    }
    scene.check_material_names(file)?;
    scene.validate(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_built_in_asset_is_found_by_its_assets_gltf_path_from_any_folder() {
        let shipped = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/gltf/still-life.glb")).unwrap();
        for found in [
            "assets/gltf/still-life.glb",
            "/elsewhere/study/assets/gltf/still-life.glb",
            "scenes/../assets/gltf/still-life.glb",
            "assets/gltf/old/../still-life.glb",
            "./assets/./gltf/still-life.glb",
        ] {
            assert_eq!(builtin_asset(Path::new(found)).map(<[u8]>::to_vec), Some(shipped.clone()), "{found}");
        }
        for not in [
            "assets/gltf/missing.glb",
            "models/gltf/still-life.glb",
            "assets/models/still-life.glb",
            "gltf/still-life.glb",
            "assets/gltf/still-life.glb/..",
            "still-life.glb",
        ] {
            assert!(builtin_asset(Path::new(not)).is_none(), "{not}");
        }
    }
}

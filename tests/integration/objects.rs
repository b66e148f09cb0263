//! Scenes of several objects: written out as `objects` or taken from glTF files (node
//! transforms, flat shading, refusals of malformed files), and the shading plan.

use std::path::Path;

use base64::Engine as _;
use serde_json::{json, Value};
use shading_study::{load_mesh, load_scene, mesh::plane, report::PlanShading, Budget, Mesh, Scene, ShadingModel};

/// A glTF document holding `meshes` (positions, normals unless `flat`, u16 indices) in one
/// base64 buffer, with `nodes` and `scene_nodes` as given.
fn gltf(meshes: &[&Mesh], flat: bool, nodes: Value, scene_nodes: Value) -> (Value, Vec<u8>) {
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut json_meshes) = (Vec::new(), Vec::new(), Vec::new());
    for mesh in meshes {
        let mut attributes = serde_json::Map::new();
        let mut push = |bytes: Vec<u8>, count: usize, kind: &str, component: u32, bounds: Option<(Value, Value)>| {
            while !bin.len().is_multiple_of(4) {
                bin.push(0);
            }
            views.push(json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len() }));
            bin.extend_from_slice(&bytes);
            let mut accessor =
                json!({ "bufferView": views.len() - 1, "componentType": component, "count": count, "type": kind });
            if let Some((min, max)) = bounds {
                accessor["min"] = min;
                accessor["max"] = max;
            }
            accessors.push(accessor);
            accessors.len() - 1
        };
        let floats = |v: &[[f32; 3]]| v.iter().flatten().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
        let lo = (0..3).map(|c| mesh.positions.iter().map(|p| p[c]).fold(f32::MAX, f32::min)).collect::<Vec<_>>();
        let hi = (0..3).map(|c| mesh.positions.iter().map(|p| p[c]).fold(f32::MIN, f32::max)).collect::<Vec<_>>();
        let position = push(floats(&mesh.positions), mesh.positions.len(), "VEC3", 5126, Some((json!(lo), json!(hi))));
        attributes.insert("POSITION".into(), json!(position));
        if !flat {
            let normal = push(floats(&mesh.normals), mesh.normals.len(), "VEC3", 5126, None);
            attributes.insert("NORMAL".into(), json!(normal));
        }
        let indices = push(
            mesh.indices.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
            mesh.indices.len(),
            "SCALAR",
            5123,
            None,
        );
        json_meshes.push(json!({ "primitives": [{ "attributes": attributes, "indices": indices }] }));
    }
    let uri =
        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin));
    let doc = json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": scene_nodes }],
        "nodes": nodes,
        "meshes": json_meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": bin.len(), "uri": uri }],
    });
    (doc, bin)
}

fn write(dir: &Path, name: &str, value: &Value) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(value).unwrap()).unwrap();
    path
}

fn render(scene: &Scene, model: ShadingModel) -> shading_study::Frame {
    let (_, renderer) = crate::common::gpu();
    renderer.render_scene(scene, &load_mesh(scene).unwrap(), model).unwrap()
}

/// Camera and lights every scene of these tests shares: an off-axis view, a point light.
fn stage() -> Value {
    json!({
        "camera": { "eye": [0.6, 0.4, 4.0] },
        "lights": [{ "point": { "position": [0.4, 0.6, 1.5], "intensity": 0.8, "space": "world" } }],
        "image": { "width": 96, "height": 96 },
        "material": { "shininess": 20 }
    })
}

fn scene_with(dir: &Path, name: &str, fields: Value) -> Scene {
    let mut value = stage();
    for (k, v) in fields.as_object().unwrap() {
        value[k] = v.clone();
    }
    load_scene(&write(dir, name, &value)).unwrap()
}

#[test]
fn one_object_in_the_list_renders_as_the_object_does() {
    let dir = tempfile::tempdir().unwrap();
    let transform = json!({ "translation": [0.2, -0.1, 0], "rotation_deg": [10, 20, 30], "scale": [0.8, 0.8, 0.8] });
    let single = scene_with(
        dir.path(),
        "a.json",
        json!({ "object": { "mesh": { "icosphere": { "level": 2 } }, "transform": transform } }),
    );
    let listed = scene_with(
        dir.path(),
        "b.json",
        json!({ "objects": [{ "name": "ball", "mesh": { "icosphere": { "level": 2 } }, "transform": transform }] }),
    );
    for model in ShadingModel::ALL {
        assert!(render(&single, model).color == render(&listed, model).color, "{}", model.name());
    }
}

#[test]
fn gltf_node_transforms_render_as_the_same_objects_written_out() {
    // The same mesh placed by a matrix, by TRS and by a two-level hierarchy (a parent's
    // translation and a child's scale), with values exact in f32 so both routes agree to
    // the bit.
    let dir = tempfile::tempdir().unwrap();
    let quad = plane(2);
    let nodes = json!([
        { "name": "by matrix", "mesh": 0, "matrix": [0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, -0.75, 0.5, 0, 1] },
        { "name": "by TRS", "mesh": 0, "translation": [0.75, 0.5, 0], "rotation": [0, 0, 1, 0], "scale": [0.5, 0.5, 0.5] },
        { "name": "parent", "translation": [0, -0.75, 0.25], "children": [3] },
        { "name": "child", "mesh": 0, "scale": [0.25, 0.5, 1] }
    ]);
    let (doc, _) = gltf(&[&quad], false, nodes, json!([0, 1, 2]));
    write(dir.path(), "quads.gltf", &doc);
    let from_gltf = scene_with(dir.path(), "gltf.json", json!({ "gltf": "quads.gltf" }));
    assert_eq!(from_gltf.object_names(), ["by matrix", "by TRS", "child"]);
    std::fs::write(dir.path().join("quad.obj"), shading_study::mesh::to_obj(&quad, "quad")).unwrap();
    let matrices = [
        [0.5, 0., 0., 0., 0., 0.5, 0., 0., 0., 0., 0.5, 0., -0.75, 0.5, 0., 1.],
        [-0.5, 0., 0., 0., 0., -0.5, 0., 0., 0., 0., 0.5, 0., 0.75, 0.5, 0., 1.],
        [0.25, 0., 0., 0., 0., 0.5, 0., 0., 0., 0., 1., 0., 0., -0.75, 0.25, 1.],
    ];
    // glTF's default material: white, metallic 1, roughness 1 → kd 0, ks 1, shininess 1.
    let material = json!({ "color": [1, 1, 1], "kd": 0, "ks": 1, "shininess": 1 });
    let objects: Vec<Value> = matrices
        .iter()
        .zip(["by matrix", "by TRS", "child"])
        .map(|(m, name)| json!({ "name": name, "mesh": { "obj": "quad.obj" }, "matrix": m, "material": material }))
        .collect();
    let written = scene_with(dir.path(), "written.json", json!({ "objects": objects }));
    for model in ShadingModel::ALL {
        let (a, b) = (render(&from_gltf, model), render(&written, model));
        assert!(a.covered_count() > 500, "the quads are seen");
        assert!(a.color == b.color, "{}: the glTF scene renders differently", model.name());
    }
}

#[test]
fn a_glb_with_two_objects_renders_as_the_json_scene_with_obj_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let (ball, quad) = (shading_study::mesh::icosphere(2), plane(1));
    let nodes = json!([
        { "name": "ball", "mesh": 0, "translation": [0.5, 0, 0], "scale": [0.5, 0.5, 0.5] },
        { "name": "floor", "mesh": 1, "translation": [0, -0.5, 0], "rotation": [0, 0, 0, 1] }
    ]);
    let (mut doc, bin) = gltf(&[&ball, &quad], false, nodes, json!([0, 1]));
    doc["buffers"][0].as_object_mut().unwrap().remove("uri");
    std::fs::write(dir.path().join("two.glb"), glb(&doc, &bin)).unwrap();
    let from_glb = scene_with(
        dir.path(),
        "glb.json",
        json!({ "gltf": "two.glb", "materials": { "ball": { "kd": 0.7, "ks": 0.7, "shininess": 20 }, "floor": { "kd": 0.5, "ks": 0.1 } } }),
    );
    std::fs::write(dir.path().join("ball.obj"), shading_study::mesh::to_obj(&ball, "ball")).unwrap();
    std::fs::write(dir.path().join("floor.obj"), shading_study::mesh::to_obj(&quad, "floor")).unwrap();
    let written = scene_with(
        dir.path(),
        "written.json",
        json!({ "objects": [
            { "name": "ball", "mesh": { "obj": "ball.obj" }, "transform": { "translation": [0.5, 0, 0], "scale": [0.5, 0.5, 0.5] },
              "material": { "color": [1, 1, 1], "kd": 0.7, "ks": 0.7, "shininess": 20 } },
            { "name": "floor", "mesh": { "obj": "floor.obj" }, "transform": { "translation": [0, -0.5, 0] },
              "material": { "color": [1, 1, 1], "kd": 0.5, "ks": 0.1, "shininess": 1 } }
        ] }),
    );
    for model in ShadingModel::ALL {
        assert!(render(&from_glb, model).color == render(&written, model).color, "{}", model.name());
    }
}

/// A binary glTF of `doc` and `bin`.
fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    shading_study::asset::glb_container(doc, bin.to_vec())
}

#[test]
fn a_primitive_without_normals_is_shaded_flat_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let ball = shading_study::mesh::icosphere(1);
    let (doc, _) = gltf(&[&ball], true, json!([{ "name": "gem", "mesh": 0 }]), json!([0]));
    write(dir.path(), "gem.gltf", &doc);
    let scene = scene_with(dir.path(), "gem.json", json!({ "gltf": "gem.gltf" }));
    assert!(scene.objects[0].notes.iter().any(|n| n.contains("flat")), "{:?}", scene.objects[0].notes);
    let mesh = load_mesh(&scene).unwrap();
    assert_eq!(mesh.vertex_count(), 3 * ball.triangle_count(), "de-indexed faces");
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| glam::Vec3::from(mesh.positions[i as usize]));
        let face = (b - a).cross(c - a).normalize();
        for &i in t {
            assert!((glam::Vec3::from(mesh.normals[i as usize]) - face).length() < 1e-6);
        }
    }
}

/// `render` on a scene naming `asset`: exit 2, one line naming `expected`, nothing written.
fn refused(dir: &Path, asset: &str, expected: &str) {
    let scene = write(dir, &format!("{asset}.json"), &json!({ "gltf": asset }));
    let out = dir.join(format!("{asset}-out"));
    let output =
        crate::common::study().args(["render", "--scene"]).arg(&scene).arg("--out").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{asset}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{asset}: {stderr}");
    assert!(lines[0].contains(expected), "{asset}: {stderr}");
    assert!(!out.exists(), "{asset}: wrote {}", out.display());
}

#[test]
fn malformed_gltf_files_are_refused_with_one_line_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let quad = plane(1);
    let one = |doc: &Value, name: &str| write(dir.path(), name, doc);
    // Points.
    let (mut points, _) = gltf(&[&quad], false, json!([{ "mesh": 0 }]), json!([0]));
    points["meshes"][0]["primitives"][0]["mode"] = json!(0);
    one(&points, "points.gltf");
    refused(dir.path(), "points.gltf", "meshes[0].primitives[0].mode");
    // A truncated .glb.
    let (mut doc, bin) = gltf(&[&quad], false, json!([{ "mesh": 0 }]), json!([0]));
    doc["buffers"][0].as_object_mut().unwrap().remove("uri");
    let whole = glb(&doc, &bin);
    std::fs::write(dir.path().join("truncated.glb"), &whole[..whole.len() - 20]).unwrap();
    refused(dir.path(), "truncated.glb", "truncated.glb");
    // A missing buffer file.
    let (mut missing, _) = gltf(&[&quad], false, json!([{ "mesh": 0 }]), json!([0]));
    missing["buffers"][0]["uri"] = json!("quad.bin");
    one(&missing, "missing.gltf");
    refused(dir.path(), "missing.gltf", "buffers[0].uri");
    // An accessor out of its view.
    let (mut range, _) = gltf(&[&quad], false, json!([{ "mesh": 0 }]), json!([0]));
    range["accessors"][0]["count"] = json!(400);
    one(&range, "range.gltf");
    refused(dir.path(), "range.gltf", "accessors[0]");
    // A NaN position.
    let mut nan = quad.clone();
    nan.positions[2][1] = f32::NAN;
    let (doc, _) = gltf(&[&nan], false, json!([{ "mesh": 0 }]), json!([0]));
    let text = serde_json::to_string(&doc).unwrap().replace("NaN", "0").replace("null", "0");
    std::fs::write(dir.path().join("nan.gltf"), text).unwrap();
    refused(dir.path(), "nan.gltf", "not finite");
    // A buffer reaching above the asset's folder.
    let (mut above, _) = gltf(&[&quad], false, json!([{ "mesh": 0 }]), json!([0]));
    above["buffers"][0]["uri"] = json!("../secret.bin");
    one(&above, "above.gltf");
    refused(dir.path(), "above.gltf", "not a file beside the asset");
}

/// An asset the reader refuses: its file name, how it differs from a one-quad asset, and
/// what the one-line error says.
type Refusal = (&'static str, Box<dyn Fn(&mut Value)>, &'static str);

fn refusal(name: &'static str, change: impl Fn(&mut Value) + 'static, expected: &'static str) -> Refusal {
    (name, Box::new(change), expected)
}

/// Refusals of a primitive's data: its indices, normals, positions and their accessors.
fn primitive_refusals() -> Vec<Refusal> {
    let with_mesh = |change: fn(&mut Mesh)| {
        let mut mesh = plane(1);
        change(&mut mesh);
        let doc = gltf(&[&mesh], false, json!([{ "mesh": 0 }]), json!([0])).0;
        move |d: &mut Value| *d = doc.clone()
    };
    vec![
        refusal(
            "index-past.gltf",
            with_mesh(|m| m.indices[4] = 99),
            "meshes[0].primitives[0].indices: index 99 is not below the vertex count 4",
        ),
        refusal(
            "normals.gltf",
            with_mesh(|m| m.normals.truncate(3)),
            "attributes.NORMAL: has a different count than POSITION",
        ),
        refusal("not-three.gltf", with_mesh(|m| m.indices.truncate(5)), "has 5 indices, not a multiple of 3"),
        refusal(
            "no-position.gltf",
            |d| drop(d["meshes"][0]["primitives"][0]["attributes"].as_object_mut().unwrap().remove("POSITION")),
            "POSITION",
        ),
        // Found by the fuzzer: the gltf crate's own validation indexed this before checking it.
        refusal(
            "position-index.gltf",
            |d| d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7),
            "attributes.POSITION: is accessor 7, but the file has 3 accessors",
        ),
        // Found by the fuzzer too: the gltf crate's index reader assumed an integer type.
        refusal(
            "float-indices.gltf",
            |d| {
                // Three floats fill the indices' 12-byte view, so only the type is wrong.
                d["accessors"][2]["componentType"] = json!(5126);
                d["accessors"][2]["count"] = json!(3);
            },
            "indices: is accessor 2, a Scalar of F32; glTF's indices are a SCALAR of unsigned integers",
        ),
        refusal(
            "narrow-stride.gltf",
            |d| d["bufferViews"][0]["byteStride"] = json!(4),
            "accessors[0]: has count 4 and stride 4 for 12-byte elements",
        ),
        refusal("zero-count.gltf", |d| d["accessors"][1]["count"] = json!(0), "accessors[1]"),
        refusal(
            "vec2-positions.gltf",
            |d| d["accessors"][0]["type"] = json!("VEC2"),
            "attributes.POSITION: is accessor 0, a Vec2 of F32; glTF's POSITION is a VEC3 of floats",
        ),
        refusal(
            "normalized-normals.gltf",
            |d| d["accessors"][1]["normalized"] = json!(true),
            "attributes.NORMAL: is accessor 1, a Vec3 of F32; glTF's NORMAL is a VEC3 of floats",
        ),
        refusal(
            "vector-indices.gltf",
            |d| {
                // Two VEC3s of u16 fill the six indices' view: only the type is wrong.
                d["accessors"][2]["type"] = json!("VEC3");
                d["accessors"][2]["count"] = json!(2);
            },
            "indices: is accessor 2, a Vec3 of U16; glTF's indices are a SCALAR of unsigned integers",
        ),
        refusal(
            "short-positions.gltf",
            |d| d["accessors"][0]["componentType"] = json!(5123),
            "attributes.POSITION: is accessor 0, a Vec3 of U16; glTF's POSITION is a VEC3 of floats",
        ),
    ]
}

/// Refusals of where the bytes are: views past their buffer, URIs that are not data or a
/// file beside the asset.
fn buffer_refusals() -> Vec<Refusal> {
    let uri = |uri: &'static str| move |d: &mut Value| d["buffers"][0]["uri"] = json!(uri);
    vec![
        refusal("view-past.gltf", |d| d["bufferViews"][0]["byteLength"] = json!(100_000), "bufferViews[0]"),
        refusal(
            "not-base64.gltf",
            uri("data:application/octet-stream,AAAA"),
            "buffers[0].uri: is a data: URI that is not base64",
        ),
        refusal(
            "bad-base64.gltf",
            uri("data:application/octet-stream;base64,@@@@"),
            "buffers[0].uri: has invalid base64",
        ),
        refusal("web.gltf", uri("https://example.com/quad.bin"), "is not a file beside the asset"),
        refusal(
            "truncated.gltf",
            // The quad's buffer: 4 positions and 4 normals of 12 bytes, 6 u16 indices: 108
            // bytes; its byteLength raised by 4 claims 112.
            |d| {
                let held = d["buffers"][0]["byteLength"].as_u64().unwrap();
                d["buffers"][0]["byteLength"] = json!(held + 4);
            },
            "buffers[0].byteLength: is 112 but the data holds 108 bytes; the buffer is truncated",
        ),
    ]
}

/// Refusals of KHR_lights_punctual's bounds, each on a light node beside the quad.
fn light_refusals() -> Vec<Refusal> {
    let lit = |light: Value| {
        move |d: &mut Value| {
            d["extensionsUsed"] = json!(["KHR_lights_punctual"]);
            d["extensions"] = json!({ "KHR_lights_punctual": { "lights": [light.clone()] } });
            d["nodes"] = json!([{ "mesh": 0 }, { "extensions": { "KHR_lights_punctual": { "light": 0 } } }]);
            d["scenes"][0]["nodes"] = json!([0, 1]);
        }
    };
    vec![
        refusal(
            "range.gltf",
            lit(json!({ "type": "point", "range": -2.0 })),
            "lights[0].range: is -2; give a finite distance > 0",
        ),
        refusal("zero-range.gltf", lit(json!({ "type": "point", "range": 0.0 })), "lights[0].range: is 0; give"),
        refusal(
            "equal-cones.gltf",
            lit(json!({ "type": "spot", "spot": { "innerConeAngle": 0.5, "outerConeAngle": 0.5 } })),
            "lights[0].spot: innerConeAngle 0.5 and outerConeAngle 0.5 are not",
        ),
        refusal(
            "intensity.gltf",
            lit(json!({ "type": "point", "intensity": -1.0 })),
            "lights[0].intensity: is -1; give a finite intensity ≥ 0",
        ),
        refusal(
            "cone.gltf",
            lit(json!({ "type": "spot", "spot": { "innerConeAngle": 1.0, "outerConeAngle": 0.5 } })),
            "lights[0].spot: innerConeAngle 1 and outerConeAngle 0.5 are not 0 ≤ inner < outer ≤ π/2",
        ),
        refusal(
            "wide-cone.gltf",
            lit(json!({ "type": "spot", "spot": { "innerConeAngle": 0.2, "outerConeAngle": 2.0 } })),
            "outerConeAngle 2 are not",
        ),
    ]
}

/// Refusals of a node graph that is not trees.
fn node_refusals() -> Vec<Refusal> {
    let nodes = |nodes: Value, roots: Value| {
        move |d: &mut Value| {
            d["nodes"] = nodes.clone();
            d["scenes"][0]["nodes"] = roots.clone();
        }
    };
    vec![
        refusal(
            "cycle.gltf",
            nodes(json!([{ "mesh": 0, "children": [1] }, { "children": [0] }]), json!([0])),
            "is its own ancestor",
        ),
        refusal("self.gltf", nodes(json!([{ "mesh": 0, "children": [0] }]), json!([0])), "nodes[0]"),
        refusal(
            "twice.gltf",
            nodes(json!([{ "children": [1, 1] }, { "mesh": 0 }]), json!([0])),
            "nodes[0].children: lists node 1 twice",
        ),
        refusal(
            "two-parents.gltf",
            nodes(json!([{ "children": [2] }, { "children": [2] }, { "mesh": 0 }]), json!([0, 1])),
            "nodes[1].children: lists node 2, which is already node 0's child",
        ),
        refusal(
            "child-as-root.gltf",
            nodes(json!([{ "children": [1] }, { "mesh": 0 }]), json!([0, 1])),
            "scenes[0].nodes: lists node 1, which is node 0's child",
        ),
    ]
}

#[test]
fn every_refusal_of_a_gltf_reader_names_its_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = gltf(&[&plane(1)], false, json!([{ "mesh": 0 }]), json!([0])).0;
    let lights = light_refusals();
    let light_files: Vec<&str> = lights.iter().map(|(name, _, _)| *name).collect();
    for (name, change, expected) in
        primitive_refusals().into_iter().chain(buffer_refusals()).chain(lights).chain(node_refusals())
    {
        let mut doc = base.clone();
        change(&mut doc);
        write(dir.path(), name, &doc);
        refused(dir.path(), name, expected);
    }
    // A light's refusal names the asset and the light there, not the scene that reads it.
    for name in light_files {
        refused(dir.path(), name, &format!("{name}: extensions.KHR_lights_punctual.lights[0]"));
    }
}

/// A long chain of nodes (each the only child of the one before) is read in one pass, and
/// a cycle anywhere in it is refused at once: the walk is bounded by the node count.
#[test]
fn a_deep_node_chain_is_read_and_a_cycle_in_it_refused() {
    let dir = tempfile::tempdir().unwrap();
    let quad = plane(1);
    let depth = 5000;
    let mut chain: Vec<Value> = (0..depth).map(|k| json!({ "children": [k + 1] })).collect();
    chain.push(json!({ "name": "leaf", "mesh": 0 }));
    let (doc, _) = gltf(&[&quad], false, json!(chain), json!([0]));
    write(dir.path(), "chain.gltf", &doc);
    let scene = scene_with(dir.path(), "chain.json", json!({ "gltf": "chain.gltf" }));
    assert_eq!(scene.object_names(), ["leaf"]);
    let mut looped = doc.clone();
    looped["nodes"][depth] = json!({ "name": "leaf", "mesh": 0, "children": [0] });
    write(dir.path(), "looped.gltf", &looped);
    refused(dir.path(), "looped.gltf", "is its own ancestor");
}

#[test]
fn the_plan_lights_a_matte_floor_per_vertex_and_a_glossy_ball_per_fragment() {
    // A flat, matte floor under the directional light alone is one colour, which Gouraud
    // on two triangles reproduces exactly; a glossy ball close to a point light has a
    // highlight its 162 vertices cannot carry.
    let dir = tempfile::tempdir().unwrap();
    let scene = load_scene(&write(
        dir.path(),
        "plan.json",
        &json!({
            "objects": [
                { "name": "floor", "mesh": { "plane": { "quads": 1 } }, "transform": { "translation": [0, -0.2, -0.5], "scale": [1.6, 1.6, 1] },
                  "material": { "color": "#8080ff", "kd": 0.8, "ks": 0 } },
                { "name": "ball", "mesh": { "icosphere": { "level": 2 } }, "transform": { "scale": [0.5, 0.5, 0.5] },
                  "material": { "ks": 0.9, "shininess": 200 } }
            ],
            "directional_light": { "direction": [0, 0, 1] },
            "image": { "width": 128, "height": 128 }
        }),
    ))
    .unwrap();
    let (ctx, renderer) = crate::common::gpu();
    let planned = shading_study::plan(ctx, renderer, "plan", &scene, &Budget::default(), 2, 2).unwrap();
    let report = &planned.report;
    let chosen: Vec<(&str, PlanShading)> = report.objects.iter().map(|o| (o.name.as_str(), o.chosen)).collect();
    assert_eq!(chosen, [("floor", PlanShading::Gouraud { subdivide: 0 }), ("ball", PlanShading::Phong)]);
    assert_eq!(report.objects[0].vertices, 4);
    assert!(report.plan.failures.is_empty(), "the plan as one image: {:?}", report.plan.failures);
    assert!(!report.all_gouraud.failures.is_empty(), "all-Gouraud fails on the ball");
    assert!(report.plan.evaluations < report.all_phong.evaluations, "the floor's pixels are saved");
    // The floor's pixels are the plan's saving: its evaluations drop from its pixels to 4.
    let floor_pixels = report.objects[0].pixels;
    assert_eq!(report.plan.evaluations, report.all_phong.evaluations - floor_pixels + 4);
    // Object ids cover exactly the covered pixels.
    let covered = planned.frames.1.covered_count();
    assert_eq!(planned.object_ids.iter().filter(|&&id| id > 0).count(), covered);
}

#[test]
fn a_plans_subdivided_options_light_the_subdivided_meshes_vertices_and_flip_where_the_budget_asks() {
    // Midpoint subdivision adds a vertex per edge (V' = V + E, E' = 2E + 3F): an icosphere
    // of level 1 (42 vertices, 120 edges, 80 faces) has 162, then 642; a plane of one quad
    // (4, 5, 2) has 9, then 25.
    let dir = tempfile::tempdir().unwrap();
    let ball = json!({ "mesh": { "icosphere": { "level": 1 } }, "transform": { "scale": [0.5, 0.5, 0.5] } });
    let glossy = json!({ "ks": 0.5, "shininess": 10 });
    let mut named = ball.clone();
    named["name"] = json!("ball");
    named["material"] = glossy.clone();
    let floor = json!({ "name": "floor", "mesh": { "plane": { "quads": 1 } },
                        "transform": { "translation": [0, -0.2, -0.5], "scale": [1.6, 1.6, 1] },
                        "material": { "color": "#8080ff", "kd": 0.8, "ks": 0 } });
    let light = json!({ "direction": [0.3, 0.4, 1] });
    let image = json!({ "width": 64, "height": 64 });
    let two = json!({ "objects": [named, floor], "directional_light": light, "image": image });
    let one = json!({ "object": ball, "material": glossy, "directional_light": light, "image": image });
    let (ctx, renderer) = crate::common::gpu();
    let by_level = |o: &shading_study::report::ObjectPlan| -> Vec<(u32, u64)> {
        o.options
            .iter()
            .filter_map(|p| match p.shading {
                PlanShading::Gouraud { subdivide } => Some((subdivide, p.evaluations)),
                _ => None,
            })
            .collect()
    };
    // FLIP, which this budget asks for, is computed for every option; the default budget's
    // plan computes none.
    let budget = Budget { flip_mean: Some(1.0), ..Budget::default() };
    let scene = load_scene(&write(dir.path(), "two.json", &two)).unwrap();
    let planned = shading_study::plan(ctx, renderer, "two", &scene, &budget, 2, 1).unwrap();
    let report = &planned.report;
    // Each covered pixel is one object's.
    assert_eq!(report.objects.iter().map(|o| o.pixels).sum::<u64>(), planned.frames.1.covered_count() as u64);
    assert!(report.objects.iter().all(|o| o.pixels > 0));
    assert_eq!(by_level(&report.objects[0]), [(0, 42), (1, 162), (2, 642)]);
    assert_eq!(by_level(&report.objects[1]), [(0, 4), (1, 9), (2, 25)]);
    for o in &report.objects {
        for p in &o.options {
            let flip = p.measured.flip_mean;
            assert!(flip.is_some_and(|f| (0.0..=1.0).contains(&f)), "{}: {:?}: {flip:?}", o.name, p.shading);
        }
    }
    // The ball is refined for the plan's budget: for one half the default's, further than
    // for the default's (the FLIP criterion above is met by any image).
    let refined = |report: &shading_study::report::PlanReport| {
        report.objects[0].options.iter().find(|p| p.shading == PlanShading::GouraudRefined).unwrap().evaluations
    };
    let loose = refined(report);
    let strict = Budget {
        p99: Budget::default().p99 / 2.0,
        highlight_max: Budget::default().highlight_max / 2.0,
        ..Budget::default()
    };
    let report = shading_study::plan(ctx, renderer, "strict", &scene, &strict, 0, 1).unwrap().report;
    assert!(refined(&report) > loose, "{} vertices for half the budget, {loose} for the default", refined(&report));
    // One object alone (`object`, not `objects`): the same counts.
    let scene = load_scene(&write(dir.path(), "one.json", &one)).unwrap();
    let report = shading_study::plan(ctx, renderer, "one", &scene, &Budget::default(), 2, 1).unwrap().report;
    assert_eq!(by_level(&report.objects[0]), [(0, 42), (1, 162), (2, 642)]);
    assert!(report.objects[0].options.iter().all(|p| p.measured.flip_mean.is_none()));
}

/// The Khronos glTF-Validator's verdict on `file`: (errors, its report line).
fn validate(file: &Path) -> (bool, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/node/validate.mjs");
    let output = std::process::Command::new("node").arg(&script).arg(file).output().unwrap_or_else(|e| {
        panic!("node cannot run ({e}); install Node.js and run `npm ci --prefix tests/node` (see README, Set-up)")
    });
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("ERR_MODULE_NOT_FOUND"),
        "gltf-validator is not installed: run `npm ci --prefix tests/node` (see README, Set-up)"
    );
    (output.status.success(), format!("{stdout}{stderr}"))
}

#[test]
fn refine_of_a_gltf_scene_writes_a_valid_glb_that_renders_as_its_obj() {
    // Two objects without node transforms, so refined.obj (world space) and refined.glb
    // (object space and identity nodes) hold the same numbers; one material for both, so
    // the OBJ's single object draws them alike.
    let dir = tempfile::tempdir().unwrap();
    let mut ball = shading_study::mesh::icosphere(1);
    for p in &mut ball.positions {
        *p = [0.35 * p[0] + 0.3, 0.35 * p[1], 0.35 * p[2] + 0.4];
    }
    let quad = plane(1);
    let (doc, _) = gltf(
        &[&quad, &ball],
        false,
        json!([{ "name": "floor", "mesh": 0 }, { "name": "ball", "mesh": 1 }]),
        json!([0, 1]),
    );
    write(dir.path(), "two.gltf", &doc);
    let material = json!({ "color": "#40c040", "kd": 0.7, "ks": 0.5, "shininess": 30 });
    let camera = json!({ "eye": [0.3, 0.2, 3.2] });
    let lights = json!([{ "point": { "position": [-0.2, 0.1, 0.6], "intensity": 0.3, "space": "world" } }]);
    let scene = write(
        dir.path(),
        "two.json",
        &json!({ "gltf": "two.gltf", "camera": camera, "lights": lights, "materials": { "floor": material, "ball": material },
                 "image": { "width": 64, "height": 64 } }),
    );
    let out = dir.path().join("refined");
    let output = crate::common::study()
        .args(["refine", "--quiet", "--max-uniform-level", "1", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(matches!(output.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&output.stderr));
    let glb = out.join("refined.glb");
    let (valid, report) = validate(&glb);
    assert!(valid, "refined.glb: {report}");
    assert!(report.contains("\"errors\":0"), "{report}");
    let refined = std::fs::read_to_string(out.join("refine.json")).unwrap();
    assert!(refined.contains("\"iterations\""), "the refinement ran");
    let from_glb = scene_with(
        dir.path(),
        "from-glb.json",
        json!({ "gltf": glb, "camera": camera, "lights": lights, "materials": { "floor": material, "ball": material },
                "image": { "width": 64, "height": 64 } }),
    );
    let from_obj = scene_with(
        dir.path(),
        "from-obj.json",
        json!({ "object": { "mesh": { "obj": out.join("refined.obj") } }, "camera": camera, "lights": lights, "material": material,
                "image": { "width": 64, "height": 64 } }),
    );
    assert_eq!(load_mesh(&from_glb).unwrap().vertex_count(), load_mesh(&from_obj).unwrap().vertex_count());
    for model in ShadingModel::ALL {
        let (a, b) = (render(&from_glb, model), render(&from_obj, model));
        assert!(a.covered_count() > 200);
        assert!(a.color == b.color, "{}: refined.glb and refined.obj render differently", model.name());
    }
}

#[test]
fn a_case_of_several_objects_is_judged_per_object_and_maps_them() {
    let dir = tempfile::tempdir().unwrap();
    let suite = write(
        dir.path(),
        "suite.json",
        &json!({ "sweeps": [{ "name": "pair", "scene": {
            "objects": [
                { "name": "floor", "mesh": { "plane": { "quads": 1 } }, "transform": { "translation": [0, -0.2, -0.5], "scale": [1.6, 1.6, 1] },
                  "material": { "kd": 0.8, "ks": 0 } },
                { "name": "ball", "mesh": { "icosphere": { "level": 2 } }, "transform": { "scale": [0.5, 0.5, 0.5] },
                  "material": { "ks": 0.9, "shininess": 200 } }
            ],
            "directional_light": { "direction": [0, 0, 1] },
            "image": { "width": 96, "height": 96 }
        } }] }),
    );
    let out = dir.path().join("out");
    let outcome = crate::common::run_quick(&suite, &out).unwrap();
    let metrics = outcome.summary.cases[0].result().expect("the case ran");
    let objects = &metrics.objects;
    assert_eq!(objects.iter().map(|o| o.name.as_str()).collect::<Vec<_>>(), ["floor", "ball"]);
    // Every covered pixel belongs to exactly one object.
    assert_eq!(objects.iter().map(|o| o.pixels).sum::<u64>(), metrics.covered_pixels);
    // The matte floor under a directional light is one colour: Gouraud is exact there.
    assert_eq!(objects[0].gouraud.max, 0.0, "{:?}", objects[0].gouraud);
    assert!(objects[0].failures.is_empty());
    assert!(!objects[1].failures.is_empty(), "the glossy ball's highlight is Gouraud's failure");
    let map = image::open(out.join("pair").join("objects.png")).unwrap().to_rgb8();
    assert_eq!(map.dimensions(), (96, 96));
    assert_eq!(map.get_pixel(0, 0).0, [0, 0, 0], "no object in the corner");
}

#[test]
fn the_shipped_asset_brings_its_camera_lights_and_materials() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = load_scene(&root.join("assets/scenes/still-life.json")).unwrap();
    assert_eq!(scene.object_names(), ["floor", "hero", "pebble"]);
    // The camera node: at (0, 0.55, 3.2), turned 12° down, yfov 0.75 rad.
    let eye = glam::DVec3::from_array(scene.camera.eye);
    assert!((eye - glam::DVec3::new(0.0, 0.55, 3.2)).length() < 1e-6, "{eye}");
    let forward = (glam::DVec3::from_array(scene.camera.target) - eye).normalize();
    assert!((forward.y - (-12f64).to_radians().sin()).abs() < 1e-6, "{forward}");
    assert!((scene.camera.fov_y_deg - 0.75f64.to_degrees()).abs() < 1e-4);
    // A sun, a key spot of 9°–12° and a fill point light, as the nodes place them.
    let kinds: Vec<&str> = scene
        .lights
        .iter()
        .map(|l| match l {
            shading_study::Light::Directional(_) => "directional",
            shading_study::Light::Point(_) => "point",
            shading_study::Light::Spot(_) => "spot",
        })
        .collect();
    assert_eq!(kinds, ["directional", "spot", "point"]);
    if let shading_study::Light::Spot(spot) = &scene.lights[1] {
        assert!((spot.inner_cone_deg - 9.0).abs() < 1e-4 && (spot.outer_cone_deg - 12.0).abs() < 1e-4);
        let d = glam::DVec3::from_array(spot.direction);
        assert!((d - glam::DVec3::new(0.0, 0.15, -1.0).normalize()).length() < 1e-6, "{d}");
    }
    // The hero's metallic 0.6, roughness 0.25: kd = 0.4, ks = 0.04 + 0.96·0.6, and
    // m = (2/α² − 2)/4 with α = 0.25² = 0.0625: (512 − 2)/4 = 127.5.
    let hero = scene.object_scene(1).material;
    assert!((hero.kd - 0.4).abs() < 1e-6 && (hero.ks - 0.616).abs() < 1e-6, "{hero:?}");
    assert!((hero.shininess - 127.5).abs() < 1e-3, "{}", hero.shininess);
    // The scene replaces the floor's ks, and only that.
    let floor = scene.object_scene(0).material;
    assert_eq!(floor.ks, 0.0);
    assert!((floor.kd - 1.0).abs() < 1e-9);
}

#[test]
fn strips_and_fans_become_triangle_lists_wound_as_gltf_says() {
    let dir = tempfile::tempdir().unwrap();
    // A unit quad facing +z, its corners in strip order and in fan order.
    let corners = |order: [[f32; 3]; 4]| Mesh {
        positions: order.to_vec(),
        normals: vec![[0.0, 0.0, 1.0]; 4],
        indices: vec![0, 1, 2, 3],
        ..Default::default()
    };
    let strip = corners([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    let fan = corners([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]);
    for (name, mesh, mode, expected) in
        [("strip", &strip, 5, [0u32, 1, 2, 2, 1, 3]), ("fan", &fan, 6, [1, 2, 0, 2, 3, 0])]
    {
        let (mut doc, _) = gltf(&[mesh], false, json!([{ "name": name, "mesh": 0 }]), json!([0]));
        doc["meshes"][0]["primitives"][0]["mode"] = json!(mode);
        write(dir.path(), &format!("{name}.gltf"), &doc);
        let scene = scene_with(dir.path(), &format!("{name}.json"), json!({ "gltf": format!("{name}.gltf") }));
        let loaded = load_mesh(&scene).unwrap();
        assert_eq!(loaded.indices, expected, "{name}");
        // Both triangles counter-clockwise seen from +z, where their normals point.
        for t in loaded.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| glam::Vec3::from(loaded.positions[i as usize]));
            assert!((b - a).cross(c - a).z > 0.0, "{name}: triangle {t:?} faces away");
        }
    }
}

#[test]
fn without_a_camera_the_view_frames_the_assets_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let ball = shading_study::mesh::icosphere(1);
    let nodes = json!([{ "name": "far ball", "mesh": 0, "translation": [4, 2, -3], "scale": [2, 2, 2] }]);
    let (doc, _) = gltf(&[&ball], false, nodes, json!([0]));
    write(dir.path(), "far.gltf", &doc);
    let scene = load_scene(&write(dir.path(), "far.json", &json!({ "gltf": "far.gltf" }))).unwrap();
    let target = glam::DVec3::from_array(scene.camera.target);
    assert!((target - glam::DVec3::new(4.0, 2.0, -3.0)).length() < 0.05, "looks at the bounds' centre: {target}");
    // From down +z, far enough that the bounds' sphere (half their diagonal) with a tenth
    // to spare fills a 45° field of view: d = 1.1 r / sin 22.5°.
    let placed: Vec<glam::DVec3> = ball
        .positions
        .iter()
        .map(|p| glam::DVec3::new(4.0, 2.0, -3.0) + 2.0 * glam::Vec3::from(*p).as_dvec3())
        .collect();
    let (lo, hi) =
        placed.iter().fold((glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY), |(a, b), &p| (a.min(p), b.max(p)));
    let distance = 1.1 * (0.5 * (hi - lo).length()) / 22.5f64.to_radians().sin();
    let eye = glam::DVec3::from_array(scene.camera.eye);
    assert!((eye - (0.5 * (lo + hi) + glam::DVec3::new(0.0, 0.0, distance))).length() < 1e-5, "{eye} at {distance}");
    assert_eq!(scene.camera.fov_y_deg, 45.0);
    // Its clip planes hold the sphere: near 1.5 r in front of the centre, far 2 r behind it.
    let r = 0.5 * (hi - lo).length();
    assert!((scene.camera.near - (distance - 1.5 * r)).abs() < 1e-5, "{}", scene.camera.near);
    assert!((scene.camera.far - (distance + 2.0 * r)).abs() < 1e-5, "{}", scene.camera.far);
    // Every vertex, placed, lands inside the image and between the clip planes.
    let clip = scene.projection_matrix() * scene.view_matrix() * scene.object_scene(0).model_matrix();
    for p in &ball.positions {
        let c = clip * glam::Vec3::from(*p).as_dvec3().extend(1.0);
        let ndc = c.truncate() / c.w;
        assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0 && (0.0..1.0).contains(&ndc.z), "{ndc} is outside the view");
    }
    // A camera given by the scene wins over the framing.
    let given = load_scene(&write(
        dir.path(),
        "given.json",
        &json!({ "gltf": "far.gltf", "camera": { "eye": [0, 0, 9], "target": [4, 2, -3] } }),
    ))
    .unwrap();
    assert_eq!(given.camera.eye, [0.0, 0.0, 9.0]);
}

#[test]
fn a_textured_material_uses_its_factors_and_says_its_textures_are_not_sampled() {
    let dir = tempfile::tempdir().unwrap();
    let quad = plane(1);
    let (mut doc, _) = gltf(&[&quad], false, json!([{ "name": "tiles", "mesh": 0 }]), json!([0]));
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    // The image is never read: a missing file is no error.
    doc["images"] = json!([{ "uri": "tiles.png" }]);
    doc["textures"] = json!([{ "source": 0 }]);
    doc["materials"] = json!([{ "pbrMetallicRoughness": {
        "baseColorFactor": [0.5, 0.25, 1, 1], "baseColorTexture": { "index": 0 }, "metallicFactor": 0, "roughnessFactor": 0.5 } }]);
    write(dir.path(), "tiles.gltf", &doc);
    let scene = scene_with(dir.path(), "tiles.json", json!({ "gltf": "tiles.gltf" }));
    assert!(
        scene.objects[0].notes.iter().any(|n| n.contains("textures are not sampled")),
        "{:?}",
        scene.objects[0].notes
    );
    let material = scene.object_scene(0).material;
    assert_eq!(material.color.0, [0.5, 0.25, 1.0]);
    // roughness 0.5: α = 0.25, m = (2/0.0625 − 2)/4 = 7.5.
    assert!((material.shininess - 7.5).abs() < 1e-9 && material.kd == 1.0, "{material:?}");
    // Each of the other texture slots alone says so too; a material without one does not.
    let slots = [
        ("metallic-roughness", json!({ "pbrMetallicRoughness": { "metallicRoughnessTexture": { "index": 0 } } })),
        ("normal", json!({ "normalTexture": { "index": 0 } })),
        ("occlusion", json!({ "occlusionTexture": { "index": 0 } })),
        ("emissive", json!({ "emissiveTexture": { "index": 0 } })),
        ("none", json!({ "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.25, 1, 1] } })),
    ];
    for (slot, material) in slots {
        doc["materials"] = json!([material]);
        write(dir.path(), &format!("{slot}.gltf"), &doc);
        let scene = scene_with(dir.path(), &format!("{slot}.json"), json!({ "gltf": format!("{slot}.gltf") }));
        let says = scene.objects[0].notes.iter().any(|n| n.contains("textures are not sampled"));
        assert_eq!(says, slot != "none", "{slot}: {:?}", scene.objects[0].notes);
    }
}

#[test]
fn a_cameras_clip_planes_are_its_own_or_far_at_ten_thousand_times_near() {
    let dir = tempfile::tempdir().unwrap();
    let quad = plane(1);
    let nodes = json!([{ "mesh": 0 }, { "camera": 0, "translation": [0, 0, 5] }]);
    let (mut doc, _) = gltf(&[&quad], false, nodes, json!([0, 1]));
    for (k, (perspective, far)) in
        [(json!({ "yfov": 0.8, "znear": 0.25 }), 2500.0), (json!({ "yfov": 0.8, "znear": 0.25, "zfar": 40 }), 40.0)]
            .into_iter()
            .enumerate()
    {
        doc["cameras"] = json!([{ "type": "perspective", "perspective": perspective }]);
        write(dir.path(), &format!("camera-{k}.gltf"), &doc);
        let scene =
            load_scene(&write(dir.path(), &format!("camera-{k}.json"), &json!({ "gltf": format!("camera-{k}.gltf") })))
                .unwrap();
        assert_eq!((scene.camera.near, scene.camera.far), (0.25, far), "{doc}");
        assert_eq!(scene.camera.eye, [0.0, 0.0, 5.0]);
    }
}

#[test]
fn a_mesh_of_several_primitives_gives_one_object_each_named_by_its_index() {
    let dir = tempfile::tempdir().unwrap();
    let quad = plane(1);
    let (mut doc, _) = gltf(&[&quad], false, json!([{ "name": "tiles", "mesh": 0 }]), json!([0]));
    write(dir.path(), "one.gltf", &doc);
    let one = scene_with(dir.path(), "one.json", json!({ "gltf": "one.gltf" }));
    let primitive = doc["meshes"][0]["primitives"][0].clone();
    doc["meshes"][0]["primitives"] = json!([primitive.clone(), primitive]);
    write(dir.path(), "two.gltf", &doc);
    let two = scene_with(dir.path(), "two.json", json!({ "gltf": "two.gltf" }));
    let names = |s: &Scene| s.objects.iter().map(|o| o.name.clone()).collect::<Vec<_>>();
    let base = names(&one).pop().unwrap();
    assert_eq!(names(&two), [format!("{base} #0"), format!("{base} #1")]);
    // Three nodes of one name: numbered from the second, each name its own.
    let (doc, _) = gltf(
        &[&quad],
        false,
        json!([{ "name": "tile", "mesh": 0 }, { "name": "tile", "mesh": 0 }, { "name": "tile", "mesh": 0 }]),
        json!([0, 1, 2]),
    );
    write(dir.path(), "three.gltf", &doc);
    let three = scene_with(dir.path(), "three.json", json!({ "gltf": "three.gltf" }));
    assert_eq!(names(&three), ["tile", "tile (2)", "tile (3)"]);
}

#[test]
fn bad_object_lists_name_the_field_and_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (json!({ "objects": [{ "name": "" }] }), "objects[0].name", "name the object"),
        (json!({ "objects": [{ "name": "a" }, { "name": "a" }] }), "objects[1].name", "its own name"),
        (json!({ "object": { "subdivide": 1 }, "objects": [{ "name": "a" }] }), "object", "into the `objects` list"),
        (json!({ "objects": [{ "name": "a", "material": { "kd": -1 } }] }), "objects[0].material.kd", ""),
        (json!({ "objects": [{ "name": "a" }], "materials": { "b": { "ks": 0 } } }), "materials.b", "use one of a"),
        (
            json!({ "objects": [{ "name": "a", "matrix": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1] }] }),
            "objects[0].matrix",
            "invertible",
        ),
    ];
    for (k, (scene, field, fix)) in cases.into_iter().enumerate() {
        let path = write(dir.path(), &format!("bad-{k}.json"), &scene);
        let error = load_scene(&path).unwrap_err().to_string();
        assert!(error.contains(&format!(": {field}: ")), "{scene}: {error}");
        assert!(error.contains(fix), "{scene}: {error}");
        assert_eq!(error.lines().count(), 1, "{error}");
    }
}

#[test]
fn a_tessellation_sweep_of_several_objects_is_judged_per_object_against_its_reference() {
    let dir = tempfile::tempdir().unwrap();
    let suite = write(
        dir.path(),
        "suite.json",
        &json!({ "sweeps": [{ "name": "ball-level", "parameter": "objects.1.mesh.icosphere.level", "values": [1, 4],
            "scene": {
                "objects": [
                    { "name": "floor", "mesh": { "plane": { "quads": 1 } }, "transform": { "translation": [0, -0.2, -0.5], "scale": [1.6, 1.6, 1] },
                      "material": { "kd": 0.8, "ks": 0 } },
                    { "name": "ball", "mesh": { "icosphere": { "level": 1 } }, "transform": { "scale": [0.5, 0.5, 0.5] },
                      "material": { "ks": 0.9, "shininess": 200 } }
                ],
                "directional_light": { "direction": [0, 0, 1] },
                "image": { "width": 96, "height": 96 }
            } }] }),
    );
    let outcome = crate::common::run_quick(&suite, &dir.path().join("out")).unwrap();
    let coarse = outcome.summary.cases.iter().find(|c| c.value == Some(1.0)).unwrap().result().unwrap();
    let against = &coarse.against_reference;
    assert_eq!(against.reference, "ball-level/level-4");
    let names: Vec<&str> = against.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["floor", "ball"]);
    // The floor is the same quad in both cases, one colour: nothing differs on it.
    assert_eq!(against.objects[0].gouraud.max, 0.0, "{:?}", against.objects[0]);
    assert_eq!(against.objects[0].phong.max, 0.0);
    // The coarse ball's facets and lost highlight are the error, on the ball alone.
    assert!(against.objects[1].gouraud.highlight_max > 0.1, "{:?}", against.objects[1].gouraud);
    assert!(against.objects[1].phong.p99 > 0.0, "Phong on 80 facets is not the finer sphere");
}

#[test]
fn a_plan_for_declared_views_judges_every_option_at_its_worst_view() {
    // The same floor and a glossier ball, turning a full circle about y: each option is
    // judged at 8 views of the turn, so its measures are at least those of the scene's own
    // view (0°, one of them), and the flat, matte floor stays per vertex in every one.
    let dir = tempfile::tempdir().unwrap();
    let scene = |views: bool| {
        let mut value = json!({
            "objects": [
                { "name": "floor", "mesh": { "plane": { "quads": 1 } }, "transform": { "translation": [0, -0.2, -0.5], "scale": [1.6, 1.6, 1] },
                  "material": { "color": "#8080ff", "kd": 0.8, "ks": 0 } },
                { "name": "ball", "mesh": { "icosphere": { "level": 2 } }, "transform": { "translation": [0.2, 0, 0], "scale": [0.5, 0.5, 0.5] },
                  "material": { "ks": 0.9, "shininess": 30 } }
            ],
            "directional_light": { "direction": [0.3, 0.4, 1] },
            "image": { "width": 96, "height": 96 }
        });
        if views {
            value["views"] = json!({ "rotation_y_deg": [0, 360] });
        }
        load_scene(&write(dir.path(), if views { "turning.json" } else { "still.json" }, &value)).unwrap()
    };
    let (ctx, renderer) = crate::common::gpu();
    let still = shading_study::plan(ctx, renderer, "still", &scene(false), &Budget::default(), 1, 1).unwrap().report;
    let turning = shading_study::plan(ctx, renderer, "turning", &scene(true), &Budget::default(), 1, 1).unwrap().report;
    assert!(still.views.is_empty());
    let names: Vec<String> = (0..8).map(|k| format!("rotation_y_deg={}", 45 * k)).collect();
    assert_eq!(turning.views, names);
    assert_eq!(turning.objects[0].chosen, PlanShading::Gouraud { subdivide: 0 });
    for (s, t) in still.objects.iter().zip(&turning.objects) {
        // Every option the still scene tried, the turning one tried too (it stops adding
        // levels no earlier); the refined mesh is another mesh for other views.
        for a in s.options.iter().filter(|a| a.shading != PlanShading::GouraudRefined) {
            let b = t.options.iter().find(|b| b.shading == a.shading).expect("tried while turning too");
            assert!(b.measured.highlight_max >= a.measured.highlight_max, "{} {:?}", s.name, a.shading);
            assert!(b.measured.p99 >= a.measured.p99, "{} {:?}", s.name, a.shading);
            assert!(b.failures.len() >= a.failures.len(), "{} {:?}", s.name, a.shading);
        }
    }
}

#[test]
fn materials_are_replaced_by_the_gltf_materials_name_or_the_objects_and_the_objects_wins() {
    let dir = tempfile::tempdir().unwrap();
    let (ball, quad) = (shading_study::mesh::icosphere(1), plane(1));
    let nodes = json!([{ "name": "ball", "mesh": 0 }, { "name": "floor", "mesh": 1, "translation": [0, -1, 0] }]);
    let (mut doc, _) = gltf(&[&ball, &quad], false, nodes, json!([0, 1]));
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    doc["meshes"][1]["primitives"][0]["material"] = json!(1);
    doc["materials"] = json!([{ "name": "Steel" }, { "name": "Wood" }]);
    write(dir.path(), "two.gltf", &doc);
    let ks = |materials: Value| {
        let scene = scene_with(dir.path(), "s.json", json!({ "gltf": "two.gltf", "materials": materials }));
        let ks = |k: usize| (scene.object_scene(k).material.ks * 1e6).round() / 1e6;
        (ks(0), ks(1))
    };
    // Untouched, a glTF default material (metallic 1): ks = 0.04 + 0.96 · 1 = 1.
    assert_eq!(ks(json!({})), (1.0, 1.0));
    // By the glTF material's name, by the object's, and both for one object: its own wins.
    assert_eq!(ks(json!({ "Wood": { "ks": 0.25 } })), (1.0, 0.25));
    assert_eq!(ks(json!({ "ball": { "ks": 0.5 } })), (0.5, 1.0));
    assert_eq!(ks(json!({ "ball": { "ks": 0.5 }, "Steel": { "ks": 0.125 } })), (0.5, 1.0));
    // A name that is neither: both sets listed.
    let mut value = stage();
    value["gltf"] = json!("two.gltf");
    value["materials"] = json!({ "Brass": { "ks": 0 } });
    let error = load_scene(&write(dir.path(), "brass.json", &value)).unwrap_err().to_string();
    assert!(error.contains("materials.Brass"), "{error}");
    assert!(error.contains("ball, floor (objects) or Steel, Wood (the glTF's materials)"), "{error}");
}

/// `plan` as a user runs it: its exit code, and the shading plan.json chose per object.
fn plan_cli(dir: &Path, scene: &str) -> (Option<i32>, Value) {
    let out = dir.join(format!("{scene}-plan"));
    let output = crate::common::study()
        .args(["plan", "--quiet", "--repetitions", "2", "--scene"])
        .arg(dir.join(scene))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.trim().is_empty(), "{scene}: {stderr}");
    let plan: Value = serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    (output.status.code(), plan)
}

fn chosen(plan: &Value) -> Vec<(String, Value)> {
    plan["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| (o["name"].as_str().unwrap().to_owned(), o["chosen"].clone()))
        .collect()
}

#[test]
fn plan_from_the_command_line_keeps_gouraud_where_it_holds_and_refines_or_shades_per_fragment_where_not() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/gltf/still-life.glb"), d.join("still-life.glb"))
        .unwrap();
    let floor = json!({ "name": "floor", "mesh": { "plane": { "quads": 1 } },
        "transform": { "translation": [0, -0.2, -0.5], "scale": [1.6, 1.6, 1] },
        "material": { "color": "#8080ff", "kd": 0.8, "ks": 0 } });
    let ball = |level: u32, material: Value| {
        json!({ "name": "ball", "mesh": { "icosphere": { "level": level } }, "transform": { "scale": [0.5, 0.5, 0.5] },
                "material": material })
    };
    // Matte: a flat floor is one colour per vertex and a 642-vertex ball's diffuse shading
    // interpolates within the budget, with fewer vertices than its 1 500 pixels.
    let matte = json!({ "objects": [floor, ball(3, json!({ "ks": 0 }))],
        "directional_light": { "direction": [0.2, 0.3, 1] }, "image": { "width": 128, "height": 128 } });
    write(d, "matte.json", &matte);
    // Glossy: the ball's shininess-200 highlight is far narrower than its 162 vertices' spacing.
    let glossy = json!({ "objects": [floor, ball(2, json!({ "ks": 0.9, "shininess": 200 }))],
        "directional_light": { "direction": [0, 0, 1] }, "image": { "width": 64, "height": 64 } });
    write(d, "glossy.json", &glossy);
    // The still life: a point light's pool on the floor's two triangles, which refinement
    // splits where it falls, and a glossy hero.
    write(
        d,
        "still.json",
        &json!({ "gltf": "still-life.glb", "directional_light": { "color": "#000000" },
        "materials": { "floor": { "ks": 0 } }, "image": { "width": 96, "height": 96 } }),
    );

    let gouraud = json!({ "model": "gouraud", "subdivide": 0 });
    let (phong, refined) = (json!({ "model": "phong" }), json!({ "model": "gouraud_refined" }));
    let (code, plan) = plan_cli(d, "matte.json");
    assert_eq!(code, Some(0));
    assert_eq!(chosen(&plan), [("floor".into(), gouraud.clone()), ("ball".into(), gouraud.clone())]);
    assert_eq!(plan["all_gouraud"]["failures"], json!([]), "all-Gouraud holds");
    let (code, plan) = plan_cli(d, "glossy.json");
    assert_eq!(code, Some(0));
    assert_eq!(chosen(&plan), [("floor".into(), gouraud.clone()), ("ball".into(), phong.clone())]);
    assert_ne!(plan["all_gouraud"]["failures"], json!([]), "all-Gouraud loses the highlight");
    let (code, plan) = plan_cli(d, "still.json");
    assert_eq!(code, Some(0));
    let still = chosen(&plan);
    assert_eq!(still[0], ("floor".into(), refined), "{still:?}");
    assert_eq!(still[1], ("hero".into(), phong), "{still:?}");
    assert_ne!(still[2].1, gouraud, "the pebble as authored breaks the budget: {still:?}");
    assert_eq!(plan["plan"]["failures"], json!([]));

    // Bad input exits 2 with one line and writes nothing.
    write(d, "empty.json", &json!({ "objects": [] }));
    for (args, expected) in [
        (vec!["--scene", "empty.json"], "is an empty list"),
        (vec!["--scene", "matte.json", "--levels", "9"], "9 is out of range"),
    ] {
        let out = d.join("refused");
        let output =
            crate::common::study().current_dir(d).arg("plan").args(&args).arg("--out").arg(&out).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

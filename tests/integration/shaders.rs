//! The WGSL is validated on the CPU with naga, and the Rust uniform mirror is checked
//! against the layout naga computes for the WGSL struct.

use std::mem::{offset_of, size_of};

use naga::valid::{Capabilities, ValidationFlags, Validator};
use shading_study::{gpu::shader_source, gpu::PipelineKind, gpu::SHADER_FILES, uniforms::SceneUniforms, ShadingModel};

fn parse_and_validate(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name} does not parse:\n{}", e.emit_to_string(source)));
    Validator::new(ValidationFlags::all(), Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name} does not validate:\n{}", e.emit_to_string(source)));
    module
}

/// (member name, byte offset) of `SceneUniforms` and its size, as naga lays it out.
fn uniform_layout(module: &naga::Module) -> (Vec<(String, u32)>, u32) {
    let (_, ty) =
        module.types.iter().find(|(_, ty)| ty.name.as_deref() == Some("SceneUniforms")).expect("SceneUniforms struct");
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            (members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect(), *span)
        }
        other => panic!("SceneUniforms is not a struct: {other:?}"),
    }
}

/// The `scene` uniform binding: (group, binding, type name).
fn uniform_binding(module: &naga::Module) -> (u32, u32, String) {
    let (_, var) = module
        .global_variables
        .iter()
        .find(|(_, v)| v.space == naga::AddressSpace::Uniform)
        .expect("a uniform binding");
    let binding = var.binding.as_ref().expect("binding attribute");
    (binding.group, binding.binding, module.types[var.ty].name.clone().unwrap())
}

#[test]
fn lighting_file_validates_on_its_own() {
    let (name, source) = SHADER_FILES[0];
    assert_eq!(name, "lighting.wgsl");
    parse_and_validate(name, source);
}

#[test]
fn every_shader_file_validates_as_composed_into_its_pipeline() {
    // gouraud.wgsl and phong.wgsl use lighting.wgsl's functions, so each is validated as
    // the module its pipeline compiles; every file in shaders/ must be covered.
    let on_disk: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    for file in &on_disk {
        assert!(SHADER_FILES.iter().any(|(name, _)| name == file), "shaders/{file} is not validated");
    }
    for model in ShadingModel::ALL {
        for kind in PipelineKind::ALL {
            let module = parse_and_validate(model.name(), &kind.source(model));
            let (vertex, fragment) = kind.entry_points(model);
            for entry in [vertex, fragment] {
                assert!(module.entry_points.iter().any(|e| e.name == entry), "{model} {kind:?} lacks {entry}");
            }
        }
    }
    let ids = parse_and_validate("ids", &shading_study::gpu::ids_source());
    let (vertex, fragment) = PipelineKind::TriangleIds.entry_points(ShadingModel::Gouraud);
    assert!([vertex, fragment].iter().all(|entry| ids.entry_points.iter().any(|e| e.name == *entry)));
    assert_eq!(uniform_binding(&ids), (0, 0, "SceneUniforms".to_string()), "the id pass binds the same uniforms");
    let probe = parse_and_validate("probe", &shading_study::gpu::probe_source());
    assert!(probe.entry_points.iter().any(|e| e.name == "cs_main"));
    assert_eq!(uniform_binding(&probe), (0, 0, "SceneUniforms".to_string()), "the probe binds the same uniforms");
}

#[test]
fn rust_uniform_struct_matches_wgsl_layout() {
    let module = parse_and_validate("lighting.wgsl", SHADER_FILES[0].1);
    let (members, span) = uniform_layout(&module);
    let rust = [
        ("model_view", offset_of!(SceneUniforms, model_view)),
        ("projection", offset_of!(SceneUniforms, projection)),
        ("normal_matrix", offset_of!(SceneUniforms, normal_matrix)),
        ("material_color", offset_of!(SceneUniforms, material_color)),
        ("kd", offset_of!(SceneUniforms, kd)),
        ("light_ambient_color", offset_of!(SceneUniforms, light_ambient_color)),
        ("ks", offset_of!(SceneUniforms, ks)),
        ("light_direction", offset_of!(SceneUniforms, light_direction)),
        ("shininess", offset_of!(SceneUniforms, shininess)),
        ("light_color", offset_of!(SceneUniforms, light_color)),
        ("_pad0", offset_of!(SceneUniforms, _pad0)),
        ("lights", offset_of!(SceneUniforms, lights)),
    ];
    let rust: Vec<(String, u32)> = rust.iter().map(|(n, o)| (n.to_string(), *o as u32)).collect();
    assert_eq!(members, rust);
    assert_eq!(span as usize, size_of::<SceneUniforms>());
    // Hand-computed WGSL uniform layout: two mat4 (64 B each), mat3 (3 × 16 B), four vec3 +
    // f32 pairs of 16 B, then 8 lights of three vec3 + f32 pairs (48 B each).
    assert_eq!(span, 64 + 64 + 48 + 4 * 16 + 8 * 48);
}

#[test]
fn both_pipelines_declare_the_same_uniform_layout() {
    let modules: Vec<naga::Module> =
        ShadingModel::ALL.iter().map(|m| parse_and_validate(m.name(), &shader_source(*m))).collect();
    assert_eq!(uniform_binding(&modules[0]), (0, 0, "SceneUniforms".to_string()));
    assert_eq!(uniform_binding(&modules[0]), uniform_binding(&modules[1]));
    assert_eq!(uniform_layout(&modules[0]), uniform_layout(&modules[1]));
}

#[test]
fn a_generated_variant_declares_every_override_as_the_constant_of_its_value() {
    let specialization = shading_study::shading::Specialization {
        specular: false,
        point_lights: 3,
        spot_lights: 1,
        ..shading_study::shading::Specialization::GENERAL
    };
    for model in ShadingModel::ALL {
        let source = shading_study::gpu::generated_source(&shader_source(model), &specialization.constants());
        assert!(!source.contains("override "), "{}: an override is left", model.name());
        for line in [
            "const USE_AMBIENT: bool = true;",
            "const USE_SPECULAR: bool = false;",
            "const DIRECTIONAL_LIGHTS: u32 = 0u;",
            "const POINT_LIGHTS: u32 = 3u;",
            "const SPOT_LIGHTS: u32 = 1u;",
        ] {
            assert!(source.lines().any(|l| l == line), "{}: no `{line}`", model.name());
        }
        let module = parse_and_validate(model.name(), &source);
        assert!(module.overrides.is_empty(), "{}: naga still sees overrides", model.name());
    }
}

#[test]
fn the_user_shader_fragment_file_validates_and_the_three_js_block_is_the_rust_struct() {
    assert!(SHADER_FILES.iter().any(|(n, _)| *n == "user.wgsl"), "user.wgsl is listed");
    let module = parse_and_validate("user.wgsl", &shading_study::gpu::user_fragment_source());
    for entry in ["fs_points", "fs_triangles"] {
        assert!(module.entry_points.iter().any(|e| e.name == entry), "user.wgsl lacks {entry}");
    }
    // The prelude's std140 block of three.js names, as naga lays it out, against the Rust
    // mirror the GPU is given.
    let shader = shading_study::shader::UserShader {
        file: "layout.vert".into(),
        language: shading_study::shader::ShaderLanguage::Glsl,
        text: "varying vec3 vColor;\nvoid main() { vColor = uLightColor; gl_Position = vec4(position, 1.0); }\n".into(),
    };
    let module = shader.compile(shading_study::shader::ShaderUse::Points).unwrap();
    let (_, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some("ShadingStudyThree")).expect("the block");
    let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("not a struct") };
    use shading_study::uniforms::ThreeUniforms as T;
    let expected = [
        ("modelMatrix", offset_of!(T, model)),
        ("modelViewMatrix", offset_of!(T, model_view)),
        ("projectionMatrix", offset_of!(T, projection)),
        ("viewMatrix", offset_of!(T, view)),
        ("normalMatrix", offset_of!(T, normal_matrix)),
        ("cameraPosition", offset_of!(T, camera_position)),
        ("uMaterialColor", offset_of!(T, material_color)),
        ("uKd", offset_of!(T, kd)),
        ("uLightAmbientColor", offset_of!(T, light_ambient_color)),
        ("uKs", offset_of!(T, ks)),
        ("uLightDirection", offset_of!(T, light_direction)),
        ("uShininess", offset_of!(T, shininess)),
        ("uLightColor", offset_of!(T, light_color)),
    ];
    let found: Vec<(String, u32)> = members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect();
    let expected: Vec<(String, u32)> = expected.iter().map(|(n, o)| (n.to_string(), *o as u32)).collect();
    assert_eq!(found, expected);
    assert!(*span as usize <= size_of::<T>(), "block {span} bytes, struct {}", size_of::<T>());
}

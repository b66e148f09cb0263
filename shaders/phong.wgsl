// Phong shading: the per-fragment reference. Camera-space position and normal are
// interpolated (perspective correct); the unit vertex normal is renormalized inside shade().
// fs_main writes the instrumented targets (exact colour and terms); fs_shipped is what a
// user would ship: colour only, into one 8-bit target. Both share vs_main.

struct PhongVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs_main(vertex: VertexInput) -> PhongVarying {
    let position = scene.model_view * vec4(vertex.position, 1.0);
    // Unit at the vertices, as equation n = normalize(NormalMatrix · normal) defines it.
    let normal = unit(scene.normal_matrix * vertex.normal);
    return PhongVarying(scene.projection * position, position.xyz, normal);
}

@fragment
fn fs_main(interpolated: PhongVarying) -> Targets {
    let s = shade(interpolated.position, interpolated.normal);
    return write_targets(s.color, vec4(s.diffuse, s.specular, s.n_dot_l, s.others));
}

@fragment
fn fs_shipped(interpolated: PhongVarying) -> @location(0) vec4<f32> {
    return vec4(shade(interpolated.position, interpolated.normal).color, 1.0);
}

// Gouraud: the exercise's pipeline. Lighting per vertex; the fragment stage only writes the
// interpolated colour. The instrumented entry points (vs_main, fs_main) also interpolate the
// terms for error attribution; the shipped ones (vs_shipped, fs_shipped) are what a user
// would ship: colour only, into one 8-bit target.

struct GouraudVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
    // (diffuse, specular, n·l, what the other lights add)
    @location(1) terms: vec4<f32>,
}

@vertex
fn vs_main(vertex: VertexInput) -> GouraudVarying {
    let position = scene.model_view * vec4(vertex.position, 1.0);
    let s = shade(position.xyz, scene.normal_matrix * vertex.normal);
    return GouraudVarying(scene.projection * position, s.color, vec4(s.diffuse, s.specular, s.n_dot_l, s.others));
}

@fragment
fn fs_main(interpolated: GouraudVarying) -> Targets {
    return write_targets(interpolated.color, interpolated.terms);
}

struct ShippedGouraudVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
}

@vertex
fn vs_shipped(vertex: VertexInput) -> ShippedGouraudVarying {
    let position = scene.model_view * vec4(vertex.position, 1.0);
    let s = shade(position.xyz, scene.normal_matrix * vertex.normal);
    return ShippedGouraudVarying(scene.projection * position, s.color);
}

@fragment
fn fs_shipped(interpolated: ShippedGouraudVarying) -> @location(0) vec4<f32> {
    return vec4(interpolated.color, 1.0);
}

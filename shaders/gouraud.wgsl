// Gouraud: the exercise's pipeline. Lighting per vertex; the fragment stage only writes the
// interpolated colour (and the interpolated terms, for error attribution).

struct GouraudVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
    // (diffuse, specular, n·l)
    @location(1) terms: vec3<f32>,
}

@vertex
fn vs_main(vertex: VertexInput) -> GouraudVarying {
    let position = scene.model_view * vec4(vertex.position, 1.0);
    let s = shade(position.xyz, scene.normal_matrix * vertex.normal);
    return GouraudVarying(scene.projection * position, s.color, vec3(s.diffuse, s.specular, s.n_dot_l));
}

@fragment
fn fs_main(interpolated: GouraudVarying) -> Targets {
    return write_targets(interpolated.color, interpolated.terms);
}

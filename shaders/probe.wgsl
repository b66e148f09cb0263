// The probe: the render pipelines' shade() on a buffer of test inputs, so its numerical
// behaviour can be measured against the f64 reference. Composed after lighting.wgsl.

struct ProbeInput {
    // Camera-space position (xyz) of the shaded point: v = unit(−position).
    position: vec4<f32>,
    // Camera-space normal (xyz), any length.
    normal: vec4<f32>,
}

struct ProbeOutput {
    // (r, g, b, diffuse)
    color_diffuse: vec4<f32>,
    // (specular, n·l, 0, 0)
    specular_n_dot_l: vec4<f32>,
}

@group(0) @binding(1) var<storage, read> probe_inputs: array<ProbeInput>;
@group(0) @binding(2) var<storage, read_write> probe_outputs: array<ProbeOutput>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&probe_inputs) {
        return;
    }
    let input = probe_inputs[i];
    let s = shade(input.position.xyz, input.normal.xyz);
    probe_outputs[i] = ProbeOutput(vec4(s.color, s.diffuse), vec4(s.specular, s.n_dot_l, 0.0, 0.0));
}

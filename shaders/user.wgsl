// The fragment stages around a user's vertex shader (src/shader/): what the crate reads of
// it, written as f32 bit patterns into Rgba32Uint targets, exact on every backend.
// Composed after lighting.wgsl, whose targets the instrumented pipelines share.

struct PointIn {
    @location(0) @interpolate(flat) color: vec3<f32>,
    @location(1) @interpolate(flat) clip: vec4<f32>,
    @location(2) @interpolate(flat) loops: u32,
}

struct PointOut {
    // (r, g, b) bits and the vertex's loop iterations
    @location(0) color: vec4<u32>,
    // the user's gl_Position bits
    @location(1) clip: vec4<u32>,
}

// One pixel per vertex: its colour, clip position and loop count, unrounded.
@fragment
fn fs_points(input: PointIn) -> PointOut {
    return PointOut(vec4(bitcast<vec3<u32>>(input.color), input.loops), bitcast<vec4<u32>>(input.clip));
}

struct TriangleIn {
    @location(0) color: vec3<f32>,
    @location(1) terms: vec4<f32>,
}

// The interpolated colour, as the instrumented Gouraud pipeline writes it.
@fragment
fn fs_triangles(input: TriangleIn) -> Targets {
    return write_targets(input.color, input.terms);
}

// The colour alone into one 8-bit target: the pass a user would ship, as Gouraud's
// shipped pipeline writes it, for GPU time.
@fragment
fn fs_shipped(input: TriangleIn) -> @location(0) vec4<f32> {
    return vec4(input.color, 1.0);
}

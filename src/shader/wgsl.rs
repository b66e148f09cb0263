//! A user's WGSL vertex shader: the function
//!
//! ```wgsl
//! fn vertex(input: VertexInput) -> VertexOutput
//! ```
//!
//! after the crate's `shaders/lighting.wgsl` (the `scene` uniforms with all of the scene's
//! lights, `VertexInput { position, normal }` and the crate's helpers), with
//! `struct VertexOutput { clip_position: vec4<f32>, color: vec3<f32> }`. The crate's entry
//! points call it; a user's function is not an entry point because WGSL cannot call one.

use super::{Generated, ShaderUse, UserShader};

const INTERFACE: &str = "
// What a user's `vertex` returns: the clip position and the colour to interpolate.
struct VertexOutput {
    clip_position: vec4<f32>,
    color: vec3<f32>,
}
var<private> shading_study_iterations: u32 = 0u;
";

const POINTS_EPILOGUE: &str = "
struct ShadingStudyGrid { rows: u32 }
@group(0) @binding(1) var<uniform> shading_study_grid: ShadingStudyGrid;
struct ShadingStudyPoint {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) color: vec3<f32>,
    @location(1) @interpolate(flat) clip: vec4<f32>,
    @location(2) @interpolate(flat) loops: u32,
}
@vertex
fn shading_study_points(input: VertexInput, @builtin(vertex_index) i: u32) -> ShadingStudyPoint {
    let out = vertex(input);
    let at = vec4((f32(i % 1024u) + 0.5) / 512.0 - 1.0, 1.0 - (f32(i / 1024u) + 0.5) * 2.0 / f32(shading_study_grid.rows), 0.5, 1.0);
    return ShadingStudyPoint(at, out.color, out.clip_position, shading_study_iterations);
}
";

const TRIANGLES_EPILOGUE: &str = "
struct ShadingStudyVarying {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec3<f32>,
    @location(1) terms: vec4<f32>,
}
@vertex
fn shading_study_triangles(input: VertexInput, @location(2) terms: vec4<f32>) -> ShadingStudyVarying {
    let out = vertex(input);
    return ShadingStudyVarying(out.clip_position, out.color, terms);
}
";

/// The generated WGSL for `purpose`.
pub(super) fn generate(shader: &UserShader, purpose: ShaderUse) -> Generated {
    let prelude = format!("{}{INTERFACE}", crate::gpu::lighting_source());
    let epilogue = match purpose {
        ShaderUse::Points => POINTS_EPILOGUE,
        ShaderUse::Triangles => TRIANGLES_EPILOGUE,
    };
    let start = prelude.len();
    Generated {
        user: start..start + shader.text.len(),
        text: format!("{prelude}{}\n{epilogue}", shader.text),
        outside: "the crate calls `fn vertex(input: VertexInput) -> VertexOutput`; define it with that signature \
                  and no name the crate's lighting.wgsl already uses",
    }
}

/// naga's WGSL front end on the generated text: the module, or the first error's span.
pub(super) fn parse(generated: &Generated) -> Result<naga::Module, (Vec<std::ops::Range<usize>>, String)> {
    naga::front::wgsl::parse_str(&generated.text).map_err(|e| {
        let spans = e.labels().filter_map(|(s, _)| s.to_range()).collect();
        let label = e.labels().next().map(|(_, l)| l.to_owned()).filter(|l| !l.is_empty());
        let message = match label {
            Some(label) => format!("{}: {label}", e.message()),
            None => e.message().to_owned(),
        };
        (spans, message)
    })
}

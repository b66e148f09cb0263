// Triangle ids: which triangle drew each pixel, so error can be attributed to triangles.
// Drawn from a de-indexed mesh (vertex 3k + i is corner i of triangle k), so the vertex
// index over three is the triangle, passed flat; written as triangle + 1 (0 is nothing
// drawn). The position is computed exactly as the shading pipelines compute it, so the
// depth test keeps the same triangle at each pixel.

struct TriangleVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) @interpolate(flat) triangle: u32,
}

@vertex
fn vs_ids(vertex: VertexInput, @builtin(vertex_index) index: u32) -> TriangleVarying {
    let position = scene.model_view * vec4(vertex.position, 1.0);
    return TriangleVarying(scene.projection * position, index / 3u + 1u);
}

@fragment
fn fs_ids(interpolated: TriangleVarying) -> @location(0) u32 {
    return interpolated.triangle;
}

// Exercise 6.3 in WGSL: the crate calls `vertex` for each vertex. `scene` holds the
// uniforms (model_view, projection, normal_matrix, material_color, kd, ks, shininess,
// light_ambient_color, light_direction, light_color and the scene's other lights).
fn vertex(input: VertexInput) -> VertexOutput {
    let p = scene.model_view * vec4(input.position, 1.0);
    let n = normalize(scene.normal_matrix * input.normal);
    let l = normalize(scene.light_direction);
    let v = normalize(-p.xyz);
    let r = normalize(reflect(-l, n));
    let diffuse = max(dot(n, l), 0.0) * scene.kd * scene.light_color * scene.material_color;
    let specular = pow(max(dot(r, v), 0.0), scene.shininess) * scene.ks * scene.light_color;
    return VertexOutput(scene.projection * p, scene.light_ambient_color + diffuse + specular);
}

// The exercise's lighting, equations (1)–(4), summed over the scene's other lights with
// KHR_lights_punctual's attenuation, and the uniform block every pipeline binds.
// Pipelines are composed as this file followed by their own (gouraud.wgsl, phong.wgsl), so
// the maths exists once. All vectors are in camera space.

struct SceneUniforms {
    model_view: mat4x4<f32>,
    projection: mat4x4<f32>,
    // Inverse transpose of model_view's upper 3×3: keeps normals perpendicular under
    // non-uniform scale.
    normal_matrix: mat3x3<f32>,
    material_color: vec3<f32>,
    kd: f32,
    light_ambient_color: vec3<f32>,
    ks: f32,
    // Toward the light, camera space, any non-zero length.
    light_direction: vec3<f32>,
    shininess: f32,
    light_color: vec3<f32>,
    // Pads the block to a multiple of 16 bytes.
    _pad0: f32,
    // The scene's other lights: DIRECTIONAL_LIGHTS directional, then POINT_LIGHTS point,
    // then SPOT_LIGHTS spot lights.
    lights: array<Light, 8>,
}

// One of the scene's other lights, camera space.
struct Light {
    position: vec3<f32>,
    // 0: no range.
    range: f32,
    // Where the light points.
    direction: vec3<f32>,
    cos_outer: f32,
    // Colour times intensity.
    radiance: vec3<f32>,
    cos_inner: f32,
}

@group(0) @binding(0) var<uniform> scene: SceneUniforms;

// Specialization: a pipeline for a scene whose term is zero (black ambient light; kd = 0
// or a black diffuse product; ks = 0 or a black light) is built with that term off, so it
// evaluates only what the scene requires. An off term contributes 0 and its factor in the
// terms target reads 0.
override USE_AMBIENT: bool = true;
override USE_DIFFUSE: bool = true;
override USE_SPECULAR: bool = true;
// How many of each kind of the other lights the scene has: a scene without them compiles
// no loop over them.
override DIRECTIONAL_LIGHTS: u32 = 0u;
override POINT_LIGHTS: u32 = 0u;
override SPOT_LIGHTS: u32 = 0u;

struct Shading {
    color: vec3<f32>,
    // max(0, n·l)
    diffuse: f32,
    // max(0, r·v)^m
    specular: f32,
    // n·l before clamping
    n_dot_l: f32,
    // The largest channel of what the scene's other lights add: their lit pools.
    others: f32,
}

// x^m for x ≥ 0 with 0^0 = 1, as f64 powf defines it: WGSL leaves pow(0, y) undefined.
fn specular_power(x: f32, m: f32) -> f32 {
    if m == 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    return pow(x, m);
}

// Equations (1)–(4) for unit n, l, v. Specular is not gated by n·l, as in the exercise.
fn lighting(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>) -> Shading {
    let n_dot_l = dot(n, l);
    var color = vec3(0.0);
    if USE_AMBIENT {
        color += scene.light_ambient_color;
    }
    var diffuse = 0.0;
    if USE_DIFFUSE {
        diffuse = max(0.0, n_dot_l);
        color += diffuse * scene.kd * scene.light_color * scene.material_color;
    }
    var specular = 0.0;
    if USE_SPECULAR {
        let r = unit(2.0 * n_dot_l * n - l);
        specular = specular_power(max(0.0, dot(r, v)), scene.shininess);
        color += specular * scene.ks * scene.light_color;
    }
    return Shading(color, diffuse, specular, n_dot_l, 0.0);
}

// v / |v| without underflow or overflow: scaled by its largest component first, so
// denormal and huge lengths normalize like any other. Vectors shorter than 1e-30 (which
// GPUs may flush to zero anyway) give the zero vector, never NaN.
fn unit(v: vec3<f32>) -> vec3<f32> {
    let largest = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if !(largest >= 1e-30) {
        return vec3(0.0);
    }
    let scaled = v / largest;
    return scaled * inverseSqrt(dot(scaled, scaled));
}

// KHR_lights_punctual's recommended range window: clamp(1 − (d / range)⁴, 0, 1), 1 without
// a range.
fn range_window(d: f32, range: f32) -> f32 {
    if range <= 0.0 {
        return 1.0;
    }
    let q = d / range;
    return clamp(1.0 - q * q * q * q, 0.0, 1.0);
}

// A spot's cone factor t², t = clamp((cos θ − cos outer) / max(1e-3, cos inner − cos outer), 0, 1).
fn cone_factor(cos_theta: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    let t = clamp((cos_theta - cos_outer) / max(1e-3, cos_inner - cos_outer), 0.0, 1.0);
    return t * t;
}

// What one other light adds, attenuated by a, from unit direction l toward it.
fn punctual(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, a: f32, radiance: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(n, l);
    var color = vec3(0.0);
    if USE_DIFFUSE {
        color += max(0.0, n_dot_l) * scene.kd * radiance * scene.material_color;
    }
    if USE_SPECULAR {
        let r = unit(2.0 * n_dot_l * n - l);
        color += specular_power(max(0.0, dot(r, v)), scene.shininess) * scene.ks * radiance;
    }
    return a * color;
}

// Attenuation 1/d² with the range window, and l toward a light at `position`.
fn toward(light: Light, position: vec3<f32>) -> vec4<f32> {
    let to_light = light.position - position;
    let d = length(to_light);
    return vec4(unit(to_light), range_window(d, light.range) / max(d * d, 1e-4));
}

// Lighting at a camera-space position with a camera-space normal of any length: the
// exercise's lights, then the others summed. The factors are the exercise light's.
fn shade(position: vec3<f32>, normal: vec3<f32>) -> Shading {
    let n = unit(normal);
    let v = unit(-position);
    var s = lighting(n, unit(scene.light_direction), v);
    var others = vec3(0.0);
    for (var k = 0u; k < DIRECTIONAL_LIGHTS; k++) {
        let light = scene.lights[k];
        others += punctual(n, unit(-light.direction), v, 1.0, light.radiance);
    }
    for (var k = DIRECTIONAL_LIGHTS; k < DIRECTIONAL_LIGHTS + POINT_LIGHTS; k++) {
        let light = scene.lights[k];
        let l = toward(light, position);
        others += punctual(n, l.xyz, v, l.w, light.radiance);
    }
    for (var k = DIRECTIONAL_LIGHTS + POINT_LIGHTS; k < DIRECTIONAL_LIGHTS + POINT_LIGHTS + SPOT_LIGHTS; k++) {
        let light = scene.lights[k];
        let l = toward(light, position);
        let cone = cone_factor(dot(unit(light.direction), -l.xyz), light.cos_inner, light.cos_outer);
        others += punctual(n, l.xyz, v, l.w * cone, light.radiance);
    }
    s.color += others;
    s.others = max(others.x, max(others.y, others.z));
    return s;
}

// The interface both render pipelines share: one vertex layout, two exact-f32 targets.
struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// Rgba32Uint targets holding f32 bit patterns: exact on every backend, including GL where
// Rgba32Float cannot be rendered to.
struct Targets {
    // (r, g, b, coverage)
    @location(0) color: vec4<u32>,
    // (diffuse, specular, n·l, what the other lights add)
    @location(1) terms: vec4<u32>,
}

fn write_targets(color: vec3<f32>, terms: vec4<f32>) -> Targets {
    return Targets(bitcast<vec4<u32>>(vec4(color, 1.0)), bitcast<vec4<u32>>(terms));
}

// Exercise 6.3 in GLSL ES 3.00 form (three.js with glslVersion: THREE.GLSL3): `out` for the
// varying; the uniforms left undeclared, as three.js's prefix declares its own.
out vec3 vColor;

uniform vec3 uMaterialColor;
uniform float uKd, uKs, uShininess;
uniform vec3 uLightAmbientColor;
uniform vec3 uLightDirection;
uniform vec3 uLightColor;

#define SATURATE(x) max(x, 0.0)

vec3 lightAt(vec3 n, vec3 v) {
    vec3 l = normalize(uLightDirection);
    vec3 r = normalize(2.0 * dot(n, l) * n - l);
    float diffuse = SATURATE(dot(n, l));
    float specular = pow(SATURATE(dot(r, v)), uShininess);
    return uLightAmbientColor + uKd * diffuse * uLightColor * uMaterialColor + uKs * specular * uLightColor;
}

void main() {
    vec4 p = modelViewMatrix * vec4(position, 1.0);
    vColor = lightAt(normalize(normalMatrix * normal), normalize(-p.xyz));
    gl_Position = projectionMatrix * p;
}

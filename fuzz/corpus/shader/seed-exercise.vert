// Exercise 6.3: per-vertex lighting (Gouraud) for a three.js ShaderMaterial.
// three.js supplies position, normal, modelViewMatrix, projectionMatrix and normalMatrix.
precision highp float;

uniform vec3 uMaterialColor;
uniform float uKd;
uniform float uKs;
uniform float uShininess;
uniform vec3 uLightAmbientColor;
uniform vec3 uLightDirection;
uniform vec3 uLightColor;

varying vec3 vColor;

void main() {
    vec4 mvPosition = modelViewMatrix * vec4(position, 1.0);
    vec3 n = normalize(normalMatrix * normal);
    vec3 l = normalize(uLightDirection);
    vec3 v = normalize(-mvPosition.xyz);
    vec3 r = normalize(reflect(-l, n));

    vec3 ambient = uLightAmbientColor;
    vec3 diffuse = max(dot(n, l), 0.0) * uKd * uLightColor * uMaterialColor;
    vec3 specular = pow(max(dot(r, v), 0.0), uShininess) * uKs * uLightColor;

    vColor = ambient + diffuse + specular;
    gl_Position = projectionMatrix * mvPosition;
}

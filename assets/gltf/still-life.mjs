// Writes still-life.glb with glTF-Transform (https://gltf-transform.dev, MIT): a floor, a
// glossy sphere and a matte one, three KHR_lights_punctual lights (a sun, a key spot on
// the glossy sphere, a fill point light) and a camera. The
// study reads the file as any other asset; this script is here so it can be remade:
//   npm install @gltf-transform/core@4 @gltf-transform/extensions@4 && node still-life.mjs
import { Document, NodeIO } from '@gltf-transform/core';
import { KHRLightsPunctual } from '@gltf-transform/extensions';

const doc = new Document();
const buffer = doc.createBuffer();
const lights = doc.createExtension(KHRLightsPunctual);

// Triangles wound counter-clockwise seen from outside (from the centroid's side).
function outward(positions, indices, centre) {
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [0, 1, 2].map((k) => positions.slice(3 * indices[t + k], 3 * indices[t + k] + 3));
    const u = b.map((v, i) => v - a[i]);
    const w = c.map((v, i) => v - a[i]);
    const n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
    const out = a.map((v, i) => (v + b[i] + c[i]) / 3 - centre[i]);
    if (n[0] * out[0] + n[1] * out[1] + n[2] * out[2] < 0) {
      [indices[t + 1], indices[t + 2]] = [indices[t + 2], indices[t + 1]];
    }
  }
}

function primitive(positions, normals, indices, material) {
  const accessor = (type, array) => doc.createAccessor().setType(type).setArray(array).setBuffer(buffer);
  return doc
    .createPrimitive()
    .setAttribute('POSITION', accessor('VEC3', new Float32Array(positions)))
    .setAttribute('NORMAL', accessor('VEC3', new Float32Array(normals)))
    .setIndices(accessor('SCALAR', new Uint16Array(indices)))
    .setMaterial(material);
}

function sphere(segments, rings) {
  const positions = [];
  const indices = [];
  for (let i = 0; i <= rings; i++) {
    const theta = (i / rings) * Math.PI;
    for (let j = 0; j <= segments; j++) {
      const phi = (j / segments) * 2 * Math.PI;
      positions.push(Math.sin(theta) * Math.cos(phi), Math.cos(theta), Math.sin(theta) * Math.sin(phi));
    }
  }
  for (let i = 0; i < rings; i++) {
    for (let j = 0; j < segments; j++) {
      const a = i * (segments + 1) + j;
      const b = a + segments + 1;
      if (i > 0) indices.push(a, a + 1, b);
      if (i < rings - 1) indices.push(b, a + 1, b + 1);
    }
  }
  outward(positions, indices, [0, 0, 0]);
  return { positions, normals: positions.slice(), indices };
}

function material(name, color, metallic, roughness) {
  return doc.createMaterial(name).setBaseColorFactor([...color, 1]).setMetallicFactor(metallic).setRoughnessFactor(roughness);
}

const scene = doc.createScene('still life');

const floor = doc.createMesh('floor').addPrimitive(
  primitive(
    [-1.6, 0, -1.6, 1.6, 0, -1.6, 1.6, 0, 1.6, -1.6, 0, 1.6],
    [0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0],
    [0, 3, 2, 0, 2, 1],
    material('floor', [0.55, 0.6, 0.75], 0, 0.9),
  ),
);
scene.addChild(doc.createNode('floor').setMesh(floor).setTranslation([0, -0.6, 0]));

const round = sphere(24, 16);
const hero = doc.createMesh('hero').addPrimitive(
  primitive(round.positions, round.normals, round.indices, material('hero', [0.9, 0.25, 0.2], 0.6, 0.25)),
);
scene.addChild(doc.createNode('hero').setMesh(hero).setTranslation([-0.45, -0.05, 0]).setScale([0.55, 0.55, 0.55]));

const small = sphere(16, 10);
const pebble = doc.createMesh('pebble').addPrimitive(
  primitive(small.positions, small.normals, small.indices, material('pebble', [0.35, 0.7, 0.35], 0, 1)),
);
scene.addChild(doc.createNode('pebble').setMesh(pebble).setTranslation([0.65, -0.3, 0.3]).setScale([0.3, 0.3, 0.3]));

// glTF lights point down their node's −z: a rotation turns −z to `direction`.
function toward(direction) {
  const len = Math.hypot(...direction);
  const d = direction.map((v) => v / len);
  // The rotation taking (0, 0, −1) to d: axis (0, 0, −1) × d, angle acos(−d_z).
  const axis = [d[1], -d[0], 0];
  const s = Math.hypot(...axis);
  if (s < 1e-9) return d[2] < 0 ? [0, 0, 0, 1] : [1, 0, 0, 0];
  const angle = Math.acos(-d[2]);
  const k = Math.sin(angle / 2) / s;
  return [axis[0] * k, axis[1] * k, 0, Math.cos(angle / 2)];
}
const sun = lights.createLight('sun').setType('directional').setIntensity(0.6);
scene.addChild(doc.createNode('sun').setExtension('KHR_lights_punctual', sun).setRotation(toward([0.4, -0.7, -0.6])));
const key = lights
  .createLight('key')
  .setType('spot')
  .setIntensity(4)
  .setInnerConeAngle((9 * Math.PI) / 180)
  .setOuterConeAngle((12 * Math.PI) / 180);
scene.addChild(
  doc.createNode('key').setExtension('KHR_lights_punctual', key).setTranslation([-0.45, -0.05, 2.2]).setRotation(toward([0, 0.15, -1])),
);
const fill = lights.createLight('fill').setType('point').setIntensity(1.5);
scene.addChild(doc.createNode('fill').setExtension('KHR_lights_punctual', fill).setTranslation([1.8, 1.2, 2.6]));

// Looking 12° down at the group.
const tilt = (-12 * Math.PI) / 180;
const camera = doc.createCamera('view').setType('perspective').setYFov(0.75).setZNear(0.1).setZFar(50);
scene.addChild(
  doc.createNode('camera').setCamera(camera).setTranslation([0, 0.55, 3.2]).setRotation([Math.sin(tilt / 2), 0, 0, Math.cos(tilt / 2)]),
);

doc.getRoot().setDefaultScene(scene);
await new NodeIO().registerExtensions([KHRLightsPunctual]).write(new URL('still-life.glb', import.meta.url).pathname, doc);

// Writes a library of glTF assets made by other tools than the crate, for the library
// tests: three.js's GLTFExporter over its built-in geometries, and obj2gltf (Cesium) over
// an OBJ. Remade with:
//   npm install three@0.188.0 obj2gltf@3.2.0 && node make-library.mjs OUT_DIR
import * as THREE from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';
import obj2gltf from 'obj2gltf';
import fs from 'node:fs';
import path from 'node:path';

// GLTFExporter reads its own Blobs with FileReader, which Node lacks.
globalThis.FileReader = class {
  readAsArrayBuffer(blob) {
    blob.arrayBuffer().then((b) => { this.result = b; this.onloadend?.(); this.onload?.({ target: this }); });
  }
  readAsDataURL(blob) {
    blob.arrayBuffer().then((b) => {
      this.result = `data:${blob.type || 'application/octet-stream'};base64,${Buffer.from(b).toString('base64')}`;
      this.onloadend?.(); this.onload?.({ target: this });
    });
  }
};

const out = process.argv[2] ?? '.';
fs.mkdirSync(out, { recursive: true });

async function exportScene(name, meshes, binary) {
  const scene = new THREE.Scene();
  for (const m of meshes) scene.add(m);
  const result = await new GLTFExporter().parseAsync(scene, { binary });
  const file = path.join(out, `${name}.${binary ? 'glb' : 'gltf'}`);
  fs.writeFileSync(file, binary ? Buffer.from(result) : JSON.stringify(result));
  console.log(file);
}

const mesh = (geometry, material, position = [0, 0, 0], name) => {
  const m = new THREE.Mesh(geometry, material);
  m.position.set(...position);
  if (name) m.name = name;
  return m;
};
const glossy = new THREE.MeshStandardMaterial({ color: 0xd0d0ff, roughness: 0.25, metalness: 0 });
const matte = new THREE.MeshStandardMaterial({ color: 0xc08040, roughness: 1, metalness: 0 });

// A coarse glossy sphere: its highlight falls between vertices (per-fragment or refined).
await exportScene('glossy-sphere', [mesh(new THREE.SphereGeometry(1, 12, 8), glossy, [0, 0, 0], 'sphere')], true);
// A matte box: flat faces, no highlight, per-vertex lighting holds as authored.
await exportScene('matte-box', [mesh(new THREE.BoxGeometry(1.4, 1.4, 1.4), matte, [0, 0, 0], 'box')], true);
// Two objects, JSON with its buffer as a data: URI: a glossy torus knot beside a matte plate.
await exportScene('knot-and-plate', [
  mesh(new THREE.TorusKnotGeometry(0.6, 0.2, 64, 8), glossy, [0, 0.3, 0], 'knot'),
  mesh(new THREE.CylinderGeometry(1.2, 1.2, 0.1, 24), matte, [0, -0.8, 0], 'plate'),
], false);

// obj2gltf over a small OBJ written here: an octahedron with smooth normals.
const obj = path.join(out, 'octahedron.obj');
fs.writeFileSync(obj, [
  'v 1 0 0', 'v -1 0 0', 'v 0 1 0', 'v 0 -1 0', 'v 0 0 1', 'v 0 0 -1',
  'vn 1 0 0', 'vn -1 0 0', 'vn 0 1 0', 'vn 0 -1 0', 'vn 0 0 1', 'vn 0 0 -1',
  'f 1//1 3//3 5//5', 'f 3//3 2//2 5//5', 'f 2//2 4//4 5//5', 'f 4//4 1//1 5//5',
  'f 3//3 1//1 6//6', 'f 2//2 3//3 6//6', 'f 4//4 2//2 6//6', 'f 1//1 4//4 6//6', '',
].join('\n'));
const glb = await obj2gltf(obj, { binary: true });
fs.writeFileSync(path.join(out, 'octahedron.glb'), glb);
fs.rmSync(obj);
console.log(path.join(out, 'octahedron.glb'));

#!/usr/bin/env python3
"""Planted changes in the shaders, one at a time: each must make the GPU tests fail.

No Rust mutation tool reaches WGSL, so this applies each change below to shaders/*.wgsl,
runs the tests that judge the lighting on the GPU (against the oracle and the closed forms),
and restores the file. A change the tests do not catch is a gap: give it a test, or say in
docs/mutants.md why no output can change.

    python3 bench/wgsl-mutants.py [NAME...]      (default: every change)

Each change costs one rebuild of the crate and a filtered test run (about a minute here).
"""

import pathlib
import re
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
TESTS = ["gpu::", "lights::", "stability::", "extremes::", "shaders::"]

# (name, file, text, planted): `text` must occur exactly once in the file.
CHANGES = [
    ("window-exponent", "lighting.wgsl", "return clamp(1.0 - q * q * q * q, 0.0, 1.0);",
     "return clamp(1.0 - q * q, 0.0, 1.0);"),
    ("window-squared", "lighting.wgsl", "return clamp(1.0 - q * q * q * q, 0.0, 1.0);",
     "let w = clamp(1.0 - q * q * q * q, 0.0, 1.0);\n    return w * w;"),
    ("no-range-is-zero", "lighting.wgsl", "if range <= 0.0 {", "if range < 0.0 {"),
    ("inverse-distance", "lighting.wgsl", "range_window(d, light.range) / max(d * d, 1e-4)",
     "range_window(d, light.range) / max(d, 1e-4)"),
    ("distance-floor", "lighting.wgsl", "range_window(d, light.range) / max(d * d, 1e-4)",
     "range_window(d, light.range) / max(d * d, 1e-1)"),
    ("light-vector-reversed", "lighting.wgsl", "let to_light = light.position - position;",
     "let to_light = position - light.position;"),
    ("cone-linear", "lighting.wgsl", "    return t * t;\n}", "    return t;\n}"),
    ("cone-width-reversed", "lighting.wgsl", "max(1e-3, cos_inner - cos_outer)", "max(1e-3, cos_outer - cos_inner)"),
    ("cone-axis-reversed", "lighting.wgsl", "dot(unit(light.direction), -l.xyz)", "dot(unit(light.direction), l.xyz)"),
    ("cone-clamp-open", "lighting.wgsl", "cos_outer) / max(1e-3, cos_inner - cos_outer), 0.0, 1.0);",
     "cos_outer) / max(1e-3, cos_inner - cos_outer), 0.0, 2.0);"),
    ("directional-reversed", "lighting.wgsl", "punctual(n, unit(-light.direction), v, 1.0, light.radiance)",
     "punctual(n, unit(light.direction), v, 1.0, light.radiance)"),
    ("reflection-halved", "lighting.wgsl",
     "let r = unit(2.0 * n_dot_l * n - l);\n        specular = specular_power(",
     "let r = unit(n_dot_l * n - l);\n        specular = specular_power("),
    ("punctual-reflection-halved", "lighting.wgsl",
     "let r = unit(2.0 * n_dot_l * n - l);\n        color += specular_power(",
     "let r = unit(n_dot_l * n - l);\n        color += specular_power("),
    ("diffuse-unclamped", "lighting.wgsl", "diffuse = max(0.0, n_dot_l);", "diffuse = abs(n_dot_l);"),
    ("punctual-diffuse-unclamped", "lighting.wgsl",
     "color += max(0.0, n_dot_l) * scene.kd * radiance * scene.material_color;",
     "color += abs(n_dot_l) * scene.kd * radiance * scene.material_color;"),
    ("specular-unclamped", "lighting.wgsl", "specular = specular_power(max(0.0, dot(r, v)), scene.shininess);",
     "specular = specular_power(abs(dot(r, v)), scene.shininess);"),
    ("specular-gated", "lighting.wgsl", "specular = specular_power(max(0.0, dot(r, v)), scene.shininess);",
     "specular = select(0.0, specular_power(max(0.0, dot(r, v)), scene.shininess), n_dot_l > 0.0);"),
    ("diffuse-untinted", "lighting.wgsl", "color += diffuse * scene.kd * scene.light_color * scene.material_color;",
     "color += diffuse * scene.kd * scene.light_color;"),
    ("specular-tinted", "lighting.wgsl", "color += specular * scene.ks * scene.light_color;",
     "color += specular * scene.ks * scene.light_color * scene.material_color;"),
    ("no-ambient", "lighting.wgsl", "color += scene.light_ambient_color;", "color += vec3(0.0);"),
    ("view-reversed", "lighting.wgsl", "let v = unit(-position);", "let v = unit(position);"),
    ("shininess-zero", "lighting.wgsl", "    if m == 0.0 {\n        return 1.0;", "    if m == 0.0 {\n        return 0.0;"),
    ("unit-floor", "lighting.wgsl", "if !(largest >= 1e-30) {", "if !(largest >= 1e-3) {"),
    ("gouraud-without-normal-matrix", "gouraud.wgsl",
     "fn vs_main(vertex: VertexInput) -> GouraudVarying {\n    let position = scene.model_view * vec4(vertex.position, 1.0);\n    let s = shade(position.xyz, scene.normal_matrix * vertex.normal);",
     "fn vs_main(vertex: VertexInput) -> GouraudVarying {\n    let position = scene.model_view * vec4(vertex.position, 1.0);\n    let s = shade(position.xyz, vertex.normal);"),
    ("phong-without-normal-matrix", "phong.wgsl", "let normal = unit(scene.normal_matrix * vertex.normal);",
     "let normal = unit(vertex.normal);"),
]


def run_tests():
    """The filtered tests' exit code and the names of those that failed."""
    command = ["cargo", "test", "--quiet", "--test", "integration", "--", *TESTS]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    # With --quiet the failing tests are named only in the closing `failures:` list.
    listed = done.stdout.rsplit("failures:", 1)[-1] if "failures:" in done.stdout else ""
    failed = re.findall(r"^    (\S+::\S+)$", listed, re.M)
    return done.returncode, failed, done.stdout + done.stderr


def main():
    # A stop (Ctrl-C, a kill) restores the shader too: the `finally` below runs.
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    if subprocess.run(["git", "diff", "--quiet", "--", "shaders"], cwd=ROOT).returncode != 0:
        sys.exit("shaders/ has uncommitted changes: commit or restore them first, so every change starts from them")
    wanted = set(sys.argv[1:])
    unknown = wanted - {name for name, *_ in CHANGES}
    if unknown:
        sys.exit(f"unknown change(s) {sorted(unknown)}; the names are in {__file__}")
    code, failed, output = run_tests()
    if code != 0:
        sys.exit(f"the tests fail without any change ({failed}); fix them first\n{output[-2000:]}")
    missed = []
    for name, file, text, planted in CHANGES:
        if wanted and name not in wanted:
            continue
        path = ROOT / "shaders" / file
        original = path.read_text()
        if original.count(text) != 1:
            sys.exit(f"{name}: `{text}` occurs {original.count(text)} times in shaders/{file}; make it unique")
        start = time.time()
        try:
            path.write_text(original.replace(text, planted))
            code, failed, output = run_tests()
        finally:
            path.write_text(original)
        verdict = f"caught by {len(failed)} tests: {', '.join(failed[:3])}{' …' if len(failed) > 3 else ''}"
        if code == 0:
            verdict = "MISSED"
            missed.append(name)
        elif not failed:
            verdict = f"caught: the build or a test binary failed ({output.strip().splitlines()[-1][:100]})"
        print(f"{name:32} {time.time() - start:5.0f} s  {verdict}", flush=True)
    print(f"{len(missed)} missed" + (f": {', '.join(missed)}" if missed else ""))
    sys.exit(1 if missed else 0)


if __name__ == "__main__":
    main()

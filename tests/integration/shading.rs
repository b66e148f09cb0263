//! The f64 reference of equations (1)–(4) against hand-computed values.

use glam::DVec3;
use shading_study::{shading::lighting, shading::shade, shading::LightingParams, Scene, ShadingModel};

fn params() -> LightingParams {
    LightingParams::from_scene(&Scene::default())
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

#[test]
fn head_on_light_and_view_give_every_term_in_full() {
    // n = l = v: n·l = 1, r = n, r·v = 1. By hand with the defaults:
    // 32/255 + 0.7 · (0, 1, 0) + 0.7 · (1, 1, 1).
    let s = lighting(&params(), DVec3::Z, DVec3::Z, DVec3::Z);
    let ambient = 32.0 / 255.0;
    assert!(close(s.color, DVec3::new(ambient + 0.7, ambient + 1.4, ambient + 0.7)), "{}", s.color);
    assert_eq!((s.diffuse, s.specular, s.n_dot_l), (1.0, 1.0, 1.0));
}

#[test]
fn light_at_60_degrees_with_mirror_view() {
    // l at 60° from n in the xz plane: n·l = 1/2. r mirrors l: (−sin60, 0, cos60). With
    // v = r, r·v = 1; with v = n, r·v = cos 60° = 1/2 → specular 0.5^60.
    let l = DVec3::new(3f64.sqrt() / 2.0, 0.0, 0.5);
    let r = DVec3::new(-(3f64.sqrt()) / 2.0, 0.0, 0.5);
    let mirror = lighting(&params(), DVec3::Z, l, r);
    assert!((mirror.diffuse - 0.5).abs() < 1e-15 && (mirror.specular - 1.0).abs() < 1e-12);
    let head_on = lighting(&params(), DVec3::Z, l, DVec3::Z);
    assert!((head_on.specular - 0.5f64.powi(60)).abs() < 1e-27);
    let ambient = 32.0 / 255.0;
    let expected = DVec3::splat(ambient) + DVec3::new(0.0, 0.35, 0.0) + DVec3::splat(0.7 * 0.5f64.powi(60));
    assert!(close(head_on.color, expected));
}

#[test]
fn specular_is_not_gated_by_n_dot_l() {
    // Light just behind the surface (n·l = −0.1) still reflects toward a grazing viewer.
    let l = DVec3::new(0.0, 0.995f64.sqrt(), -0.1).normalize();
    let s = lighting(&params(), DVec3::Z, l, DVec3::new(0.0, -1.0, -0.1).normalize());
    assert!(s.n_dot_l < 0.0 && s.diffuse == 0.0);
    assert!(s.specular > 0.9, "specular {}", s.specular);
}

#[test]
fn zero_shininess_gives_full_specular_even_facing_away() {
    let mut p = params();
    p.shininess = 0.0;
    // r·v ≤ 0 here: max(0, r·v)^0 = 0^0, defined as 1 (f64 powf's convention).
    let s = lighting(&p, DVec3::Z, DVec3::Z, -DVec3::Z);
    assert_eq!(s.specular, 1.0);
}

#[test]
fn shade_normalizes_its_inputs() {
    // The default light (0, 0.5, −0.3) normalized, a normal of length 5, a point at z = −2.
    let s = shade(&params(), DVec3::new(0.0, 0.0, -2.0), DVec3::new(0.0, 5.0, 0.0));
    let l = DVec3::new(0.0, 0.5, -0.3) / (0.34f64).sqrt();
    assert!((s.n_dot_l - l.y).abs() < 1e-15);
}

#[test]
fn model_names_are_the_lowercase_stems() {
    assert_eq!(ShadingModel::ALL.map(|m| m.name()), ["gouraud", "phong"]);
    assert_eq!(serde_json::to_string(&ShadingModel::Phong).unwrap(), "\"phong\"");
}

//! The lighting written afresh from its two texts, with nothing of the crate's lighting:
//! the exercise's equations (1)–(4) (`shared/spec/EXERCISE.md`: camera space, l toward the
//! light, specular not gated by n·l) and KHR_lights_punctual's text (inverse-square falloff,
//! its recommended range window `max(min(1 − (d/range)⁴, 1), 0) / d²`, its reference cone
//! code: `saturate(cd · scale + offset)²` with `scale = 1 / max(0.001, cos inner − cos outer)`
//! and `offset = −cos outer · scale`). The GPU tests compare both passes with this, so a
//! formula misread the same way in the crate's f64 reference and in its WGSL still fails;
//! this module's own numbers are checked against closed forms below.

use glam::{DMat4, DVec3};
use shading_study::scene::{Light, Space};
use shading_study::Scene;

/// What the equations give at a camera-space point: the colour (r, g, b), then the
/// exercise light's max(0, n·l), max(0, r·v)^m and n·l.
pub(crate) fn lit(scene: &Scene, p: DVec3, normal: DVec3) -> [f64; 6] {
    let m = &scene.material;
    let material = DVec3::from(m.color.0);
    let n = normal.normalize();
    let v = (-p).normalize();
    // Equations (1)–(4) for one light from unit direction l with colour s.
    let terms = |l: DVec3, s: DVec3| {
        let n_dot_l = n.dot(l);
        let r = (2.0 * n_dot_l * n - l).normalize();
        let specular = r.dot(v).max(0.0).powf(m.shininess);
        (n_dot_l.max(0.0) * m.kd * s * material + specular * m.ks * s, n_dot_l, specular)
    };
    let exercise = &scene.directional_light;
    let (own, n_dot_l, specular) = terms(DVec3::from(exercise.direction).normalize(), DVec3::from(exercise.color.0));
    let mut colour = DVec3::from(scene.ambient_light.color.0) + own;
    for light in &scene.lights {
        colour += punctual(scene, light, p, &terms);
    }
    [colour.x, colour.y, colour.z, n_dot_l.max(0.0), specular, n_dot_l]
}

/// World to camera space, from the camera's own fields.
fn view(scene: &Scene) -> DMat4 {
    let c = &scene.camera;
    DMat4::look_at_rh(DVec3::from(c.eye), DVec3::from(c.target), DVec3::from(c.up))
}

/// One light of the scene's list: KHR_lights_punctual's falloff around the exercise's terms.
fn punctual(scene: &Scene, light: &Light, p: DVec3, terms: &dyn Fn(DVec3, DVec3) -> (DVec3, f64, f64)) -> DVec3 {
    let place = |at: [f64; 3], space: Space| match space {
        Space::Camera => DVec3::from(at),
        Space::World => view(scene).transform_point3(DVec3::from(at)),
    };
    let turn = |dir: [f64; 3], space: Space| match space {
        Space::Camera => DVec3::from(dir),
        Space::World => view(scene).transform_vector3(DVec3::from(dir)),
    };
    match light {
        Light::Directional(d) => terms(-turn(d.direction, d.space).normalize(), d.intensity * DVec3::from(d.color.0)).0,
        Light::Point(pt) => {
            let (l, falloff) = toward(place(pt.position, pt.space), p, pt.range);
            falloff * terms(l, pt.intensity * DVec3::from(pt.color.0)).0
        }
        Light::Spot(s) => {
            let (l, falloff) = toward(place(s.position, s.space), p, s.range);
            let (cos_inner, cos_outer) = (s.inner_cone_deg.to_radians().cos(), s.outer_cone_deg.to_radians().cos());
            let scale = 1.0 / (cos_inner - cos_outer).max(0.001);
            let offset = -cos_outer * scale;
            let cd = turn(s.direction, s.space).normalize().dot(-l);
            let angular = (cd * scale + offset).clamp(0.0, 1.0).powi(2);
            angular * falloff * terms(l, s.intensity * DVec3::from(s.color.0)).0
        }
    }
}

/// The unit vector toward a light at `light` and the falloff at distance d: the range
/// window over d².
fn toward(light: DVec3, p: DVec3, range: Option<f64>) -> (DVec3, f64) {
    let d = (light - p).length();
    let window = range.map_or(1.0, |r| (1.0 - (d / r).powi(4)).clamp(0.0, 1.0));
    ((light - p) / d, window / (d * d))
}

#[cfg(test)]
mod closed_forms {
    use super::*;
    use shading_study::scene::{PointSpec, Rgb, SpotSpec};

    /// A scene lit by `light` alone, a white matte material (kd 1, ks 0) and no ambient.
    fn matte(light: Light) -> Scene {
        let mut scene = Scene::default();
        scene.ambient_light.color = Rgb([0.0; 3]);
        scene.directional_light.color = Rgb([0.0; 3]);
        scene.material.color = Rgb([1.0; 3]);
        scene.material.kd = 1.0;
        scene.material.ks = 0.0;
        scene.lights = vec![light];
        scene
    }

    #[test]
    fn a_point_light_over_a_plane_gives_the_pool_of_the_inverse_square_law() {
        // Intensity I at height h over a plane facing it: at r from the foot, cos = h/√(h²+r²)
        // and 1/d² = 1/(h²+r²), so E(r) = I·h/(h²+r²)^{3/2}: I/h² at the foot, half that
        // where (h²+r²)^{3/2} = 2h³, at r = h·√(2^{2/3} − 1).
        let (h, intensity) = (0.3, 0.1);
        let scene = matte(Light::Point(PointSpec {
            position: [0.0, 0.0, -2.0 + h],
            intensity,
            space: Space::Camera,
            ..PointSpec::default()
        }));
        let at = |r: f64| lit(&scene, DVec3::new(r, 0.0, -2.0), DVec3::Z)[0];
        assert!((at(0.0) - intensity / (h * h)).abs() < 1e-12, "peak {}", at(0.0));
        let half = h * (2f64.powf(2.0 / 3.0) - 1.0).sqrt();
        assert!((at(half) - 0.5 * intensity / (h * h)).abs() < 1e-12, "half width {half}: {}", at(half));
        assert!((half / h - 0.766).abs() < 1e-3, "the half-maximum radius is 0.766 h");
        // With a range, the window 1 − (d/range)⁴ multiplies the same pool: at the foot,
        // d = h, so range 2h keeps 15/16 of it, and nothing lies at or past the range.
        let mut ranged = scene.clone();
        let Light::Point(p) = &mut ranged.lights[0] else { unreachable!() };
        p.range = Some(2.0 * h);
        let foot = lit(&ranged, DVec3::new(0.0, 0.0, -2.0), DVec3::Z)[0];
        assert!((foot - 15.0 / 16.0 * intensity / (h * h)).abs() < 1e-12, "{foot}");
        let rim = (3.0f64).sqrt() * h; // d = 2h
        assert_eq!(lit(&ranged, DVec3::new(rim, 0.0, -2.0), DVec3::Z)[0], 0.0);
    }

    #[test]
    fn a_spot_is_full_inside_its_inner_cone_dark_outside_its_outer_and_a_quarter_halfway_in_cosine() {
        let spot = |inner: f64, outer: f64| {
            matte(Light::Spot(SpotSpec {
                position: [0.0, 0.0, 0.0],
                direction: [0.0, 0.0, -1.0],
                intensity: 1.0,
                inner_cone_deg: inner,
                outer_cone_deg: outer,
                space: Space::Camera,
                ..SpotSpec::default()
            }))
        };
        let scene = spot(20.0, 30.0);
        // On the plane z = −1 facing the light, at angle θ off the axis: E = cos³θ, times
        // the cone's factor.
        let at = |theta_deg: f64| {
            let t = theta_deg.to_radians();
            lit(&scene, DVec3::new(t.tan(), 0.0, -1.0), DVec3::Z)[0] / t.cos().powi(3)
        };
        assert!((at(0.0) - 1.0).abs() < 1e-12 && (at(19.9) - 1.0).abs() < 1e-12);
        assert_eq!(at(30.0), 0.0);
        assert_eq!(at(45.0), 0.0);
        let halfway = (0.5 * (20f64.to_radians().cos() + 30f64.to_radians().cos())).acos().to_degrees();
        assert!((at(halfway) - 0.25).abs() < 1e-9, "{}", at(halfway));
    }

    #[test]
    fn the_exercise_light_at_closed_form_points() {
        // Straight on (n = l = v): i = ambient + kd·s·material + ks·s (r·v = 1).
        let mut scene = Scene::default();
        scene.directional_light.direction = [0.0, 0.0, 1.0];
        let at = lit(&scene, DVec3::new(0.0, 0.0, -3.0), DVec3::Z);
        let ambient = 32.0 / 255.0;
        assert!((at[0] - (ambient + 0.7)).abs() < 1e-12, "red: ambient and the white specular");
        assert!((at[1] - (ambient + 0.7 + 0.7)).abs() < 1e-12, "green: and the green diffuse");
        assert_eq!([at[3], at[4], at[5]], [1.0, 1.0, 1.0]);
        // The light behind the surface: no diffuse, and the specular is not gated by n·l,
        // so a mirror direction toward the viewer still lights it (the exercise's text).
        scene.directional_light.direction = [0.0, 0.0, -1.0];
        let behind = lit(&scene, DVec3::new(0.0, 0.0, -3.0), DVec3::Z);
        assert_eq!(behind[5], -1.0);
        assert_eq!(behind[3], 0.0);
        // r = 2(n·l)n − l = −2z + z = −z, away from the viewer: r·v = −1, no specular.
        assert_eq!(behind[4], 0.0);
    }
}

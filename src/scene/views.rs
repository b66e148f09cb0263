//! The views a scene can have: what moves (the object turning about an axis, the camera
//! orbiting its target, the directional light turning) and over which range, declared in
//! the scene (`"views": {"rotation_y_deg": [0, 360]}`) or on the command line
//! (`--views rotation_y_deg=0:360`). A view is one point of that box; [`ViewRange::apply`]
//! makes its scene.

use std::collections::BTreeMap;

use glam::{DMat3, DMat4, DVec3};
use serde::{Deserialize, Serialize};

use super::Scene;

/// One thing that moves, in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewParameter {
    /// Every object turned about the world x axis through its own origin.
    RotationXDeg,
    /// Every object turned about the world y axis through its own origin (a turntable).
    RotationYDeg,
    /// Every object turned about the world z axis through its own origin.
    RotationZDeg,
    /// The camera's eye turned about the up axis through its target.
    CameraAzimuthDeg,
    /// The camera's eye raised toward the up axis, in (−90, 90) with the azimuth's.
    CameraElevationDeg,
    /// The directional light turned about the camera's y axis.
    LightAzimuthDeg,
    /// The directional light turned about the camera's x axis.
    LightElevationDeg,
}

impl ViewParameter {
    /// Every parameter, in the order views name them.
    pub const ALL: [ViewParameter; 7] = [
        ViewParameter::RotationXDeg,
        ViewParameter::RotationYDeg,
        ViewParameter::RotationZDeg,
        ViewParameter::CameraAzimuthDeg,
        ViewParameter::CameraElevationDeg,
        ViewParameter::LightAzimuthDeg,
        ViewParameter::LightElevationDeg,
    ];

    /// Its name, as the scene and the command line write it (serde's spelling).
    pub fn name(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    }

    fn named(name: &str) -> Option<ViewParameter> {
        ViewParameter::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether its range is a whole turn where the two ends are the same view.
    fn periodic(self) -> bool {
        !matches!(self, ViewParameter::CameraElevationDeg)
    }
}

/// The range of every parameter that moves: a box of views.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ViewRange(pub BTreeMap<ViewParameter, [f64; 2]>);

/// One view of a range: a value per parameter, in the range's order.
pub type ViewPoint = Vec<f64>;

/// The widest range a parameter may have: one turn and a bit, so `[-180, 180]` and
/// `[0, 360]` both pass.
const MAX_SPAN_DEG: f64 = 360.0;

impl ViewRange {
    /// Parses `rotation_y_deg=0:360,camera_elevation_deg=-20:20`.
    pub fn parse(text: &str) -> Result<ViewRange, String> {
        let mut range = BTreeMap::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (name, span) = part
                .split_once('=')
                .ok_or_else(|| format!("`{part}` is not NAME=FROM:TO; e.g. rotation_y_deg=0:360"))?;
            let parameter = ViewParameter::named(name.trim()).ok_or_else(|| {
                let names: Vec<String> = ViewParameter::ALL.iter().map(|p| p.name()).collect();
                format!("`{}` is not a view parameter; use one of {}", name.trim(), names.join(", "))
            })?;
            let (from, to) =
                span.split_once(':').ok_or_else(|| format!("`{span}` is not FROM:TO in degrees; e.g. 0:360"))?;
            let number = |s: &str| {
                s.trim().parse::<f64>().map_err(|_| format!("`{}` in `{part}` is not a number of degrees", s.trim()))
            };
            if range.insert(parameter, [number(from)?, number(to)?]).is_some() {
                return Err(format!("`{}` is given twice; give each parameter once", parameter.name()));
            }
        }
        let range = ViewRange(range);
        range.check().map_err(|(_, message)| message)?;
        Ok(range)
    }

    /// The first problem as (parameter, message), if any.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.0.is_empty() {
            return Err((String::new(), "names nothing that moves; e.g. rotation_y_deg=0:360".into()));
        }
        for (&parameter, &[from, to]) in &self.0 {
            let name = parameter.name();
            let fail = |message: String| Err((name.clone(), message));
            if !from.is_finite() || !to.is_finite() {
                return fail(format!("[{from}, {to}] is not finite; give the range in degrees"));
            }
            if from > to {
                return fail(format!("[{from}, {to}] runs backwards; give [{to}, {from}]"));
            }
            if to - from > MAX_SPAN_DEG {
                return fail(format!("[{from}, {to}] spans more than one turn; use at most 360°"));
            }
            if parameter == ViewParameter::CameraElevationDeg && (from <= -90.0 || to >= 90.0) {
                return fail(format!(
                    "[{from}, {to}] reaches a pole, where the camera's up is undefined; keep it inside (-90, 90)"
                ));
            }
        }
        Ok(())
    }

    /// The parameters, in order.
    pub fn parameters(&self) -> Vec<ViewParameter> {
        self.0.keys().copied().collect()
    }

    /// The box's bounds, per parameter in order.
    pub fn bounds(&self) -> Vec<[f64; 2]> {
        self.0.values().copied().collect()
    }

    /// The range's name for a view: `rotation_y_deg=40`, joined by commas.
    pub fn name_of(&self, point: &[f64]) -> String {
        self.parameters()
            .iter()
            .zip(point)
            .map(|(p, v)| format!("{}={}", p.name(), round_to_thousandths(*v)))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The range as written on the command line.
    pub fn describe(&self) -> String {
        self.0.iter().map(|(p, [a, b])| format!("{}={a}:{b}", p.name())).collect::<Vec<_>>().join(",")
    }

    /// `point` brought inside the box: a periodic parameter spanning a whole turn wraps,
    /// any other is clamped.
    pub fn clamp(&self, point: &[f64]) -> ViewPoint {
        self.0
            .iter()
            .zip(point)
            .map(|((p, &[lo, hi]), &v)| {
                if p.periodic() && hi - lo >= MAX_SPAN_DEG {
                    lo + (v - lo).rem_euclid(MAX_SPAN_DEG)
                } else {
                    v.clamp(lo, hi)
                }
            })
            .collect()
    }

    /// A grid of about `count` views spread over the box: `per` values per parameter
    /// (per^d ≈ count), the ends of a whole turn counted once.
    pub fn grid(&self, count: usize) -> Vec<ViewPoint> {
        let per = self.per_parameter(count);
        let axes: Vec<Vec<f64>> = self
            .0
            .iter()
            .map(|(p, &[lo, hi])| {
                let whole = p.periodic() && hi - lo >= MAX_SPAN_DEG;
                let steps = if whole || per == 1 { per } else { per - 1 };
                (0..per)
                    .map(|k| if steps == 0 { 0.5 * (lo + hi) } else { lo + (hi - lo) * k as f64 / steps as f64 })
                    .collect()
            })
            .collect();
        let mut points: Vec<ViewPoint> = vec![Vec::new()];
        for axis in &axes {
            points = points.iter().flat_map(|p| axis.iter().map(move |&v| [p.clone(), vec![v]].concat())).collect();
        }
        points
    }

    /// The grid's spacing per parameter for a grid of `count` views.
    pub fn grid_step(&self, count: usize) -> Vec<f64> {
        let per = self.per_parameter(count) as f64;
        self.0.values().map(|[lo, hi]| (hi - lo) / per).collect()
    }

    /// Values per parameter of a grid of about `count` views: per^d ≈ count.
    fn per_parameter(&self, count: usize) -> usize {
        let d = self.0.len().max(1);
        ((count.max(1) as f64).powf(1.0 / d as f64).round() as usize).max(1)
    }

    /// The scene of one view of `base`.
    pub fn apply(&self, base: &Scene, point: &[f64]) -> Scene {
        let mut scene = base.clone();
        let value = |parameter: ViewParameter| {
            self.0.keys().position(|&p| p == parameter).map_or(0.0, |k| point[k]).to_radians()
        };
        let turn = DMat4::from_rotation_x(value(ViewParameter::RotationXDeg))
            * DMat4::from_rotation_y(value(ViewParameter::RotationYDeg))
            * DMat4::from_rotation_z(value(ViewParameter::RotationZDeg));
        if turn != DMat4::IDENTITY {
            turn_objects(&mut scene, turn);
        }
        let (azimuth, elevation) = (value(ViewParameter::CameraAzimuthDeg), value(ViewParameter::CameraElevationDeg));
        if azimuth != 0.0 || elevation != 0.0 {
            orbit_camera(&mut scene, azimuth, elevation);
        }
        let (azimuth, elevation) = (value(ViewParameter::LightAzimuthDeg), value(ViewParameter::LightElevationDeg));
        if azimuth != 0.0 || elevation != 0.0 {
            let turned = DMat3::from_rotation_y(azimuth)
                * DMat3::from_rotation_x(-elevation)
                * DVec3::from_array(scene.directional_light.direction);
            scene.directional_light.direction = turned.to_array();
        }
        scene
    }
}

fn round_to_thousandths(v: f64) -> f64 {
    let r = (v * 1000.0).round() / 1000.0;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// Each object's model matrix M becomes T(o) · turn · T(−o) · M, o its origin in the world.
fn turn_objects(scene: &mut Scene, turn: DMat4) {
    let about = |m: DMat4| {
        let origin = m.w_axis.truncate();
        DMat4::from_translation(origin) * turn * DMat4::from_translation(-origin) * m
    };
    if scene.objects.is_empty() {
        scene.object.matrix = Some(about(scene.model_matrix()).to_cols_array());
    }
    for k in 0..scene.objects.len() {
        let m = scene.object_scene(k).model_matrix();
        scene.objects[k].matrix = Some(about(m).to_cols_array());
    }
}

/// The eye turned by `azimuth` about the up axis through the target, then raised by
/// `elevation` toward it.
fn orbit_camera(scene: &mut Scene, azimuth: f64, elevation: f64) {
    let camera = &mut scene.camera;
    let (eye, target, up) =
        (DVec3::from_array(camera.eye), DVec3::from_array(camera.target), DVec3::from_array(camera.up).normalize());
    let offset = eye - target;
    let side = up.cross(offset).normalize_or_zero();
    let raised = if side == DVec3::ZERO { offset } else { DMat3::from_axis_angle(side, -elevation) * offset };
    camera.eye = (target + DMat3::from_axis_angle(up, azimuth) * raised).to_array();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn a_turn_about_y_moves_the_objects_x_axis_toward_minus_z() {
        let range = ViewRange::parse("rotation_y_deg=0:360").unwrap();
        let scene = range.apply(&Scene::default(), &[90.0]);
        let m = scene.model_matrix();
        // R_y(90°) maps +x to −z and leaves y alone.
        assert!(close(m.transform_vector3(DVec3::X), -DVec3::Z));
        assert!(close(m.transform_vector3(DVec3::Y), DVec3::Y));
    }

    #[test]
    fn an_object_turns_about_its_own_origin() {
        let mut base = Scene::default();
        base.object.transform.translation = [2.0, 0.0, 0.0];
        let scene = ViewRange::parse("rotation_y_deg=0:360").unwrap().apply(&base, &[180.0]);
        let m = scene.model_matrix();
        assert!(close(m.transform_point3(DVec3::ZERO), DVec3::new(2.0, 0.0, 0.0)));
        assert!(close(m.transform_point3(DVec3::X), DVec3::new(1.0, 0.0, 0.0)));
    }

    #[test]
    fn the_camera_orbits_its_target_at_its_distance() {
        let range = ViewRange::parse("camera_azimuth_deg=-90:90,camera_elevation_deg=-30:30").unwrap();
        let scene = range.apply(&Scene::default(), &[90.0, 30.0]);
        // From (0, 0, 3.5): a quarter turn about +y to (3.5, 0, 0), then 30° up.
        let eye = DVec3::from_array(scene.camera.eye);
        let expected = DVec3::new(3.5 * 30f64.to_radians().cos(), 3.5 * 0.5, 0.0);
        assert!(close(eye, expected), "{eye}");
    }

    #[test]
    fn the_light_turns_about_the_camera_axes() {
        let mut base = Scene::default();
        base.directional_light.direction = [0.0, 0.0, 1.0];
        let range = ViewRange::parse("light_azimuth_deg=0:90").unwrap();
        let d = DVec3::from_array(range.apply(&base, &[90.0]).directional_light.direction);
        assert!(close(d, DVec3::X), "{d}");
        let range = ViewRange::parse("light_elevation_deg=0:90").unwrap();
        let d = DVec3::from_array(range.apply(&base, &[90.0]).directional_light.direction);
        assert!(close(d, DVec3::Y), "{d}");
    }

    #[test]
    fn a_grid_over_a_whole_turn_counts_its_ends_once() {
        let range = ViewRange::parse("rotation_y_deg=0:360").unwrap();
        let grid: Vec<f64> = range.grid(4).into_iter().map(|p| p[0]).collect();
        assert_eq!(grid, vec![0.0, 90.0, 180.0, 270.0]);
        let range = ViewRange::parse("camera_elevation_deg=-30:30").unwrap();
        let grid: Vec<f64> = range.grid(3).into_iter().map(|p| p[0]).collect();
        assert_eq!(grid, vec![-30.0, 0.0, 30.0]);
        assert_eq!(ViewRange::parse("rotation_x_deg=0:360,rotation_y_deg=0:360").unwrap().grid(16).len(), 16);
    }

    #[test]
    fn a_whole_turn_wraps_and_a_part_clamps() {
        let range = ViewRange::parse("rotation_y_deg=0:360,camera_elevation_deg=-30:30").unwrap();
        assert_eq!(range.clamp(&[370.0, 45.0]), vec![10.0, 30.0]);
        assert_eq!(range.clamp(&[-10.0, -45.0]), vec![350.0, -30.0]);
    }

    #[test]
    fn bad_ranges_say_what_would_fix_them() {
        let bad = |text: &str| ViewRange::parse(text).unwrap_err();
        assert!(bad("rotation_w_deg=0:1").contains("use one of rotation_x_deg"));
        assert!(bad("rotation_y_deg=0").contains("FROM:TO"));
        assert!(bad("rotation_y_deg=90:0").contains("give [0, 90]"));
        assert!(bad("rotation_y_deg=0:720").contains("at most 360"));
        assert!(bad("camera_elevation_deg=-90:0").contains("(-90, 90)"));
        assert!(bad("rotation_y_deg=0:1,rotation_y_deg=0:2").contains("twice"));
        assert!(bad("rotation_y_deg=a:1").contains("`a`"));
        assert!(bad("").contains("names nothing"));
    }
}

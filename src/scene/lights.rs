//! The scene's other lights: directional, point and spot, named after glTF's
//! KHR_lights_punctual, and their checks.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{Checks, Rgb, SceneError};

/// Most lights a scene's `lights` list may hold.
pub const MAX_LIGHTS: usize = 8;

/// Where a light's position and direction are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Space {
    /// Camera space, as the exercise's light direction.
    #[default]
    Camera,
    /// World space, moved into camera space by the view matrix.
    World,
}

/// One more light, as glTF's KHR_lights_punctual defines it: `{"point": {…}}`,
/// `{"spot": {…}}` or `{"directional": {…}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Light {
    /// Parallel light along `direction`.
    Directional(DirectionalSpec),
    /// Light from a point, falling off as 1/d².
    Point(PointSpec),
    /// A point light limited to a cone around `direction`.
    Spot(SpotSpec),
}

/// A directional light of the `lights` list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DirectionalSpec {
    /// Where the light travels (glTF's −z of the light node), any non-zero length. The
    /// exercise's `directional_light.direction` points the other way: toward the light.
    pub direction: [f64; 3],
    /// Colour.
    pub color: Rgb,
    /// Intensity: the colour's multiplier.
    pub intensity: f64,
    /// Where `direction` is given.
    pub space: Space,
}

impl Default for DirectionalSpec {
    fn default() -> Self {
        Self { direction: [0.0, 0.0, -1.0], color: Rgb([1.0; 3]), intensity: 1.0, space: Space::Camera }
    }
}

/// A point light.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PointSpec {
    /// Position.
    pub position: [f64; 3],
    /// Colour.
    pub color: Rgb,
    /// Intensity: the colour's multiplier at distance 1.
    pub intensity: f64,
    /// Distance beyond which it lights nothing (a smooth window); unlimited when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<f64>,
    /// Where `position` is given.
    pub space: Space,
}

impl Default for PointSpec {
    fn default() -> Self {
        Self { position: [0.0; 3], color: Rgb([1.0; 3]), intensity: 1.0, range: None, space: Space::Camera }
    }
}

/// A spot light.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpotSpec {
    /// Position.
    pub position: [f64; 3],
    /// Where the light points, any non-zero length.
    pub direction: [f64; 3],
    /// Colour.
    pub color: Rgb,
    /// Intensity: the colour's multiplier at distance 1 inside the inner cone.
    pub intensity: f64,
    /// Distance beyond which it lights nothing (a smooth window); unlimited when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<f64>,
    /// Angle from the axis inside which the light is full, degrees.
    pub inner_cone_deg: f64,
    /// Angle from the axis outside which it is dark, degrees (inner < outer ≤ 90).
    pub outer_cone_deg: f64,
    /// Where `position` and `direction` are given.
    pub space: Space,
}

impl Default for SpotSpec {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            direction: [0.0, 0.0, -1.0],
            color: Rgb([1.0; 3]),
            intensity: 1.0,
            range: None,
            inner_cone_deg: 0.0,
            outer_cone_deg: 45.0,
            space: Space::Camera,
        }
    }
}

impl Light {
    /// Its kind, as the scene names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Light::Directional(_) => "directional",
            Light::Point(_) => "point",
            Light::Spot(_) => "spot",
        }
    }

    fn color_and_intensity(&self) -> (Rgb, f64) {
        match self {
            Light::Directional(l) => (l.color, l.intensity),
            Light::Point(l) => (l.color, l.intensity),
            Light::Spot(l) => (l.color, l.intensity),
        }
    }

    /// Colour times intensity.
    pub fn radiance(&self) -> DVec3 {
        let (color, intensity) = self.color_and_intensity();
        color.to_vec() * intensity
    }

    /// Its position, for point and spot lights.
    pub fn position(&self) -> Option<[f64; 3]> {
        match self {
            Light::Directional(_) => None,
            Light::Point(l) => Some(l.position),
            Light::Spot(l) => Some(l.position),
        }
    }

    /// Where it points, for directional and spot lights.
    pub fn direction(&self) -> Option<[f64; 3]> {
        match self {
            Light::Directional(l) => Some(l.direction),
            Light::Point(_) => None,
            Light::Spot(l) => Some(l.direction),
        }
    }

    /// Its range, where it has one.
    pub fn range(&self) -> Option<f64> {
        match self {
            Light::Directional(_) => None,
            Light::Point(l) => l.range,
            Light::Spot(l) => l.range,
        }
    }

    /// Where its position and direction are given.
    pub fn space(&self) -> Space {
        match self {
            Light::Directional(l) => l.space,
            Light::Point(l) => l.space,
            Light::Spot(l) => l.space,
        }
    }
}

impl Checks<'_> {
    pub(super) fn lights(&self, lights: &[Light]) -> Result<(), SceneError> {
        if lights.len() > MAX_LIGHTS {
            return Err(self.fail(
                "lights",
                format!("holds {} lights; use at most {MAX_LIGHTS} (merge or drop some)", lights.len()),
            ));
        }
        for (k, light) in lights.iter().enumerate() {
            let field = |name: &str| format!("lights[{k}].{}.{name}", light.kind());
            let (color, intensity) = light.color_and_intensity();
            self.unit_color(&field("color"), color)?;
            self.non_negative(&field("intensity"), intensity)?;
            if let Some(position) = light.position() {
                self.finite3(&field("position"), position)?;
            }
            if let Some(direction) = light.direction() {
                self.finite3(&field("direction"), direction)?;
                if DVec3::from_array(direction).length() == 0.0 {
                    return Err(self.fail(
                        &field("direction"),
                        "is zero-length; give where the light points, e.g. [0, 0, -1]".into(),
                    ));
                }
            }
            if let Some(range) = light.range() {
                if !(range.is_finite() && range > 0.0) {
                    return Err(self.fail(
                        &field("range"),
                        format!("{range} must be a finite distance > 0; leave it out for an unlimited range"),
                    ));
                }
            }
            if let Light::Spot(spot) = light {
                let (inner, outer) = (spot.inner_cone_deg, spot.outer_cone_deg);
                if !(inner.is_finite() && (0.0..90.0).contains(&inner)) {
                    return Err(self.fail(&field("inner_cone_deg"), format!("{inner} is outside 0..90; use e.g. 20")));
                }
                if !(outer.is_finite() && outer > inner && outer <= 90.0) {
                    return Err(self.fail(
                        &field("outer_cone_deg"),
                        format!("{outer} must be above inner_cone_deg ({inner}) and at most 90; use e.g. 30"),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_gives_its_own_radiance_position_direction_and_range() {
        let color = Rgb([0.5, 0.25, 1.0]);
        let directional = Light::Directional(DirectionalSpec {
            direction: [1.0, 2.0, 3.0],
            color,
            intensity: 4.0,
            ..Default::default()
        });
        let point = Light::Point(PointSpec {
            position: [4.0, 5.0, 6.0],
            color,
            intensity: 2.0,
            range: Some(7.0),
            ..Default::default()
        });
        let spot = Light::Spot(SpotSpec {
            position: [-1.0, -2.0, -3.0],
            direction: [0.0, 1.0, 0.0],
            color,
            intensity: 0.5,
            range: Some(9.0),
            ..Default::default()
        });
        assert_eq!(directional.radiance(), DVec3::new(2.0, 1.0, 4.0));
        assert_eq!(point.radiance(), DVec3::new(1.0, 0.5, 2.0));
        assert_eq!(spot.radiance(), DVec3::new(0.25, 0.125, 0.5));
        assert_eq!(
            [directional.position(), point.position(), spot.position()],
            [None, Some([4.0, 5.0, 6.0]), Some([-1.0, -2.0, -3.0])]
        );
        assert_eq!(
            [directional.direction(), point.direction(), spot.direction()],
            [Some([1.0, 2.0, 3.0]), None, Some([0.0, 1.0, 0.0])]
        );
        assert_eq!([directional.range(), point.range(), spot.range()], [None, Some(7.0), Some(9.0)]);
        assert_eq!([directional.kind(), point.kind(), spot.kind()], ["directional", "point", "spot"]);
        for light in [
            Light::Directional(DirectionalSpec { space: Space::World, ..Default::default() }),
            Light::Point(PointSpec { space: Space::World, ..Default::default() }),
            Light::Spot(SpotSpec { space: Space::World, ..Default::default() }),
        ] {
            assert_eq!(light.space(), Space::World, "{light:?}");
        }
    }
}

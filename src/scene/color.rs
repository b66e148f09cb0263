//! Colours as scene files write them: `"#rrggbb"` or `[r, g, b]`.

use std::fmt;

use glam::DVec3;
use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A linear RGB colour with components in 0..1, written `"#rrggbb"` or `[r, g, b]`.
///
/// Hex digits are raw values (`0x20` is 32/255): the exercise has no colour management.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgb(pub [f64; 3]);

impl Rgb {
    /// `0xrrggbb` as raw 0..1 components.
    pub fn from_hex(hex: u32) -> Self {
        let channel = |shift: u32| f64::from((hex >> shift) & 0xff) / 255.0;
        Rgb([channel(16), channel(8), channel(0)])
    }

    /// The components as a vector.
    pub fn to_vec(self) -> DVec3 {
        DVec3::from_array(self.0)
    }
}

impl Serialize for Rgb {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Rgb {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct RgbVisitor;
        impl<'de> Visitor<'de> for RgbVisitor {
            type Value = Rgb;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r##"a colour as "#rrggbb" or [r, g, b] with components in 0..1"##)
            }

            fn visit_str<E: de::Error>(self, text: &str) -> Result<Rgb, E> {
                let digits = text.strip_prefix('#').unwrap_or("");
                if digits.len() != 6 || !digits.chars().all(|c| c.is_ascii_hexdigit()) {
                    return Err(E::custom(format!(
                        r##"invalid colour "{text}": expected "#rrggbb" with six hex digits, e.g. "#00ff00""##
                    )));
                }
                let hex = u32::from_str_radix(digits, 16).map_err(E::custom)?;
                Ok(Rgb::from_hex(hex))
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Rgb, A::Error> {
                let mut rgb = [0.0; 3];
                for (i, slot) in rgb.iter_mut().enumerate() {
                    *slot =
                        seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &"3 components [r, g, b]"))?;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &"3 components [r, g, b]"));
                }
                Ok(Rgb(rgb))
            }
        }
        deserializer.deserialize_any(RgbVisitor)
    }
}

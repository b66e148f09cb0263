//! Per-pixel colour error between a reference and a test frame, on displayed values.

use crate::frame::Frame;

use super::DiffError;

/// Per-pixel errors of a test frame against a reference, on displayed values (each channel
/// clamped to 0..1, as an 8-bit framebuffer would show it). Uncovered pixels hold 0 and are
/// excluded by `mask`.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Whether a pixel is compared: covered in either frame.
    pub mask: Vec<bool>,
    /// max over R, G, B of |test − reference|, in 0..1.
    pub max_channel: Vec<f32>,
    /// Euclidean RGB distance ‖test − reference‖, in 0..√3.
    pub euclidean: Vec<f32>,
}

/// A displayed channel. NaN shows as 1 so that a broken pixel counts as fully wrong rather
/// than vanishing from the statistics.
fn displayed(value: f32) -> f32 {
    if value.is_nan() {
        1.0
    } else {
        value.clamp(0.0, 1.0)
    }
}

/// Checks that two frames can be compared pixel for pixel.
pub(crate) fn check_sizes(reference: &Frame, test: &Frame) -> Result<(), DiffError> {
    if (reference.width, reference.height) != (test.width, test.height) {
        return Err(DiffError::SizeMismatch {
            reference: (reference.width, reference.height),
            test: (test.width, test.height),
        });
    }
    Ok(())
}

impl ErrorMap {
    /// Compares `test` with `reference`. A pixel is compared where either frame covers it,
    /// so coverage differences count as error instead of hiding.
    pub fn new(reference: &Frame, test: &Frame) -> Result<ErrorMap, DiffError> {
        check_sizes(reference, test)?;
        let n = reference.color.len();
        let mut map = ErrorMap {
            width: reference.width,
            height: reference.height,
            mask: vec![false; n],
            max_channel: vec![0.0; n],
            euclidean: vec![0.0; n],
        };
        let pixels = reference.color.iter().zip(&test.color);
        let outputs = map.mask.iter_mut().zip(map.max_channel.iter_mut().zip(map.euclidean.iter_mut()));
        for ((r, t), (mask, (max_channel, euclidean))) in pixels.zip(outputs) {
            *mask = r[3] > 0.5 || t[3] > 0.5;
            if *mask {
                let d = [0, 1, 2].map(|c| (displayed(t[c]) - displayed(r[c])).abs());
                *max_channel = d[0].max(d[1]).max(d[2]);
                *euclidean = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            }
        }
        Ok(map)
    }
}

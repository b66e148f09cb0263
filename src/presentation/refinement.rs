//! A refinement's pictures: each view's error before and after, and the refined mesh's
//! visible edges over its render.

use image::{Rgb, RgbImage};

use crate::frame::Frame;
use crate::presentation::heatmap::heatmap_image;
use crate::study::ViewPictures;

/// One view's pictures, ready to encode.
pub struct RefinePictures {
    /// Gouraud on the original mesh against the reference, as a heatmap.
    pub before: RgbImage,
    /// Gouraud on the refined mesh against the reference.
    pub after: RgbImage,
    /// The Gouraud render on the refined mesh with its visible triangle edges drawn.
    pub wireframe: RgbImage,
}

/// Draws a view's pictures, the heatmaps on 0..`scale`.
pub fn refine_pictures(view: &ViewPictures, scale: f64) -> RefinePictures {
    RefinePictures {
        before: heatmap_image(&view.before, scale as f32),
        after: heatmap_image(&view.after, scale as f32),
        wireframe: wireframe(&view.render, &view.triangle_ids),
    }
}

/// The Gouraud render with the visible edges of its triangles drawn, half white: pixels
/// whose triangle differs from the one right of or below them.
pub fn wireframe(frame: &Frame, ids: &[u32]) -> RgbImage {
    let (w, h) = (frame.width, frame.height);
    let rgb = frame.to_rgb8();
    let mut image = RgbImage::from_raw(w, h, rgb).expect("frame buffer matches its size");
    let at = |x: u32, y: u32| ids[(y * w + x) as usize];
    for y in 0..h {
        for x in 0..w {
            let id = at(x, y);
            if (x + 1 < w && at(x + 1, y) != id) || (y + 1 < h && at(x, y + 1) != id) {
                let Rgb(p) = *image.get_pixel(x, y);
                image.put_pixel(x, y, Rgb(p.map(|c| ((u16::from(c) + 255) / 2) as u8)));
            }
        }
    }
    image
}

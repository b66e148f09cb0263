//! Which object each pixel shows, as a picture beside a case's heatmap: one colour per
//! object, its name written at the middle of its pixels, so the heatmap can be read per
//! object.

use image::{Rgb, RgbImage};

use super::draw::{text, text_extent};

/// The objects' map: `ids` (object + 1 per pixel, 0 for none) coloured by object.
pub fn object_map(names: &[String], ids: &[u32], width: u32, height: u32) -> RgbImage {
    let colour = |id: u32| -> Rgb<u8> {
        if id == 0 {
            return Rgb([0, 0, 0]);
        }
        let c = colorous::CATEGORY10[(id as usize - 1) % colorous::CATEGORY10.len()];
        Rgb([c.r, c.g, c.b])
    };
    let mut image = RgbImage::from_fn(width, height, |x, y| colour(ids[(y * width + x) as usize]));
    for (k, name) in names.iter().enumerate() {
        let (mut sx, mut sy, mut n) = (0u64, 0u64, 0u64);
        for (i, &id) in ids.iter().enumerate() {
            if id == k as u32 + 1 {
                sx += i as u64 % u64::from(width);
                sy += i as u64 / u64::from(width);
                n += 1;
            }
        }
        if n == 0 {
            continue;
        }
        let (w, h) = text_extent(name);
        let x = (sx / n) as i32 - w as i32 / 2;
        let y = (sy / n) as i32 - h as i32 / 2;
        text(&mut image, Rgb([255, 255, 255]), x.max(0), y.max(0), name);
    }
    image
}

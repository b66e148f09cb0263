//! [`Frame`]: the image every stage passes around.

/// A rendered or loaded image: row-major, top row first, one entry per pixel. Pixel (x, y)
/// has its centre at (x + 0.5, y + 0.5).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Lighting value (r, g, b, coverage), unclamped; coverage is 1 where the object (or
    /// an opaque PNG pixel) is and 0 elsewhere, where the colour is the background.
    pub color: Vec<[f32; 4]>,
    /// Per pixel (diffuse max(0, n·l), specular max(0, r·v)^m, raw n·l, coverage), zero
    /// where uncovered. Rendered frames have them; images loaded from files do not.
    pub terms: Option<Vec<[f32; 4]>>,
}

impl Frame {
    /// Index of pixel (x, y) in the buffers.
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// Whether pixel `i` is covered.
    pub fn is_covered(&self, i: usize) -> bool {
        self.color[i][3] > 0.5
    }

    /// The frame with only the pixels `keep` accepts covered: the rest become background
    /// with coverage 0 and no terms, so a diff of two masked frames judges those pixels
    /// alone.
    pub fn masked(&self, keep: impl Fn(usize) -> bool) -> Frame {
        let mut out = self.clone();
        for i in 0..out.color.len() {
            if !keep(i) {
                out.color[i][3] = 0.0;
                if let Some(terms) = &mut out.terms {
                    terms[i] = [0.0; 4];
                }
            }
        }
        out
    }

    /// Number of covered pixels.
    pub fn covered_count(&self) -> usize {
        self.color.iter().filter(|c| c[3] > 0.5).count()
    }

    /// The colour as an 8-bit framebuffer shows it: each channel clamped to 0..1 and
    /// rounded to the nearest of 256 levels, no sRGB encoding (the exercise wrote raw
    /// values). RGB, row-major.
    pub fn to_rgb8(&self) -> Vec<u8> {
        use rayon::prelude::*;
        let mut rgb = vec![0u8; self.color.len() * 3];
        rgb.par_chunks_mut(3 << 14).zip(self.color.par_chunks(1 << 14)).for_each(|(out, pixels)| {
            for (o, c) in out.chunks_exact_mut(3).zip(pixels) {
                o.copy_from_slice(&[to_level(c[0]), to_level(c[1]), to_level(c[2])]);
            }
        });
        rgb
    }
}

/// A value as an 8-bit channel: clamped to 0..1 (NaN as 0), then value · 255 rounded to the
/// nearest level, halves up, exactly (an f32 product would round some values just below a
/// half level up to it).
#[inline]
pub fn to_level(value: f32) -> u8 {
    // Compare-and-select clamps, and an f64 product and +0.5 that are both exact: several
    // times faster than f32::clamp and round.
    let low = if value > 0.0 { value } else { 0.0 };
    let unit = if low < 1.0 { low } else { 1.0 };
    (f64::from(unit) * 255.0 + 0.5) as u8
}

/// An 8-bit image as decoded from a file: RGB or RGBA, row-major, top row first. A diff
/// reads its bytes as they are, so its float frame (16 bytes a pixel) need never exist.
#[derive(Debug, Clone, PartialEq)]
pub struct Pixels8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// 3 (RGB, every pixel covered) or 4 (RGBA, covered where alpha > 0).
    pub channels: usize,
    /// The channels of each pixel in turn.
    pub data: Vec<u8>,
}

impl Pixels8 {
    /// The whole image as a frame: colours k/255, coverage 0 or 1, no terms.
    pub fn to_frame(&self) -> Frame {
        let color = self.data.chunks_exact(self.channels).map(levels_of).collect();
        Frame { width: self.width, height: self.height, color, terms: None }
    }

    /// The RGB bytes (the alpha left out).
    pub fn rgb(&self) -> std::borrow::Cow<'_, [u8]> {
        match self.channels {
            3 => std::borrow::Cow::Borrowed(&self.data),
            _ => self.data.chunks_exact(self.channels).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        }
    }

    /// [`Pixels8::rgb`], owned.
    pub fn into_rgb(self) -> Vec<u8> {
        match self.channels {
            3 => self.data,
            _ => self.rgb().into_owned(),
        }
    }
}

/// One 8-bit pixel (RGB, or RGBA covered where alpha > 0) as a frame holds it: each channel
/// k/255, coverage 0 or 1.
#[inline(always)]
pub(crate) fn levels_of(pixel: &[u8]) -> [f32; 4] {
    let coverage = f32::from(u8::from(covered(pixel)));
    [LEVELS[pixel[0] as usize], LEVELS[pixel[1] as usize], LEVELS[pixel[2] as usize], coverage]
}

/// Whether an 8-bit pixel is covered: always without alpha (RGB), else where alpha > 0.
#[inline(always)]
pub(crate) fn covered(pixel: &[u8]) -> bool {
    pixel.len() == 3 || pixel[3] > 0
}

/// Each 8-bit level as a frame's colour holds it: k/255.
static LEVELS: [f32; 256] = {
    let mut levels = [0f32; 256];
    let mut k = 0;
    while k < 256 {
        levels[k] = k as f32 / 255.0;
        k += 1;
    }
    levels
};

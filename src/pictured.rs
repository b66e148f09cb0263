//! [`Shown`]: a frame as the pictures show it, built from the whole frame or band by band
//! (so a large frame's floats never need to exist at once).

use image::RgbImage;

use crate::diff::{check_sizes, BandedDiff, Coverage, Diff, DiffError, DiffOptions, F32x4, TermWeights};
use crate::frame::{to_level, Frame};

/// Tallest panel in a composite: larger inputs are reduced by an integer factor, so the
/// composite stays viewable (the full-resolution heatmap is its own file).
pub const COMPOSITE_MAX_HEIGHT: u32 = 1024;

/// The integer reduction that brings `height` within [`COMPOSITE_MAX_HEIGHT`].
pub(crate) fn composite_factor(height: u32) -> u32 {
    height.div_ceil(COMPOSITE_MAX_HEIGHT).max(1)
}

/// A frame's displayed 8-bit colours and, for a frame taller than
/// [`COMPOSITE_MAX_HEIGHT`], the composite's panel reduced from its float colours.
pub struct Shown {
    /// The displayed colours.
    pub image: RgbImage,
    /// The reduced panel; none when the frame fits the composite as it is.
    reduced: Option<RgbImage>,
}

impl Shown {
    /// A whole frame.
    pub fn of(frame: &Frame) -> Shown {
        let mut panel = ReducedPanel::new(frame.width, frame.height);
        panel.add_band(frame);
        panel.finish(frame.to_rgb8())
    }

    /// The composite's panel: the reduced one, or the image itself.
    pub fn panel(&self) -> &RgbImage {
        self.reduced.as_ref().unwrap_or(&self.image)
    }
}

/// The composite's reduced panel, fed band by band: each k × k block (clipped at the
/// edges) becomes its mean displayed colour, in 8-bit levels.
pub struct ReducedPanel {
    k: u32,
    width: u32,
    height: u32,
    out: Vec<u8>,
    /// The current output row's sums and pixel counts, one per block.
    sums: Vec<(F32x4, u32)>,
    /// Source rows added to the current output row.
    rows_in_block: u32,
}

impl ReducedPanel {
    /// The panel of a `width` × `height` frame.
    pub fn new(width: u32, height: u32) -> ReducedPanel {
        let k = composite_factor(height);
        let blocks = if k == 1 { 0 } else { width.div_ceil(k) as usize };
        ReducedPanel {
            k,
            width,
            height,
            out: Vec::with_capacity(3 * blocks * height.div_ceil(k) as usize),
            sums: vec![(F32x4::splat(0.0), 0); blocks],
            rows_in_block: 0,
        }
    }

    /// Adds the next band of the frame's rows.
    pub fn add_band(&mut self, band: &Frame) {
        if self.k == 1 {
            return;
        }
        let (zero, one) = (F32x4::splat(0.0), F32x4::splat(1.0));
        for source in band.color.chunks(self.width as usize) {
            for ((sum, count), block) in self.sums.iter_mut().zip(source.chunks(self.k as usize)) {
                for &pixel in block {
                    *sum = sum.add(F32x4::new(pixel).max(zero).min(one));
                }
                *count += block.len() as u32;
            }
            self.rows_in_block += 1;
            if self.rows_in_block == self.k {
                self.emit_row();
            }
        }
    }

    fn emit_row(&mut self) {
        for (sum, count) in &mut self.sums {
            let mean = sum.to_array().map(|c| c / *count as f32);
            self.out.extend_from_slice(&[to_level(mean[0]), to_level(mean[1]), to_level(mean[2])]);
            *sum = F32x4::splat(0.0);
            *count = 0;
        }
        self.rows_in_block = 0;
    }

    /// The shown frame, from its displayed colours (`rgb`, as [`Frame::to_rgb8`] gives).
    pub fn finish(mut self, rgb: Vec<u8>) -> Shown {
        let image = RgbImage::from_raw(self.width, self.height, rgb).expect("colours match the frame's size");
        if self.k == 1 {
            return Shown { image, reduced: None };
        }
        if self.rows_in_block > 0 {
            self.emit_row();
        }
        let (w, h) = (self.width.div_ceil(self.k), self.height.div_ceil(self.k));
        let reduced = RgbImage::from_raw(w, h, self.out).expect("one reduced row per block of rows");
        Shown { image, reduced: Some(reduced) }
    }
}

/// A diff and both frames as shown, built from the same bands: each frame's 8-bit colours
/// are computed once, for FLIP and for the pictures.
pub struct ShownDiff {
    diff: BandedDiff,
    /// The reference's panel, the test's.
    panels: [ReducedPanel; 2],
}

impl ShownDiff {
    /// A diff of two `width` × `height` frames (see [`BandedDiff::new`]).
    pub fn new(width: u32, height: u32, options: &DiffOptions, weights: Option<TermWeights>, terms: bool) -> Self {
        ShownDiff {
            diff: BandedDiff::new(width, height, options, weights, terms, true),
            panels: [ReducedPanel::new(width, height), ReducedPanel::new(width, height)],
        }
    }

    /// Adds the next band of rows of both frames.
    pub fn add_band(&mut self, reference: &Frame, test: &Frame) -> Result<(), DiffError> {
        self.diff.add_band(reference, test)?;
        self.panels[0].add_band(reference);
        self.panels[1].add_band(test);
        Ok(())
    }

    /// Both frames' coverage over the bands added so far.
    pub fn coverage(&self) -> Coverage {
        self.diff.coverage()
    }

    /// The diff, the reference as shown and the test as shown.
    pub fn finish(self) -> Result<(Diff, Shown, Shown), DiffError> {
        let (diff, colours) = self.diff.finish()?;
        let colours = colours.expect("a shown diff keeps the colours");
        let [reference, test] = self.panels;
        Ok((diff, reference.finish(colours.reference), test.finish(colours.test)))
    }
}

/// Diffs two whole frames and shows both: one band of a [`ShownDiff`].
pub fn diff_and_show(
    reference: &Frame,
    test: &Frame,
    options: &DiffOptions,
    weights: Option<TermWeights>,
) -> Result<(Diff, Shown, Shown), DiffError> {
    check_sizes(reference, test)?;
    let terms = reference.terms.is_some() && test.terms.is_some();
    let mut shown = ShownDiff::new(reference.width, reference.height, options, weights, terms);
    shown.add_band(reference, test)?;
    shown.finish()
}

//! `thumbnails.bin`: a shard's filmstrip thumbnails, exactly, for `merge` to draw the
//! filmstrips from the same numbers one run would.

use crate::diff::ErrorMap;
use crate::study::case::Thumbnails;

/// The magic first bytes of `thumbnails.bin`.
const THUMBNAILS_MAGIC: &[u8; 8] = b"SSTHUMB1";

/// The largest thumbnail accepted back: filmstrip thumbnails are 128 pixels tall.
const MAX_THUMBNAIL_PIXELS: usize = 1 << 20;

/// `thumbnails` (one per case of the shard's summary, none for a failed case) as bytes:
/// the magic, a count, then per case a presence byte and, when present, Gouraud's and
/// Phong's maps (width, height, the mask as bytes, max-channel and Euclidean errors as
/// little-endian f32). Exact: the merge draws the filmstrips from the same numbers.
pub fn thumbnails_to_bytes(thumbnails: &[Option<Thumbnails>]) -> Vec<u8> {
    let mut out = THUMBNAILS_MAGIC.to_vec();
    out.extend((thumbnails.len() as u32).to_le_bytes());
    for t in thumbnails {
        match t {
            None => out.push(0),
            Some(t) => {
                out.push(1);
                for map in [&t.gouraud, &t.phong] {
                    out.extend(map.width.to_le_bytes());
                    out.extend(map.height.to_le_bytes());
                    out.extend(map.mask.iter().map(|&m| u8::from(m)));
                    out.extend(map.max_channel.iter().flat_map(|v| v.to_le_bytes()));
                    out.extend(map.euclidean.iter().flat_map(|v| v.to_le_bytes()));
                }
            }
        }
    }
    out
}

/// The thumbnails back from [`thumbnails_to_bytes`]; `expected` cases. Every size is
/// checked before it is read, so a damaged file is an error, never a panic.
pub fn thumbnails_from_bytes(bytes: &[u8], expected: usize) -> Result<Vec<Option<Thumbnails>>, String> {
    let mut reader = Reader { bytes, at: 0 };
    if reader.take(8)? != THUMBNAILS_MAGIC {
        return Err("not a shading-study thumbnails file (its first bytes differ)".into());
    }
    let count = reader.u32()? as usize;
    if count != expected {
        return Err(format!("holds {count} cases' thumbnails where shard.json lists {expected}"));
    }
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        match reader.take(1)?[0] {
            0 => out.push(None),
            1 => out.push(Some(Thumbnails { gouraud: reader.map()?, phong: reader.map()? })),
            other => return Err(format!("case {}: presence byte {other} is neither 0 nor 1", out.len())),
        }
    }
    if reader.at != bytes.len() {
        return Err(format!("{} bytes left over after the last case", bytes.len() - reader.at));
    }
    Ok(out)
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("ends early: {n} bytes wanted at byte {}", self.at))?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("four bytes")))
    }

    fn floats(&mut self, n: usize) -> Result<Vec<f32>, String> {
        let bytes = self.take(n * 4)?;
        Ok(bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().expect("four bytes"))).collect())
    }

    fn map(&mut self) -> Result<ErrorMap, String> {
        let (width, height) = (self.u32()?, self.u32()?);
        let pixels = (width as usize).checked_mul(height as usize).filter(|&p| p <= MAX_THUMBNAIL_PIXELS);
        let pixels = pixels.ok_or_else(|| format!("a {width}×{height} thumbnail is larger than any filmstrip's"))?;
        let mask = self.take(pixels)?.iter().map(|&b| b != 0).collect();
        Ok(ErrorMap { width, height, mask, max_channel: self.floats(pixels)?, euclidean: self.floats(pixels)? })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(width: u32, height: u32, seed: f32) -> ErrorMap {
        let n = (width * height) as usize;
        ErrorMap {
            width,
            height,
            mask: (0..n).map(|k| k % 3 != 0).collect(),
            max_channel: (0..n).map(|k| seed * k as f32 / 7.0).collect(),
            euclidean: (0..n).map(|k| (seed + k as f32).sqrt()).collect(),
        }
    }

    #[test]
    fn thumbnails_round_trip_exactly_and_damage_is_an_error() {
        let thumbs = vec![Some(Thumbnails { gouraud: map(3, 2, 0.1), phong: map(3, 2, 0.0) }), None];
        let bytes = thumbnails_to_bytes(&thumbs);
        // magic 8 + count 4 + (1 + 2 × (8 + 6 + 24 + 24)) + 1
        assert_eq!(bytes.len(), 8 + 4 + 1 + 2 * (8 + 6 + 24 + 24) + 1);
        assert_eq!(thumbnails_from_bytes(&bytes, 2).unwrap(), thumbs);
        assert!(thumbnails_from_bytes(&bytes, 3).is_err());
        for cut in [0, 7, 12, 20, bytes.len() - 1] {
            assert!(thumbnails_from_bytes(&bytes[..cut], 2).is_err(), "cut at {cut}");
        }
        let mut huge = bytes.clone();
        huge[13..17].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(thumbnails_from_bytes(&huge, 2).unwrap_err().contains("larger"));
    }
}

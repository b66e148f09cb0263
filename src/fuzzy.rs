//! Reftest-style fuzzy gates, as Mozilla's reftest and WPT annotations write them: the
//! largest per-channel difference of any pixel, in levels of 255, and the number of
//! pixels that differ at all must each lie in an inclusive range (`0-2,0-100`, or WPT's
//! `maxDifference=0-2;totalPixels=0-100`; a single number is that number exactly). A
//! result below a range's lower bound passes, with a note that the annotation can be
//! tightened (reftests flag such annotations).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// An inclusive range of counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Range {
    /// Smallest accepted value.
    pub min: u64,
    /// Largest accepted value.
    pub max: u64,
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        if self.min == self.max {
            write!(f, "{}", self.min)
        } else {
            write!(f, "{}-{}", self.min, self.max)
        }
    }
}

/// A fuzzy annotation: both ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fuzzy {
    /// The largest difference of any channel of any pixel, in levels of 255.
    pub max_difference: Range,
    /// How many pixels differ in any channel.
    pub total_pixels: Range,
}

impl fmt::Display for Fuzzy {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{},{}", self.max_difference, self.total_pixels)
    }
}

fn range(text: &str, name: &str) -> Result<Range, String> {
    let number = |t: &str| {
        t.trim().parse::<u64>().map_err(|_| format!("`{t}` in the {name} range is not a whole number 0 or more"))
    };
    if let Some(rest) = text.trim_start().strip_prefix('-') {
        let bound = rest.split('-').next().unwrap_or(rest);
        return Err(format!("the {name} range `{text}` starts at -{bound}, a negative bound; bounds are whole numbers 0 or more, e.g. 0-2"));
    }
    let (min, max) = match text.split_once('-') {
        Some((lo, hi)) => (number(lo)?, number(hi)?),
        None => {
            let n = number(text)?;
            (n, n)
        }
    };
    if min > max {
        return Err(format!("the {name} range {min}-{max} is empty; write the smaller bound first"));
    }
    Ok(Range { min, max })
}

impl FromStr for Fuzzy {
    type Err = String;

    /// `MAXDIFF,PIXELS` (each `N` or `A-B`), or WPT's `maxDifference=A-B;totalPixels=A-B`.
    fn from_str(text: &str) -> Result<Fuzzy, String> {
        let parts: Vec<&str> = text.split([',', ';']).collect();
        let [first, second] = parts.as_slice() else {
            return Err(format!("`{text}` is not MAXDIFF,PIXELS, e.g. 0-2,0-100 (levels of 255, pixel count)"));
        };
        let named = |part: &str, name: &str| -> Result<String, String> {
            match part.split_once('=') {
                Some((key, value)) if key.trim() == name => Ok(value.to_owned()),
                Some((key, _)) => Err(format!("`{key}` is not `{name}`; write {name}=A-B or A-B")),
                None => Ok(part.to_owned()),
            }
        };
        let max_difference = range(&named(first, "maxDifference")?, "maxDifference")?;
        if max_difference.max > 255 {
            return Err(format!("maxDifference {max_difference} exceeds 255, the largest difference of a channel"));
        }
        let total_pixels = range(&named(second, "totalPixels")?, "totalPixels")?;
        Ok(Fuzzy { max_difference, total_pixels })
    }
}

/// What a fuzzy gate found.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FuzzyResult {
    /// The annotation, as written back (`0-2,0-100`).
    pub annotation: String,
    /// The largest difference of any channel, in levels of 255.
    pub max_difference: u64,
    /// Pixels that differ in any channel.
    pub total_pixels: u64,
    /// Whether neither lies above its range.
    pub passed: bool,
    /// Why it failed, or how the annotation can be tightened; null when it passes tightly.
    pub note: Option<String>,
}

impl Fuzzy {
    /// Judges a measured largest difference and count of differing pixels.
    pub fn judge(&self, max_difference: u64, total_pixels: u64) -> FuzzyResult {
        let (d, p) = (self.max_difference, self.total_pixels);
        let out_above =
            |value: u64, r: Range, name: &str| (value > r.max).then(|| format!("{name} {value} is above {}", r.max));
        let out_below =
            |value: u64, r: Range, name: &str| (value < r.min).then(|| format!("{name} {value} is below {}", r.min));
        let above: Vec<String> =
            [out_above(max_difference, d, "maxDifference"), out_above(total_pixels, p, "totalPixels")]
                .into_iter()
                .flatten()
                .collect();
        let below: Vec<String> =
            [out_below(max_difference, d, "maxDifference"), out_below(total_pixels, p, "totalPixels")]
                .into_iter()
                .flatten()
                .collect();
        let passed = above.is_empty();
        let note = if !passed {
            Some(format!("{}: the images differ more than {self} allows", above.join(" and ")))
        } else if !below.is_empty() {
            let tight = Fuzzy {
                max_difference: Range { min: 0, max: max_difference },
                total_pixels: Range { min: 0, max: total_pixels },
            };
            Some(format!("{}: the annotation {self} can be tightened, e.g. to {tight}", below.join(" and ")))
        } else {
            None
        };
        FuzzyResult { annotation: self.to_string(), max_difference, total_pixels, passed, note }
    }
}

/// The largest difference in levels of 255 and the count of differing pixels of a
/// max-channel error map (0..1 per pixel) over the pixels `compared` marks.
pub fn measure(max_channel: &[f32], compared: &[bool]) -> (u64, u64) {
    let levels =
        max_channel.iter().zip(compared).filter(|(_, &c)| c).map(|(&e, _)| (f64::from(e) * 255.0).round() as u64);
    levels.fold((0, 0), |(largest, count), level| (largest.max(level), count + u64::from(level > 0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annotations_parse_in_both_forms_and_bad_ones_say_why() {
        let f: Fuzzy = "0-2,0-100".parse().unwrap();
        assert_eq!(f.max_difference, Range { min: 0, max: 2 });
        assert_eq!(f.total_pixels, Range { min: 0, max: 100 });
        assert_eq!("maxDifference=0-2;totalPixels=0-100".parse::<Fuzzy>().unwrap(), f);
        assert_eq!("3,40".parse::<Fuzzy>().unwrap().max_difference, Range { min: 3, max: 3 });
        assert!("2-1,0".parse::<Fuzzy>().unwrap_err().contains("smaller bound first"));
        assert!("0-300,0".parse::<Fuzzy>().unwrap_err().contains("exceeds 255"));
        assert!("0-2".parse::<Fuzzy>().unwrap_err().contains("MAXDIFF,PIXELS"));
        assert!("x,0".parse::<Fuzzy>().unwrap_err().contains("not a whole number"));
        assert!("0-2,0-100,3".parse::<Fuzzy>().unwrap_err().contains("MAXDIFF,PIXELS"));
        assert!("maxDiff=0-2;totalPixels=0".parse::<Fuzzy>().unwrap_err().contains("`maxDiff` is not `maxDifference`"));
        assert!("0-2;pixels=0".parse::<Fuzzy>().unwrap_err().contains("`pixels` is not `totalPixels`"));
        assert!("0-2,5-".parse::<Fuzzy>().unwrap_err().contains("`` in the totalPixels range"));
        assert_eq!("2,7".parse::<Fuzzy>().unwrap().total_pixels, Range { min: 7, max: 7 });
    }

    #[test]
    fn a_negative_bound_is_named_as_negative() {
        let e = "-1-2,0-100".parse::<Fuzzy>().unwrap_err();
        assert!(e.contains("maxDifference range `-1-2` starts at -1, a negative bound"), "{e}");
        let e = "0-2,-5".parse::<Fuzzy>().unwrap_err();
        assert!(e.contains("totalPixels range `-5` starts at -5"), "{e}");
        let e = "0--2,0".parse::<Fuzzy>().unwrap_err();
        assert!(e.contains("`-2` in the maxDifference range is not a whole number 0 or more"), "{e}");
    }

    #[test]
    fn verdicts_follow_the_ranges() {
        let f: Fuzzy = "1-2,10-100".parse().unwrap();
        assert!(f.judge(2, 100).passed && f.judge(2, 100).note.is_none());
        let over = f.judge(3, 50);
        assert!(!over.passed && over.note.as_deref().unwrap().contains("maxDifference 3 is above 2"));
        let too_many = f.judge(1, 101);
        assert!(!too_many.passed && too_many.note.as_deref().unwrap().contains("totalPixels 101 is above 100"));
        // Below a lower bound: passes, and says the annotation can be tightened.
        let below = f.judge(1, 4);
        assert!(below.passed);
        assert!(below.note.as_deref().unwrap().contains("can be tightened, e.g. to 0-1,0-4"), "{below:?}");
        // An exact match is below both lower bounds of a strict annotation.
        let strict: Fuzzy = "5-10,200-300".parse().unwrap();
        let exact = strict.judge(0, 0);
        assert!(exact.passed && exact.note.as_deref().unwrap().contains("e.g. to 0,0"), "{exact:?}");
    }

    #[test]
    fn levels_are_counted_over_the_compared_pixels() {
        let errors = [0.0, 1.0 / 255.0, 3.0 / 255.0, 0.5, 2.0 / 255.0];
        let compared = [true, true, true, false, true];
        assert_eq!(measure(&errors, &compared), (3, 3));
    }
}

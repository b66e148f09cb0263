//! Error maps reduced to fewer pixels without losing a miss: each block keeps its largest
//! error.

use rayon::prelude::*;

use super::ErrorMap;

/// An error map reduced by `k`: each block keeps its largest error (so small misses stay
/// visible) and is compared if any of its pixels is.
pub fn max_reduce(map: &ErrorMap, k: u32) -> ErrorMap {
    let (w, h) = (map.width.div_ceil(k), map.height.div_ceil(k));
    let n = (w * h) as usize;
    let mut out =
        ErrorMap { width: w, height: h, mask: vec![false; n], max_channel: vec![0.0; n], euclidean: vec![0.0; n] };
    let (k, source_width) = (k as usize, map.width as usize);
    let rows = out
        .mask
        .par_chunks_mut(w as usize)
        .zip(out.max_channel.par_chunks_mut(w as usize))
        .zip(out.euclidean.par_chunks_mut(w as usize));
    rows.enumerate().for_each(|(y, ((mask, max_channel), euclidean))| {
        // Written before they are read: a fresh zeroed page read first maps the shared zero
        // page, and each write after that copies it and flushes every core's TLB.
        mask.fill(false);
        max_channel.fill(0.0);
        euclidean.fill(0.0);
        let sources = map
            .mask
            .chunks(source_width)
            .zip(map.max_channel.chunks(source_width))
            .zip(map.euclidean.chunks(source_width));
        for ((source_mask, source_max), source_euclidean) in sources.skip(y * k).take(k) {
            let blocks = source_mask.chunks(k).zip(source_max.chunks(k)).zip(source_euclidean.chunks(k));
            let outputs = mask.iter_mut().zip(max_channel.iter_mut()).zip(euclidean.iter_mut());
            for (((block_mask, block_max), block_euclidean), ((mask, max_channel), euclidean)) in blocks.zip(outputs) {
                for ((&on, &m), &e) in block_mask.iter().zip(block_max).zip(block_euclidean) {
                    // Uncompared pixels hold 0, so taking the max over all of them is exact.
                    *mask |= on;
                    *max_channel = max_channel.max(m);
                    *euclidean = euclidean.max(e);
                }
            }
        }
    });
    out
}

/// `map` reduced by the integer factor that makes it at most `side` pixels tall (itself
/// when it already is): a thumbnail's data.
pub fn reduce_to_height(map: &ErrorMap, side: u32) -> ErrorMap {
    let k = map.height.div_ceil(side.max(1)).max(1);
    if k == 1 {
        map.clone()
    } else {
        max_reduce(map, k)
    }
}

//! An allocator for programs that handle whole frames: the system allocator, with large
//! blocks backed by transparent huge pages where the system offers them. A 2048² diff
//! writes some 200 MB of fresh buffers; in 4 KiB pages their faults took a quarter of its
//! time.

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks from this size up are advised; smaller ones gain nothing from huge pages.
const ADVISED_FROM: usize = 4 << 20;

/// The system allocator, asking the kernel to back blocks of 4 MiB and more with huge
/// pages (Linux; elsewhere it is the system allocator alone). Install it in a program with
/// `#[global_allocator] static ALLOCATOR: HugePages = HugePages;`.
pub struct HugePages;

/// Advises the 2 MiB-aligned pages inside a fresh block, before anything touches them.
#[cfg(target_os = "linux")]
fn advise(block: *mut u8, size: usize) {
    const HUGE: usize = 2 << 20;
    if block.is_null() || size < ADVISED_FROM {
        return;
    }
    let (start, end) = ((block as usize).next_multiple_of(HUGE), (block as usize + size) / HUGE * HUGE);
    if end > start {
        // SAFETY: the range lies inside the block; MADV_HUGEPAGE changes only how its pages
        // are backed, never their contents. A failure (no THP support) changes nothing.
        unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_block: *mut u8, _size: usize) {}

// SAFETY: every call is forwarded to the system allocator unchanged; `advise` only hints.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let block = unsafe { System.alloc(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let block = unsafe { System.alloc_zeroed(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn dealloc(&self, block: *mut u8, layout: Layout) {
        unsafe { System.dealloc(block, layout) }
    }

    unsafe fn realloc(&self, block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let block = unsafe { System.realloc(block, layout, new_size) };
        advise(block, new_size);
        block
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_blocks_are_ordinary_memory() {
        let size = 9 << 20; // over ADVISED_FROM, several huge pages, not a multiple of them
        let layout = Layout::from_size_align(size, 16).unwrap();
        // SAFETY: the layout is non-zero; each block is used within its size and freed once.
        unsafe {
            let block = HugePages.alloc_zeroed(layout);
            assert!(!block.is_null());
            let bytes = std::slice::from_raw_parts_mut(block, size);
            assert!(bytes.iter().all(|&b| b == 0), "zeroed");
            for (i, b) in bytes.iter_mut().enumerate() {
                *b = (i % 251) as u8;
            }
            let grown = HugePages.realloc(block, layout, size + (3 << 20));
            assert!(!grown.is_null());
            let kept = std::slice::from_raw_parts(grown, size);
            assert!(kept.iter().enumerate().all(|(i, &b)| b == (i % 251) as u8), "realloc keeps the contents");
            HugePages.dealloc(grown, Layout::from_size_align(size + (3 << 20), 16).unwrap());
            let small = HugePages.alloc(Layout::from_size_align(64, 8).unwrap());
            assert!(!small.is_null());
            HugePages.dealloc(small, Layout::from_size_align(64, 8).unwrap());
        }
    }
}

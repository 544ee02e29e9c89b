//! What the memory tests share: the reef scaled to a number of fishes, an allocator that
//! counts, and the process's resident set.
#![allow(dead_code)] // each test binary uses some of these

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use shoal::scene::{self, Scene};

/// The shipped reef with its populations scaled to `n` fishes in all (largest remainders),
/// the rest of the scene as it is.
pub fn reef(n: u64) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/reef.toml");
    let mut s = scene::load(&path).expect("the reef scene loads");
    let total: u64 = s.population.iter().map(|p| p.count).sum();
    let exact: Vec<f64> = s.population.iter().map(|p| p.count as f64 * n as f64 / total as f64).collect();
    for (p, x) in s.population.iter_mut().zip(&exact) {
        p.count = x.floor() as u64;
    }
    let mut order: Vec<usize> = (0..exact.len()).collect();
    order.sort_by(|&a, &b| (exact[b] - exact[b].floor()).total_cmp(&(exact[a] - exact[a].floor())));
    let short = n - s.population.iter().map(|p| p.count).sum::<u64>();
    for &i in order.iter().take(short as usize) {
        s.population[i].count += 1;
    }
    s
}

/// The system allocator, counting the bytes live, the calls that allocate (`alloc` and
/// `realloc`) and the bytes they ask for. A test binary installs it with
/// `#[global_allocator]`.
pub struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static CALLS: AtomicUsize = AtomicUsize::new(0);
static ASKED: AtomicUsize = AtomicUsize::new(0);

#[allow(unsafe_code)]
// SAFETY: every call is passed on unchanged to the system allocator, whose contract the
// caller already meets; only a counter is updated besides.
unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: std::alloc::Layout) -> *mut u8 {
        LIVE.fetch_add(l.size(), Ordering::Relaxed);
        CALLS.fetch_add(1, Ordering::Relaxed);
        ASKED.fetch_add(l.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { std::alloc::System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: std::alloc::Layout) {
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { std::alloc::System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: std::alloc::Layout, new: usize) -> *mut u8 {
        LIVE.fetch_add(new, Ordering::Relaxed);
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        CALLS.fetch_add(1, Ordering::Relaxed);
        ASKED.fetch_add(new, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { std::alloc::System.realloc(p, l, new) }
    }
}

pub fn live_kb() -> u64 {
    LIVE.load(Ordering::Relaxed) as u64 / 1024
}

/// Resident set and its peak, kB (`VmRSS`, `VmHWM` of `/proc/self/status`).
pub fn memory_kb() -> (u64, u64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// The allocating calls and the bytes they asked for since the process began.
pub fn allocated() -> (usize, usize) {
    (CALLS.load(Ordering::Relaxed), ASKED.load(Ordering::Relaxed))
}

//! A counting global allocator, for the tests that assert a hot path
//! allocates nothing and the benchmarks that measure memory. Each test
//! binary installs it (a binary has one global allocator):
//!
//! ```
//! use ferrovia_alloc_count::{Counting, allocations, counted};
//!
//! #[global_allocator]
//! static GLOBAL: Counting = Counting;
//!
//! # fn main() {
//! let mut buffer = vec![0.0f64; 4];
//! assert_eq!(allocations(|| buffer.iter_mut().for_each(|x| *x += 1.0)), 0);
//! let (n, bytes, v) = counted(|| vec![1u8; 64]);
//! assert_eq!((n, bytes, v.len()), (1, 64, 64));
//! # }
//! ```
//!
//! Allocations and bytes are counted per thread, so the tests running
//! beside one another do not disturb its counts; [`live_bytes`] counts
//! over every thread, for the memory of a single-threaded set-up. A count
//! taken without the allocator installed would read zero and pass any
//! "allocates nothing" test, so [`counted`] and [`allocations`] first
//! check that they see an allocation, and panic if they do not.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicIsize, Ordering};

/// The system allocator, counting. Install it with `#[global_allocator]`.
pub struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<isize> = const { Cell::new(0) };
}

/// Live bytes, all threads: allocated minus freed.
static LIVE: AtomicIsize = AtomicIsize::new(0);

fn allocated(bytes: usize) {
    // `try_with`: the allocator also runs while thread-locals are torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    changed(bytes as isize);
}

fn changed(bytes: isize) {
    let _ = BYTES.try_with(|c| c.set(c.get() + bytes));
    LIVE.fetch_add(bytes, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to the system allocator with its own
// arguments; the counting touches only const-initialized thread-locals and
// an atomic, which allocate nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        allocated(layout.size());
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        allocated(layout.size());
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        changed(-(layout.size() as isize));
        // SAFETY: the caller's contract, passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        allocated(new_size);
        changed(-(layout.size() as isize));
        // SAFETY: the caller's contract, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// (allocations, change of live bytes, result) of `f` on this thread.
///
/// # Panics
/// If [`Counting`] is not the global allocator.
pub fn counted<R>(f: impl FnOnce() -> R) -> (usize, isize, R) {
    assert_installed();
    let (a0, b0) = (ALLOCATIONS.with(Cell::get), BYTES.with(Cell::get));
    let r = f();
    let (a1, b1) = (ALLOCATIONS.with(Cell::get), BYTES.with(Cell::get));
    (a1 - a0, b1 - b0, r)
}

/// Allocations `f` makes on this thread.
///
/// # Panics
/// If [`Counting`] is not the global allocator.
pub fn allocations(f: impl FnOnce()) -> usize {
    counted(f).0
}

/// Live bytes over all threads (allocated minus freed since start-up).
pub fn live_bytes() -> isize {
    LIVE.load(Ordering::Relaxed)
}

fn assert_installed() {
    let before = ALLOCATIONS.with(Cell::get);
    drop(std::hint::black_box(Box::new(0u64)));
    assert!(
        ALLOCATIONS.with(Cell::get) > before,
        "ferrovia_alloc_count: install `Counting` as the #[global_allocator] of this \
         binary, or every count reads zero"
    );
}

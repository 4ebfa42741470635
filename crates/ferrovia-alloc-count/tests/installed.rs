//! With the allocator installed, counts see what a closure allocates and
//! nothing else.

use ferrovia_alloc_count::{Counting, allocations, counted, live_bytes};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn counts_allocations_bytes_and_live_memory() {
    let mut kept = Vec::with_capacity(16);
    assert_eq!(allocations(|| kept.extend([1.0f64; 16])), 0);
    let (n, bytes, v) = counted(|| vec![0u32; 100]);
    assert_eq!((n, bytes), (1, 400));
    let (n, bytes, ()) = counted(|| drop(v));
    assert_eq!((n, bytes), (0, -400));
    // realloc: one allocation, the new size less the old one.
    let (n, bytes, ()) = counted(|| kept.reserve_exact(48));
    assert_eq!((n, bytes), (1, 48 * 8));
    let before = live_bytes();
    let big = vec![0u8; 1 << 20];
    assert!(live_bytes() - before >= 1 << 20);
    drop(big);
}

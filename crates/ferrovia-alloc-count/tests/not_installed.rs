//! Without the allocator installed, a count refuses to read zero.

#[test]
#[should_panic(expected = "install `Counting`")]
fn a_count_without_the_allocator_panics() {
    let _ = ferrovia_alloc_count::allocations(|| drop(vec![1u8; 8]));
}

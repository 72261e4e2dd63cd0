//! The process's allocator policy: buffers a run frees go back to the system.
//!
//! Each contact-list rebuild frees and reallocates buffers of a few bytes a grain (the
//! candidate keys, the merge's origins, the adjacency). glibc's malloc raises its mmap
//! threshold to the largest block freed so far (up to 32 MiB), so after the first rebuild
//! these blocks come from the heap, and the holes they leave stay resident. At 300,000 grains
//! that kept 260 bytes a grain resident for nothing (1,210 against 951 bytes a grain with a
//! fixed threshold, BENCHMARKS.md). A fixed threshold of 1 MiB maps every such buffer and
//! unmaps it when freed.

/// Blocks of at least this many bytes are mapped, and unmapped when freed.
pub const MMAP_THRESHOLD: usize = 1 << 20;

/// Fixes the allocator's mmap threshold at [`MMAP_THRESHOLD`] (glibc only; elsewhere it
/// does nothing). Front ends call it once at start-up, before the large allocations.
pub fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a tunable of glibc's allocator, under the allocator's own
    // lock; any threshold is valid.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD as libc::c_int);
    }
}

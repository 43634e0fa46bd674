//! glibc's allocator told to keep freed memory in the process.
//!
//! The native fluid allocates its work arrays afresh at every substep (one f64 per cell
//! or face: 640 kB each on the 80,000 cells of settling on half-diameter cells). By
//! default glibc serves allocations from 128 kB up by mmap (the threshold then follows
//! the largest block freed) and trims the heap top above 128 kB: the arrays came back as
//! new pages, zeroed by the kernel, faulted in one by one, and with two threads the
//! faults of both wait on the same address-space lock. Settling on half-diameter cells
//! to 0.05 s on two threads: 8.4 and 7.7 s wall with 0.77 and 0.74 s of system time,
//! against 6.8 and 6.4 s and 0.2-0.3 s with the thresholds below (BENCHMARKS.md). The
//! results are the same bits: only where the memory comes from changes.

/// Largest mmap threshold glibc accepts on 64-bit targets (its DEFAULT_MMAP_THRESHOLD_MAX):
/// every fluid array up to 4 million cells comes from the heap.
const MMAP_THRESHOLD: i32 = 32 << 20;

/// Free memory at the top of the heap kept for the next allocations rather than returned
/// to the system: a fluid step's arrays many times over.
const TRIM_THRESHOLD: i32 = 512 << 20;

/// Sets the thresholds (glibc only; elsewhere the allocator is left as it is).
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before any thread starts.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
        libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD);
    }
}

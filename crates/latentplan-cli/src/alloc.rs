//! The process's allocator settings for training.
//!
//! Training allocates and frees the same few megabytes of tensors at every step. With glibc's
//! defaults the freed top of the heap goes back to the kernel (and blocks above the dynamic
//! mmap threshold are mapped and unmapped), so the next step faults every page in again: on the
//! project's 2-core machine a training run spent about half its CPU time in the kernel, at
//! ~110,000 page faults a second. Keeping the memory removes the faults (see
//! trained/EXPERIMENTS.md, "Training speed", for the measured speed-up). The cost: the process keeps its peak heap
//! instead of shrinking, and these settings override any `MALLOC_*_` variables.

/// Keeps freed heap memory in the process instead of handing it back to the kernel at once:
/// trims only above 1 GiB of free top, pads heap growth by 256 MiB (address space; pages count
/// only once touched), and maps only blocks of 32 MiB and more directly (the largest threshold
/// 64-bit glibc accepts; fixing it also stops glibc from moving it). A setting glibc refuses
/// stays at its default. Does nothing on other C libraries. Call it before any other thread
/// starts.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        const MIB: libc::c_int = 1 << 20;
        for (param, value) in [
            (libc::M_TRIM_THRESHOLD, 1024 * MIB),
            (libc::M_TOP_PAD, 256 * MIB),
            (libc::M_MMAP_THRESHOLD, 32 * MIB),
        ] {
            // SAFETY: `mallopt` only sets a tuning parameter of glibc's allocator; it is called
            // before the command starts any other thread. A refusal (return 0) leaves the
            // default, which is only slower.
            #[allow(unsafe_code)]
            let _accepted = unsafe { libc::mallopt(param, value) };
        }
    }
}

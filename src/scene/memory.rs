//! Large arrays that a query reads at random (the BVH's nodes, its f32 triangles and their
//! metadata, the f64 vertices) asked to live on 2 MiB pages where the kernel offers
//! transparent huge pages on request: a million-triangle cast then misses the TLB far less.
//! Only a hint; without it (or off Linux) the arrays are ordinary allocations.

/// An empty vector with room for `n` values, its memory advised for huge pages before
/// anything is written to it (pages are chosen when first touched).
pub fn huge_vec<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    advise(v.as_ptr().cast(), n * std::mem::size_of::<T>());
    v
}

#[cfg(target_os = "linux")]
fn advise(ptr: *const u8, bytes: usize) {
    const HUGE: usize = 2 << 20;
    if bytes < 2 * HUGE {
        return;
    }
    let start = (ptr as usize).next_multiple_of(HUGE);
    let end = (ptr as usize + bytes) & !(HUGE - 1);
    if end > start {
        // SAFETY: the range lies inside an allocation this process owns; MADV_HUGEPAGE only
        // changes how the kernel backs it, never its contents.
        unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_: *const u8, _: usize) {}

/// The allocator of trisect's binary: the system's, with every allocation of at least
/// [`ADVISED`] bytes advised for huge pages (as [`huge_vec`] does) before it is written. A
/// million-triangle load and build write some 400 MB of fresh memory, a page fault per 4 KiB
/// otherwise: on 2 MiB pages loading takes about a third less time, and opening the scene
/// to its first frame about a tenth less. A library user keeps its own allocator (and can
/// call [`huge_vec`]).
pub struct Allocator;

/// The size from which [`Allocator`] advises huge pages.
pub const ADVISED: usize = 4 << 20;

/// `p` (an allocation of `size` bytes, or null), advised for huge pages when large.
fn advised(p: *mut u8, size: usize) -> *mut u8 {
    if !p.is_null() && size >= ADVISED {
        advise(p, size);
    }
    p
}

// SAFETY: every call is passed to `System` unchanged; `advise` only hints how the kernel
// backs memory the allocation owns.
unsafe impl std::alloc::GlobalAlloc for Allocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        // SAFETY: the caller's contract, passed on.
        advised(unsafe { std::alloc::System.alloc(layout) }, layout.size())
    }

    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        // SAFETY: as above.
        advised(unsafe { std::alloc::System.alloc_zeroed(layout) }, layout.size())
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: as above.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as above.
        advised(unsafe { std::alloc::System.realloc(ptr, layout, new_size) }, new_size)
    }
}

/// Has every large allocation (from 1 MiB) mapped on its own, so that freeing it returns
/// its memory to the system at once. glibc otherwise raises that limit as large blocks are
/// freed and serves later ones from per-thread heaps, whose freed tops it keeps: after a
/// million-triangle build, two rayon workers held 15 MiB each that no one used. Call once,
/// before the threads start.
pub fn map_large_allocations() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator parameters; it is called before other threads
    // allocate.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 2 << 20);
    }
}

//! Storage for the arrays a traversal reads at random (BVH nodes, packed triangles), asked
//! to be backed by 2 MiB pages. Over tens of megabytes of nodes and triangles, 4 KiB pages
//! miss the TLB on nearly every node visited; Embree asks for huge pages for the same
//! reason. On Linux this is `madvise(MADV_HUGEPAGE)` (transparent huge pages, honoured in
//! both the `always` and the `madvise` kernel modes) on the whole 2 MiB pages inside the
//! allocation, before the memory is first touched. A hint only: contents, layout and
//! results are the same with or without it, and elsewhere it is a no-op.

/// The size of a huge page.
#[cfg(target_os = "linux")]
const HUGE: usize = 2 << 20;

/// An empty vector with room for `n` elements, its storage advised for huge pages.
pub(crate) fn vec_with_capacity<T>(n: usize) -> Vec<T> {
    let v = Vec::with_capacity(n);
    #[cfg(target_os = "linux")]
    advise(&v);
    v
}

#[cfg(target_os = "linux")]
fn advise<T>(v: &Vec<T>) {
    let bytes = v.capacity() * size_of::<T>();
    let start = v.as_ptr() as usize;
    let (lo, hi) = (start.next_multiple_of(HUGE), (start + bytes) / HUGE * HUGE);
    if bytes >= HUGE && hi > lo {
        // SAFETY: [lo, hi) lies inside the vector's allocation. MADV_HUGEPAGE only changes
        // how the kernel backs those pages, never their contents or their validity; a
        // failure (THP disabled, old kernel) leaves ordinary pages, so the result is ignored.
        unsafe {
            libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(test)]
mod tests {
    /// The vector is usable as any other: the hint changes nothing visible.
    #[test]
    fn advised_vectors_hold_their_contents() {
        let mut v = super::vec_with_capacity::<u64>(1 << 20);
        assert!(v.capacity() >= 1 << 20);
        v.extend(0..1 << 20);
        assert!(v.iter().enumerate().all(|(i, &x)| x == i as u64));
    }
}

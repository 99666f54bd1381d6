//! A fixed-length numeric buffer aligned to a cache line, for the kernel's SIMD loops.
//!
//! A `Vec` starts wherever the allocator puts it (16 bytes for small types), so 64-byte lane
//! loads from it mostly straddle two cache lines; with the grid's arrays and the loop's scratch
//! aligned, the single-precision kernel ran 13 % faster (docs/performance.md).

/// Bytes of a cache line, and of an AVX-512 register.
pub(super) const CACHE_LINE: usize = 64;

/// A fixed-length buffer of numbers whose first element starts a cache line, so that the lanes
/// the loops read from multiples of a register's width never straddle two lines.
pub(super) struct CacheAligned<T: Copy + Default> {
    data: std::ptr::NonNull<T>,
    len: usize,
}

// SAFETY: a `CacheAligned` owns its buffer as a `Vec` would.
unsafe impl<T: Copy + Default + Send> Send for CacheAligned<T> {}
// SAFETY: shared access is read-only, as for a `Vec`.
unsafe impl<T: Copy + Default + Sync> Sync for CacheAligned<T> {}

impl<T: Copy + Default> CacheAligned<T> {
    fn layout(len: usize) -> std::alloc::Layout {
        std::alloc::Layout::array::<T>(len)
            .and_then(|l| l.align_to(CACHE_LINE))
            .expect("buffer size within the address space")
    }

    /// The `len` values `value(0), value(1), ...`, written straight into the aligned buffer.
    pub(super) fn from_fn(len: usize, mut value: impl FnMut(usize) -> T) -> Self {
        let layout = Self::layout(len);
        let data = if layout.size() == 0 {
            std::ptr::NonNull::dangling()
        } else {
            // SAFETY: the layout has a non-zero size.
            let raw = unsafe { std::alloc::alloc(layout) }.cast::<T>();
            let Some(data) = std::ptr::NonNull::new(raw) else {
                std::alloc::handle_alloc_error(layout)
            };
            for k in 0..len {
                // SAFETY: `data` has room for `len` elements; `T: Copy` needs no drop.
                unsafe { data.as_ptr().add(k).write(value(k)) };
            }
            data
        };
        CacheAligned { data, len }
    }

    /// `n` default values.
    pub(super) fn zeros(n: usize) -> Self {
        Self::from_fn(n, |_| T::default())
    }

    /// `values` mapped by `f`.
    pub(super) fn map<U: Copy + Default>(values: &[U], mut f: impl FnMut(U) -> T) -> Self {
        Self::from_fn(values.len(), |k| f(values[k]))
    }
}

impl<T: Copy + Default> Drop for CacheAligned<T> {
    fn drop(&mut self) {
        let layout = Self::layout(self.len);
        if layout.size() != 0 {
            // SAFETY: allocated in `from_fn` with this layout.
            unsafe { std::alloc::dealloc(self.data.as_ptr().cast(), layout) }
        }
    }
}

impl<T: Copy + Default> Default for CacheAligned<T> {
    fn default() -> Self {
        Self::zeros(0)
    }
}

impl<T: Copy + Default> Clone for CacheAligned<T> {
    fn clone(&self) -> Self {
        Self::map(self, |x| x)
    }
}

impl<T: Copy + Default + PartialEq> PartialEq for CacheAligned<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: Copy + Default + std::fmt::Debug> std::fmt::Debug for CacheAligned<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<T: Copy + Default> std::ops::Deref for CacheAligned<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // SAFETY: `data` holds `len` initialized elements (or is dangling with `len` zero).
        unsafe { std::slice::from_raw_parts(self.data.as_ptr(), self.len) }
    }
}

impl<T: Copy + Default> std::ops::DerefMut for CacheAligned<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`, and `&mut self` makes the access unique.
        unsafe { std::slice::from_raw_parts_mut(self.data.as_ptr(), self.len) }
    }
}

/// One SIMD register of numbers (`L` lanes of `T`), aligned to a cache line: growable scratch
/// of these (a `Vec<Lanes<T, L>>`) keeps every register load within one line, which a `Vec<T>`
/// read a register at a time does not (the treecode's leaf moments ran 1.2 times faster aligned
/// on AVX-512, docs/performance.md).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(in crate::vlm) struct Lanes<T, const L: usize>(pub(in crate::vlm) [T; L]);

impl<T: Copy, const L: usize> Lanes<T, L> {
    /// Every lane `value`.
    pub(in crate::vlm) const fn splat(value: T) -> Self {
        Lanes([value; L])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_start_on_cache_lines_hold_their_values_and_clone() {
        let values = CacheAligned::from_fn(5, |k| k as f64);
        let copy = values.clone();
        assert_eq!(&*copy, &[0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(copy.as_ptr() as usize % CACHE_LINE, 0);
        assert_eq!(CacheAligned::map(&values, |x| -x)[4], -4.0);
        let empty = CacheAligned::<f32>::zeros(0);
        assert!(empty.is_empty() && empty.clone().is_empty() && empty == CacheAligned::default());
    }

    #[test]
    fn lanes_in_a_vec_start_on_cache_lines() {
        let lanes: Vec<_> = (0..3).map(|k| Lanes::<f32, 4>::splat(k as f32)).collect();
        assert!(lanes
            .iter()
            .all(|l| (l as *const _ as usize).is_multiple_of(CACHE_LINE)));
        assert_eq!(std::mem::size_of::<Lanes<f64, 8>>(), CACHE_LINE);
    }
}

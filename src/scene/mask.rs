//! A set of world triangles that ray queries skip — the triangles of hidden nodes — as a
//! bitset over global triangle ids, so that hiding never rebuilds the BVH.

use std::ops::Range;

use super::{PrimitiveInstance, Scene};

/// Triangles to skip, one bit per global triangle id.
///
/// Invariant: `bits.len() == len.div_ceil(64)` and no bit at or past `len` is set.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TriangleMask {
    bits: Vec<u64>,
    len: usize,
}

impl TriangleMask {
    /// An empty mask over `len` triangles.
    pub fn new(len: usize) -> TriangleMask {
        TriangleMask { bits: vec![0; len.div_ceil(64)], len }
    }

    /// The triangles of every primitive instance for which `hide` says so.
    pub fn of_instances(scene: &Scene, mut hide: impl FnMut(&PrimitiveInstance) -> bool) -> TriangleMask {
        let mut m = TriangleMask::new(scene.len());
        for p in scene.primitives.iter().filter(|p| hide(p)) {
            m.insert_range(p.first as usize..p.first as usize + p.count as usize);
        }
        m
    }

    /// Adds the triangles `range` (clipped to the mask's length).
    pub fn insert_range(&mut self, range: Range<usize>) {
        let (start, end) = (range.start.min(self.len), range.end.min(self.len));
        if start >= end {
            return;
        }
        let (first, last) = (start / 64, (end - 1) / 64);
        for w in first..=last {
            let lo = if w == first { start % 64 } else { 0 };
            let hi = if w == last { (end - 1) % 64 + 1 } else { 64 };
            let ones = if hi - lo == 64 { u64::MAX } else { ((1u64 << (hi - lo)) - 1) << lo };
            self.bits[w] |= ones;
        }
    }

    /// Triangle `i` is in the mask (ids past the end are not).
    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        self.bits.get(i / 64).is_some_and(|w| (w >> (i % 64)) & 1 == 1)
    }

    /// How many triangles are in the mask.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// No triangle is in the mask.
    pub fn is_empty(&self) -> bool {
        self.bits.iter().all(|w| *w == 0)
    }

    /// The number of triangles the mask is over.
    pub fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_set_exactly_their_bits() {
        for (len, range) in [(200, 3..130), (64, 0..64), (130, 63..65), (10, 5..5), (70, 60..500)] {
            let mut m = TriangleMask::new(len);
            m.insert_range(range.clone());
            for i in 0..len + 70 {
                assert_eq!(m.contains(i), range.contains(&i) && i < len, "len {len} range {range:?} id {i}");
            }
            assert_eq!(m.count(), range.end.min(len).saturating_sub(range.start));
        }
        assert!(TriangleMask::new(5).is_empty());
    }
}

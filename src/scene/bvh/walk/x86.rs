//! The AVX2 walk: [`super::run`] compiled with that feature, so
//! that the node visits inline as vector code.

use std::arch::x86_64::*;

use super::{Entry, GroupLeaves, Node, Slabs, Stack, Walk, key_t};

#[target_feature(enable = "avx2")]
pub(super) fn run<G: GroupLeaves>(nodes: &[Node], walks: &mut [Walk], leaves: &mut G) {
    // SAFETY: this function runs with AVX2.
    super::run_with(
        nodes,
        walks,
        &|n: &Node, s: &Slabs, tmax, st: &mut Stack| unsafe { enter8(n, s, tmax, st) },
        leaves,
    )
}

/// [`super::enter_portable`] in AVX2: the same test ([`test8`]), and the entered
/// children put in the same order by a sorting network of their keys (distinct, so any
/// sort gives the insertion sort's order), those after the nearest stored to the stack in
/// two vector stores.
///
/// Not a `#[target_feature]` function, so that it inlines into [`run`] (which is):
///
/// # Safety
/// Only for code compiled with AVX2, on a CPU that has it.
#[inline(always)]
pub(super) unsafe fn enter8(node: &Node, s: &Slabs, tmax: f32, stack: &mut Stack) -> Option<(u32, f32)> {
    // SAFETY: the caller runs with AVX2 (the intrinsics and `test8`); the loads
    // and stores stay within the arrays named at each.
    unsafe {
        let (mask, keys) = test8(node, s, tmax);
        if mask == 0 {
            return None;
        }
        if mask & (mask - 1) == 0 {
            let lane = mask.trailing_zeros() as usize;
            return Some((node.child[lane], key_t(keys[lane])));
        }
        let n = mask.count_ones() as i32;
        // `keys` and `node.child` are eight u32 each (unaligned loads).
        let (keys, child) =
            (_mm256_loadu_si256(keys.as_ptr().cast()), _mm256_loadu_si256(node.child.as_ptr().cast()));
        // Lanes not entered sort last.
        let entered = _mm256_cmpgt_epi32(
            _mm256_and_si256(_mm256_set1_epi32(mask as i32), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)),
            _mm256_setzero_si256(),
        );
        let v = _mm256_or_si256(keys, _mm256_andnot_si256(entered, _mm256_set1_epi32(-1)));
        let sorted = sort8(v);
        let lanes = _mm256_and_si256(sorted, _mm256_set1_epi32(7));
        let kids = _mm256_permutevar8x32_epi32(child, lanes);
        let nearest = (_mm256_cvtsi256_si32(kids) as u32, key_t(_mm256_cvtsi256_si32(sorted) as u32));
        // The n − 1 after the nearest, farthest first: lane i holds sorted[n − 1 − i].
        let back = _mm256_and_si256(
            _mm256_sub_epi32(_mm256_set1_epi32(n - 1), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
            _mm256_set1_epi32(7),
        );
        let (k, c) = (_mm256_permutevar8x32_epi32(sorted, back), _mm256_permutevar8x32_epi32(kids, back));
        let (lo, hi) = (_mm256_unpacklo_epi32(k, c), _mm256_unpackhi_epi32(k, c));
        let first = _mm256_permute2x128_si256::<0x20>(lo, hi);
        let second = _mm256_permute2x128_si256::<0x31>(lo, hi);
        match stack.room(8) {
            Some(top) => {
                // `room` gave eight writable entries (64 bytes) at `top`; the first n − 1
                // of them are written and taken onto the stack.
                _mm256_storeu_si256(top.cast(), first);
                _mm256_storeu_si256(top.add(4).cast(), second);
                stack.grow(n as usize - 1);
            }
            None => {
                let mut out = [Entry { key: 0, child: 0 }; 8];
                // `out` is eight entries (64 bytes).
                _mm256_storeu_si256(out.as_mut_ptr().cast(), first);
                _mm256_storeu_si256(out.as_mut_ptr().add(4).cast(), second);
                out[..n as usize - 1].iter().for_each(|&e| stack.push(e));
            }
        }
        Some(nearest)
    }
}

/// Eight unsigned keys in ascending order: a bitonic network of six compare-exchange
/// stages.
///
/// # Safety
/// As [`enter8`].
#[inline(always)]
unsafe fn sort8(v: __m256i) -> __m256i {
    // SAFETY: the caller runs with AVX2.
    unsafe {
        let stage = |v: __m256i, p: __m256i, upper: i32| {
            let (lo, hi) = (_mm256_min_epu32(v, p), _mm256_max_epu32(v, p));
            // `upper` has a bit per lane that keeps the larger of the pair.
            let m = _mm256_cmpgt_epi32(
                _mm256_and_si256(_mm256_set1_epi32(upper), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)),
                _mm256_setzero_si256(),
            );
            _mm256_blendv_epi8(lo, hi, m)
        };
        let v = stage(v, _mm256_shuffle_epi32::<0b10_11_00_01>(v), 0b1010_1010);
        let v = stage(v, _mm256_shuffle_epi32::<0b00_01_10_11>(v), 0b1100_1100);
        let v = stage(v, _mm256_shuffle_epi32::<0b10_11_00_01>(v), 0b1010_1010);
        let v =
            stage(v, _mm256_permutevar8x32_epi32(v, _mm256_setr_epi32(7, 6, 5, 4, 3, 2, 1, 0)), 0b1111_0000);
        let v = stage(v, _mm256_shuffle_epi32::<0b01_00_11_10>(v), 0b1100_1100);
        stage(v, _mm256_shuffle_epi32::<0b10_11_00_01>(v), 0b1010_1010)
    }
}

/// [`super::test_portable`], eight lanes at once: the same differences, products, maxima and
/// minima in the same order, so the same mask and keys (no NaN arises: finite origin,
/// finite nonzero inverse, and an unused lane's infinite planes give ±∞, never ∞ − ∞;
/// where both operands of a maximum are zeros the sign may differ, which the key clears).
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn test8(node: &Node, s: &Slabs, tmax: f32) -> (u32, [u32; 8]) {
    // SAFETY: rows are below 6 (`Slabs::of`); each is eight f32 (32 bytes, aligned to 32
    // within the node).
    let row = |k: usize| unsafe { _mm256_load_ps(node.planes.get_unchecked(k).as_ptr()) };
    let t = |k: usize, a: usize| {
        _mm256_mul_ps(_mm256_sub_ps(row(k), _mm256_set1_ps(s.origin[a])), _mm256_set1_ps(s.inv[a]))
    };
    let near = _mm256_max_ps(
        _mm256_max_ps(t(s.near[0], 0), t(s.near[1], 1)),
        _mm256_max_ps(t(s.near[2], 2), _mm256_set1_ps(s.tmin)),
    );
    let far = _mm256_min_ps(
        _mm256_min_ps(t(s.far[0], 0), t(s.far[1], 1)),
        _mm256_min_ps(t(s.far[2], 2), _mm256_set1_ps(tmax)),
    );
    let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
    let keys = _mm256_or_si256(
        _mm256_and_si256(_mm256_castps_si256(near), _mm256_set1_epi32(0x7FFF_FFF8)),
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
    );
    let mut out = [0u32; 8];
    // SAFETY: `out` is eight writable u32; the store is unaligned.
    unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), keys) };
    (mask, out)
}

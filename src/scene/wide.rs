//! Closest-hit traversal of obvhs' CWBVH with all eight children of a node tested at once,
//! and the memory of the next steps requested ahead.
//!
//! obvhs tests a node's children four at a time with SSE2, converting each quantized plane
//! from `u8` to `f32` one scalar at a time. On a CPU with AVX2 (detected at run time, so the
//! default build still runs on any x86-64) this module does the same arithmetic eight lanes
//! wide: every child's slab interval is computed with the same operations in the same order
//! (multiply, then add; no fused multiply-add), so the set of children visited — and with it
//! every hit — is bit-for-bit obvhs' own. Everything else (the traversal order, the stack,
//! the leaf loop) is obvhs' `traverse!` macro.

use glam::UVec2;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::ray::{Ray as ObRay, RayHit};

/// Whether this CPU takes the wide path.
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// obvhs' closest-hit traversal (`CwBvh::ray_traverse`, the same walk through its
/// `traverse!` macro), with the wide node test when `wide` (which the caller has checked
/// with [`available`]), and with the memory a step will need requested ahead: the children
/// a node test finds entered, and — through `prefetch(first, last)` — the caller's data for
/// the primitive slots of the leaves it finds entered. `leaf` returns a candidate's
/// traversal parameter, or ∞; the smallest so far bounds the rest of the walk.
#[inline(always)]
pub fn closest<F, P>(cw: &CwBvh, ray: ObRay, hit: &mut RayHit, wide: bool, prefetch: P, leaf: F) -> bool
where
    F: FnMut(&ObRay, usize) -> f32,
    P: Fn(usize, usize),
{
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: `wide` is only set where `available()` found AVX2.
        return unsafe { x86::closest(cw, ray, hit, prefetch, leaf) };
    }
    let _ = wide;
    walk(cw, ray, hit, |n, r, o| n.intersect_ray(r, o), prefetch, leaf)
}

#[inline(always)]
fn walk<N, F, P>(cw: &CwBvh, ray: ObRay, hit: &mut RayHit, node_test: N, prefetch: P, mut leaf: F) -> bool
where
    N: Fn(&CwBvhNode, &ObRay, u32) -> u32,
    F: FnMut(&ObRay, usize) -> f32,
    P: Fn(usize, usize),
{
    let mut traverse_ray = ray;
    let mut state = cw.new_traversal(ray.direction);
    let mut node;
    obvhs::traverse!(
        cw,
        node,
        state,
        {
            let mask = node_test(node, &traverse_ray, state.oct_inv4);
            prefetch_children(cw, node, mask, state.oct_inv4);
            let leaves = mask & 0x00ff_ffff;
            if leaves != 0 {
                let base = node.primitive_base_idx as usize;
                prefetch(
                    base + leaves.trailing_zeros() as usize,
                    base + 31 - leaves.leading_zeros() as usize,
                );
            }
            mask
        },
        {
            let t = leaf(&traverse_ray, state.primitive_id as usize);
            if t < traverse_ray.tmax {
                hit.primitive_id = state.primitive_id;
                hit.t = t;
                traverse_ray.tmax = t;
            }
        }
    );
    hit.t < ray.tmax
}

/// Requests the inner children a node test found entered (bits 24..32 of `mask`, decoded
/// as the `traverse!` macro decodes them).
#[inline(always)]
fn prefetch_children(cw: &CwBvh, node: &CwBvhNode, mask: u32, oct_inv4: u32) {
    let mut inner = mask >> 24;
    while inner != 0 {
        let bit = inner.trailing_zeros();
        inner &= inner - 1;
        let slot = bit ^ (oct_inv4 & 0xff);
        let relative = (node.imask as u32 & !(u32::MAX << slot)).count_ones();
        prefetch_bytes(cw.nodes.as_ptr().wrapping_add((node.child_base_idx + relative) as usize), 1);
    }
}

/// Asks for the cache lines of `count` values of `T` from `at` (a hint: never faults, even
/// for an address past the end).
#[inline(always)]
pub fn prefetch_bytes<T>(at: *const T, count: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let start = at as usize & !63;
        let end = at.wrapping_add(count) as usize;
        let mut line = start;
        while line < end {
            // SAFETY: prefetching is a hint and does not access memory architecturally.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(line as *const i8) };
            line += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (at, count);
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    use glam::Vec3A;
    use obvhs::cwbvh::CwBvh;
    use obvhs::cwbvh::node::CwBvhNode;
    use obvhs::ray::{Ray as ObRay, RayHit};

    /// obvhs' near limit for node intervals (`cwbvh::node::EPSILON`, crate-private there).
    const EPSILON: f32 = 0.0001;

    #[target_feature(enable = "avx2")]
    pub(super) fn closest<F, P>(cw: &CwBvh, ray: ObRay, hit: &mut RayHit, prefetch: P, leaf: F) -> bool
    where
        F: FnMut(&ObRay, usize) -> f32,
        P: Fn(usize, usize),
    {
        super::walk(cw, ray, hit, |n, r, o| intersect8(n, r, o), prefetch, leaf)
    }

    /// Eight quantized planes as f32 lanes (exact: every u8 is an f32).
    #[target_feature(enable = "avx2")]
    fn planes(q: &[u8; 8]) -> __m256 {
        // SAFETY: `q` is 8 readable bytes; the load is unaligned.
        let bytes = unsafe { _mm_loadl_epi64(q.as_ptr().cast()) };
        _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(bytes))
    }

    /// The children of `node` that `ray` enters: obvhs' `CwBvhNode::intersect_ray_simd`,
    /// eight lanes at a time, returning the same hit mask.
    #[target_feature(enable = "avx2")]
    fn intersect8(node: &CwBvhNode, ray: &ObRay, oct_inv4: u32) -> u32 {
        let dir_inv = node.compute_extent() * ray.inv_direction;
        let orig = (Vec3A::from(node.p) - ray.origin) * ray.inv_direction;
        let axis = |lo: &[u8; 8], hi: &[u8; 8], d: f32, o: f32, negative: bool| {
            let (near, far) = if negative { (planes(hi), planes(lo)) } else { (planes(lo), planes(hi)) };
            let (d, o) = (_mm256_set1_ps(d), _mm256_set1_ps(o));
            (_mm256_add_ps(_mm256_mul_ps(near, d), o), _mm256_add_ps(_mm256_mul_ps(far, d), o))
        };
        let (x0, x1) = axis(&node.child_min_x, &node.child_max_x, dir_inv.x, orig.x, ray.direction.x < 0.0);
        let (y0, y1) = axis(&node.child_min_y, &node.child_max_y, dir_inv.y, orig.y, ray.direction.y < 0.0);
        let (z0, z1) = axis(&node.child_min_z, &node.child_max_z, dir_inv.z, orig.z, ray.direction.z < 0.0);
        let tmin = _mm256_max_ps(x0, _mm256_max_ps(y0, z0));
        let tmax = _mm256_min_ps(x1, _mm256_min_ps(y1, z1));
        let tmin = _mm256_max_ps(tmin, _mm256_set1_ps(EPSILON));
        let tmax = _mm256_min_ps(tmax, _mm256_set1_ps(ray.tmax));
        let entered = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OS>(tmin, tmax));

        // Per child: its bits shifted to its slot (obvhs' `child_bits << bit_index`), kept for
        // the children entered, OR-ed together.
        let (child_bits, bit_index) = node.get_child_and_index_bits(oct_inv4);
        let lanes = |x: u64| _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(x as i64));
        let bits = _mm256_and_si256(_mm256_sllv_epi32(lanes(child_bits), lanes(bit_index)), entered);
        let x = _mm_or_si128(_mm256_castsi256_si128(bits), _mm256_extracti128_si256::<1>(bits));
        let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b01_00_11_10>(x));
        let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b10_11_00_01>(x));
        _mm_cvtsi128_si32(x) as u32
    }
}

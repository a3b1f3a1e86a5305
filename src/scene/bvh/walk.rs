//! The closest-hit walk of the eight-wide tree, front to back, several rays interleaved.
//!
//! A node test computes the eight children's slab intervals at once (`(plane − o) · 1/d`),
//! with the near and far plane of each axis chosen once per ray by the direction's octant:
//! eight lanes of AVX2 where the CPU has it (detected at run time, so the default build still
//! runs on any x86-64), or a portable loop that performs the same operations in the same order
//! (subtract, then multiply), so both visit the same children in the same order and give
//! bit-for-bit the same hits. (A fused multiply-add would save an operation per plane, but
//! the portable twin would then need `f32::mul_add`, a call into the C library that is slow
//! where the CPU has no FMA, the very CPUs that take the portable path.)
//!
//! The entered children are ordered by their entry distance, kept as a key whose low three
//! bits are the lane (so an integer sort orders them, and ties go to the lower lane); the
//! nearest is visited next and the others wait on a stack of 8-byte entries, dropped when a
//! hit found since lies in front of them.
//!
//! Several walks run interleaved on one thread ([`run`]), a step of each in turn, so that
//! what a walk will read next (requested when it is chosen) arrives from memory while the
//! others work; a block takes two steps (the conservative filter of its four triangles, then
//! the verdicts of those it kept, whose f64 vertices the filter requested).

use std::mem::MaybeUninit;

use glam::Vec3A;

use super::wide::{LEAF, Node};

/// A ray as the walk sees it: `origin + s·direction` for `tmin ≤ s ≤ tmax`.
#[derive(Debug, Clone, Copy)]
pub struct WalkRay {
    pub origin: Vec3A,
    pub direction: Vec3A,
    pub tmin: f32,
    pub tmax: f32,
    /// Per axis 1/direction, with a zero (of either sign) or subnormal component as ±1e30 of
    /// its sign: finite, so that no slab product is 0·∞.
    inv: Vec3A,
}

impl WalkRay {
    /// `tmin` must be ≥ 0 (a −0 is taken as +0).
    pub fn new(origin: Vec3A, direction: Vec3A, tmin: f32, tmax: f32) -> WalkRay {
        debug_assert!(tmin >= 0.0, "the walk starts at or after its origin");
        let inv = |d: f32| {
            let i = 1.0 / d;
            if i.is_finite() && i.abs() <= 1e30 { i } else { 1e30f32.copysign(d) }
        };
        let inv = Vec3A::new(inv(direction.x), inv(direction.y), inv(direction.z));
        WalkRay { origin, direction, tmin: tmin + 0.0, tmax, inv }
    }
}

/// What every node test of one ray shares: per axis the rows of its near and far planes, the
/// inverse direction and the origin.
#[derive(Debug, Clone, Copy)]
pub struct Slabs {
    near: [usize; 3],
    far: [usize; 3],
    inv: [f32; 3],
    origin: [f32; 3],
    tmin: f32,
}

impl Slabs {
    pub fn of(r: &WalkRay) -> Slabs {
        let inv = r.inv.to_array();
        let o = r.origin.to_array();
        let near = std::array::from_fn(|a| if inv[a] < 0.0 { 3 + a } else { a });
        let far = std::array::from_fn(|a| if inv[a] < 0.0 { a } else { 3 + a });
        Slabs { near, far, inv, origin: o, tmin: r.tmin }
    }
}

/// Whether this CPU takes the AVX2 node test.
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

/// A child waiting to be visited: its entry distance (as a key, see [`key`]) and what it is.
#[derive(Debug, Clone, Copy)]
#[repr(C)]
struct Entry {
    key: u32,
    child: u32,
}

/// The key of a child entered at `t` (≥ 0) in `lane`: `t`'s bits with the sign cleared and
/// the low three replaced by the lane. Keys order as the distances do (ties by lane), and
/// [`key_t`] never exceeds `t`.
#[inline(always)]
fn key(t: f32, lane: u32) -> u32 {
    (t.to_bits() & 0x7FFF_FFF8) | lane
}

#[inline(always)]
fn key_t(key: u32) -> f32 {
    f32::from_bits(key & !7)
}

/// The walk's stack: a fixed array for every ordinary tree, spilling to the heap for a
/// degenerate deep one. The array is left uninitialised (a walk is set up per ray).
struct Stack {
    inline: [MaybeUninit<Entry>; 128],
    len: usize,
    spill: Vec<Entry>,
}

impl Stack {
    #[inline(always)]
    fn new() -> Stack {
        Stack { inline: [MaybeUninit::uninit(); 128], len: 0, spill: Vec::new() }
    }

    #[inline(always)]
    fn push(&mut self, e: Entry) {
        if self.len < self.inline.len() {
            self.inline[self.len].write(e);
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }

    /// Where `n` entries can be written above the top, when they fit in the array and
    /// nothing has spilled.
    #[inline(always)]
    fn room(&mut self, n: usize) -> Option<*mut Entry> {
        (self.spill.is_empty() && self.len + n <= self.inline.len())
            .then(|| self.inline[self.len..].as_mut_ptr().cast::<Entry>())
    }

    /// Takes `n` entries written above the top (at [`Stack::room`]) onto the stack.
    ///
    /// # Safety
    /// The `n` entries above the top were written, and `room(n)` said they fit.
    #[inline(always)]
    unsafe fn grow(&mut self, n: usize) {
        self.len += n;
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<Entry> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: entries below `len` were written by `push`.
        Some(unsafe { self.inline[self.len].assume_init() })
    }
}

/// What a walk visits after its stack is empty.
const DONE: u32 = u32::MAX;

/// One ray's closest-hit walk, which [`run`] advances a step at a time: front to back, the
/// nearest entered child next and the others on the stack with their entry distance.
pub struct Walk {
    slabs: Slabs,
    tmax: f32,
    /// What the next step visits (a node, [`LEAF`] with a block, or [`DONE`]) and where the
    /// ray enters it.
    at: u32,
    at_t: f32,
    /// The block whose `pending` lanes the filter kept, to be decided on the next step.
    block: u32,
    pending: u32,
    stack: Stack,
}

impl Walk {
    /// Sets the walk up for `r` (its stack emptied, its storage kept).
    #[inline(always)]
    pub fn reset(&mut self, r: &WalkRay) {
        self.slabs = Slabs::of(r);
        self.tmax = r.tmax;
        (self.at, self.at_t) = (0, r.tmin);
        self.pending = 0;
        self.stack.len = 0;
        self.stack.spill.clear();
    }

    #[inline(always)]
    pub fn new(r: &WalkRay) -> Walk {
        Walk {
            slabs: Slabs::of(r),
            tmax: r.tmax,
            at: 0,
            at_t: r.tmin,
            block: 0,
            pending: 0,
            stack: Stack::new(),
        }
    }

    /// The nearest waiting child not culled by a hit found since, or [`DONE`].
    #[inline(always)]
    fn next(&mut self) -> (u32, f32) {
        while let Some(e) = self.stack.pop() {
            let t = key_t(e.key);
            if t <= self.tmax {
                return (e.child, t);
            }
        }
        (DONE, 0.0)
    }

    /// One step: the verdicts of the lanes the last step's filter kept, or one node test, or
    /// one block's filter. `false` when the walk is over.
    #[inline(always)]
    fn step<T, W>(&mut self, nodes: &[Node], enter: &T, work: &mut W) -> bool
    where
        T: Fn(&Node, &Slabs, f32, &mut Stack) -> Option<(u32, f32)>,
        W: Leaves,
    {
        if self.pending != 0 {
            let mut m = std::mem::take(&mut self.pending);
            while m != 0 {
                let lane = m.trailing_zeros();
                m &= m - 1;
                self.tmax = self.tmax.min(work.hit(4 * self.block + lane, self.tmax));
            }
            return true;
        }
        loop {
            let at = self.at;
            if at == DONE {
                return false;
            }
            if self.at_t > self.tmax {
                (self.at, self.at_t) = self.next();
                continue;
            }
            if at & LEAF != 0 {
                let block = at & !LEAF;
                let (mask, more) = work.filter(block);
                (self.block, self.pending) = (block, mask);
                (self.at, self.at_t) = if more { (at + 1, self.at_t) } else { self.next() };
                self.request(nodes, work);
                return true;
            }
            (self.at, self.at_t) = match enter(&nodes[at as usize], &self.slabs, self.tmax, &mut self.stack) {
                Some(next) => next,
                None => self.next(),
            };
            self.request(nodes, work);
            return true;
        }
    }

    /// Requests what the next step reads: a node's cache lines, or a block's.
    #[inline(always)]
    fn request<W: Leaves>(&self, nodes: &[Node], work: &W) {
        if self.at == DONE {
        } else if self.at & LEAF != 0 {
            work.prefetch(self.at & !LEAF);
        } else {
            prefetch_node(nodes.as_ptr().wrapping_add(self.at as usize));
        }
    }
}

/// What a walk does at its leaves.
pub trait Leaves {
    /// Asks for the cache lines of `block` (a hint), which a later step filters.
    fn prefetch(&self, block: u32);
    /// The lanes of `block` that may be hit (the f64 data the verdict reads requested), and
    /// whether the next block belongs to the same leaf.
    fn filter(&mut self, block: u32) -> (u32, bool);
    /// The verdict of the triangle in `slot` (block `slot / 4`, lane `slot % 4`), given the
    /// walk's far limit: the new far limit (a hit's parameter, perhaps with a margin), or ∞.
    fn hit(&mut self, slot: u32, tmax: f32) -> f32;
}

/// The leaves of walk `k` of a group (see [`run`]).
pub trait GroupLeaves {
    fn prefetch(&self, block: u32);
    fn filter(&mut self, k: usize, block: u32) -> (u32, bool);
    fn hit(&mut self, k: usize, slot: u32, tmax: f32) -> f32;
}

/// One walk's view of a group's leaves.
struct Nth<'a, G> {
    group: &'a mut G,
    k: usize,
}

impl<G: GroupLeaves> Leaves for Nth<'_, G> {
    #[inline(always)]
    fn prefetch(&self, block: u32) {
        self.group.prefetch(block)
    }

    #[inline(always)]
    fn filter(&mut self, block: u32) -> (u32, bool) {
        self.group.filter(self.k, block)
    }

    #[inline(always)]
    fn hit(&mut self, slot: u32, tmax: f32) -> f32 {
        self.group.hit(self.k, slot, tmax)
    }
}

/// Runs `walks` (at most 64) to their ends, a step of each in turn, so that each walk's next
/// node (or block, or the f64 vertices of a candidate) arrives from memory while the others
/// work. With `avx2` (which the caller has checked with [`available`]) nodes are tested
/// eight lanes at a time.
#[inline(always)]
pub fn run<G: GroupLeaves>(nodes: &[Node], walks: &mut [Walk], avx2: bool, leaves: &mut G) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is only set where `available()` found AVX2.
        return unsafe { x86::run(nodes, walks, leaves) };
    }
    let _ = avx2;
    run_with(nodes, walks, &enter_portable, leaves)
}

/// Walks one ray (a group of one, see [`run`]). Returns the final far limit.
#[inline(always)]
pub fn walk<W: Leaves>(nodes: &[Node], r: &WalkRay, avx2: bool, leaves: &mut W) -> f32 {
    /// The leaves of a group of one.
    struct One<'a, W>(&'a mut W);
    impl<W: Leaves> GroupLeaves for One<'_, W> {
        #[inline(always)]
        fn prefetch(&self, block: u32) {
            self.0.prefetch(block)
        }
        #[inline(always)]
        fn filter(&mut self, _: usize, block: u32) -> (u32, bool) {
            self.0.filter(block)
        }
        #[inline(always)]
        fn hit(&mut self, _: usize, slot: u32, tmax: f32) -> f32 {
            self.0.hit(slot, tmax)
        }
    }
    let mut walks = [Walk::new(r)];
    run(nodes, &mut walks, avx2, &mut One(leaves));
    walks[0].tmax
}

/// Orders the entered children (`mask`, two or more) nearest first, an insertion sort of
/// their keys, pushes all but the nearest farthest first, and returns the nearest's key.
#[inline(always)]
fn sort_push(stack: &mut Stack, node: &Node, mask: u32, keys: &[u32; 8]) -> u32 {
    let mut sorted = [0u32; 8];
    let mut n = 0;
    let mut m = mask;
    while m != 0 {
        let k = keys[m.trailing_zeros() as usize];
        m &= m - 1;
        let mut i = n;
        while i > 0 && sorted[i - 1] > k {
            sorted[i] = sorted[i - 1];
            i -= 1;
        }
        sorted[i] = k;
        n += 1;
    }
    for &k in sorted[1..n].iter().rev() {
        stack.push(Entry { key: k, child: node.child[(k & 7) as usize] });
    }
    sorted[0]
}

#[inline(always)]
fn run_with<T, G>(nodes: &[Node], walks: &mut [Walk], enter: &T, leaves: &mut G)
where
    T: Fn(&Node, &Slabs, f32, &mut Stack) -> Option<(u32, f32)>,
    G: GroupLeaves,
{
    if nodes.is_empty() {
        return;
    }
    assert!(walks.len() <= 64, "at most 64 walks run together");
    // A bit per walk still going.
    let mut live = if walks.len() == 64 { u64::MAX } else { (1u64 << walks.len()) - 1 };
    while live != 0 {
        let mut todo = live;
        while todo != 0 {
            let k = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            if !walks[k].step(nodes, enter, &mut Nth { group: leaves, k }) {
                live &= !(1 << k);
            }
        }
    }
}

/// Asks for the four cache lines of the node at `at` (a hint, as [`prefetch_bytes`]).
#[inline(always)]
fn prefetch_node(at: *const Node) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        const _: () = assert!(std::mem::size_of::<Node>() == 256 && std::mem::align_of::<Node>() == 64);
        let p = at.cast::<i8>();
        for line in 0..4 {
            // SAFETY: prefetching is a hint and does not access memory architecturally.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = at;
}

/// Asks for the cache lines of `count` values of `T` from `at` (a hint: never faults, even
/// for an address past the end). With a constant `count` it unrolls into a prefetch every
/// 64 bytes and one of the last byte.
#[inline(always)]
pub fn prefetch_bytes<T>(at: *const T, count: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let bytes = std::mem::size_of::<T>() * count;
        let p = at.cast::<i8>();
        let mut off = 0;
        while off < bytes {
            // SAFETY: prefetching is a hint and does not access memory architecturally.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(off)) };
            off += 64;
        }
        if bytes > 0 {
            // SAFETY: as above.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(bytes - 1)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (at, count);
}

/// A node's visit: the children the ray enters within `[tmin, tmax]`, nearest first, the
/// nearest returned (its child and entry distance) and the others pushed farthest first.
#[inline(always)]
fn enter_portable(node: &Node, s: &Slabs, tmax: f32, stack: &mut Stack) -> Option<(u32, f32)> {
    let (mask, keys) = test_portable(node, s, tmax);
    match mask.count_ones() {
        0 => None,
        1 => {
            let lane = mask.trailing_zeros() as usize;
            Some((node.child[lane], key_t(keys[lane])))
        }
        _ => {
            let nearest = sort_push(stack, node, mask, &keys);
            Some((node.child[(nearest & 7) as usize], key_t(nearest)))
        }
    }
}

/// The eight children's slab test, one lane at a time (the reference for the AVX2 test):
/// the mask of children the ray enters within `[tmin, tmax]`, and their keys.
#[inline(always)]
pub fn test_portable(node: &Node, s: &Slabs, tmax: f32) -> (u32, [u32; 8]) {
    let mut mask = 0;
    let mut keys = [0u32; 8];
    for lane in 0..8 {
        let t = |row: usize, a: usize| (node.planes[row][lane] - s.origin[a]) * s.inv[a];
        let near = t(s.near[0], 0).max(t(s.near[1], 1)).max(t(s.near[2], 2).max(s.tmin));
        let far = t(s.far[0], 0).min(t(s.far[1], 1)).min(t(s.far[2], 2).min(tmax));
        mask |= ((near <= far) as u32) << lane;
        keys[lane] = key(near, lane as u32);
    }
    (mask, keys)
}

#[cfg(target_arch = "x86_64")]
pub(super) mod x86;

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 visit of a node (test, sorting network, vector stores) leaves what the
    /// portable one leaves: the same nearest child and distance, the same stack, on seeded
    /// nodes (lanes unused, overlapping, nested) and rays, with the stack nearly full too.
    #[test]
    fn the_avx2_visit_orders_children_as_the_portable_one() {
        if !available() {
            eprintln!("this CPU has no AVX2: only the portable visit runs here");
            return;
        }
        let mut rng = crate::rng::SplitMix64::new(77);
        let mut next = move || rng.range(-1.0, 1.0) as f32;
        for case in 0..20_000 {
            let mut node = Node { planes: [[0.0; 8]; 6], child: [0; 8], count: [0; 8] };
            for lane in 0..8 {
                let c = [next(), next(), next()];
                let h = [next().abs() * 0.6, next().abs() * 0.6, next().abs() * 0.6];
                let unused = next() > 0.7;
                for a in 0..3 {
                    node.planes[a][lane] = if unused { f32::INFINITY } else { c[a] - h[a] };
                    node.planes[3 + a][lane] = if unused { f32::NEG_INFINITY } else { c[a] + h[a] };
                }
                node.child[lane] = (case * 8 + lane) as u32 | if next() > 0.0 { LEAF } else { 0 };
            }
            let o = Vec3A::new(next(), next(), next()) * 1.5;
            let d = Vec3A::new(next(), next(), if case % 5 == 0 { 0.0 } else { next() });
            let r = WalkRay::new(
                o,
                d.normalize_or(Vec3A::X),
                0.0,
                if case % 3 == 0 { 0.5 } else { f32::INFINITY },
            );
            let s = Slabs::of(&r);
            let fill = if case % 2 == 0 { 0 } else { 122 };
            let (mut a, mut b) = (Stack::new(), Stack::new());
            for k in 0..fill {
                a.push(Entry { key: k, child: k });
                b.push(Entry { key: k, child: k });
            }
            let near = enter_portable(&node, &s, r.tmax, &mut a);
            // SAFETY: AVX2 was found.
            let near8 = unsafe { x86::enter8(&node, &s, r.tmax, &mut b) };
            assert_eq!(near, near8, "case {case}");
            let drain = |st: &mut Stack| {
                std::iter::from_fn(|| st.pop().map(|e| (e.key, e.child))).collect::<Vec<_>>()
            };
            assert_eq!(drain(&mut a), drain(&mut b), "case {case}");
        }
    }
}

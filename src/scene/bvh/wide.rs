//! trisect's eight-wide BVH: obvhs' binary PLOC tree collapsed into nodes of eight children
//! with plain f32 boxes, and its closest-hit walk.
//!
//! A node holds its children's boxes as structure-of-arrays, so one node test computes all
//! eight slab intervals at once: eight lanes of AVX2 where the CPU has it (detected at run
//! time, so the default build still runs on any x86-64), or a portable loop that performs the
//! same operations in the same order (subtract, then multiply; no fused multiply-add), so
//! both visit the same children and give bit-for-bit the same hits.
//!
//! The collapse is greedy and linear: a node's children start as its binary children, and
//! the child with the largest surface area is opened until there are eight (or nothing left
//! to open). A child of at most [`LEAF_MAX`] triangles becomes a leaf; its triangles take
//! consecutive slots, in depth-first order, so a leaf reads consecutive memory.
//!
//! The walk is front to back: the children a node test enters are visited nearest first, the
//! others wait on a stack with their entry distance and are dropped when a hit found since
//! lies in front of them. Several walks run interleaved on one thread ([`run`]), a step of
//! each in turn, so that what a walk will read next arrives from memory while the others
//! work; a leaf's triangles take two steps (a cheap filter, then the full test).

use std::mem::MaybeUninit;

use glam::Vec3A;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use rayon::prelude::*;

/// The most triangles in a leaf.
pub const LEAF_MAX: usize = 4;

/// Eight children: their boxes (`lo[axis][lane]`, `hi[axis][lane]`), and what each is.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct Node {
    lo: [[f32; 8]; 3],
    hi: [[f32; 8]; 3],
    /// An inner child's node index, or a leaf's first slot.
    child: [u32; 8],
    /// 0 for an inner child (or an unused lane), else the leaf's triangle count.
    count: [u8; 8],
}

impl Node {
    /// A node whose lanes are all unused: inverted boxes that no ray enters.
    const EMPTY: Node =
        Node { lo: [[f32::INFINITY; 8]; 3], hi: [[f32::NEG_INFINITY; 8]; 3], child: [0; 8], count: [0; 8] };
}

/// The collapsed tree: its nodes (the root at 0) and, per slot, the primitive it holds.
#[derive(Debug, Default)]
pub struct Tree {
    pub nodes: Vec<Node>,
    pub order: Vec<u32>,
}

impl Tree {
    /// Collapses `bvh2` (nodes in obvhs' layout: the root at 0, an inner node's children at
    /// `first_index` and `first_index + 1`) into `nodes_out` and `order_out` (empty vectors,
    /// given so the caller chooses their memory).
    pub fn collapse(bvh2: &Bvh2, nodes_out: Vec<Node>, order_out: Vec<u32>) -> Tree {
        let mut tree = Tree { nodes: nodes_out, order: order_out };
        let b = &bvh2.nodes;
        if b.is_empty() {
            return tree;
        }
        let count = subtree_counts(b, bvh2.children_are_ordered_after_parents);
        let c = Collapse { b, count: &count, prims: &bvh2.primitive_indices };
        // The top of the tree in this thread, largest subtree first, until there are enough
        // subtrees to keep every core busy; then those subtrees in parallel, each appended
        // in turn with its indices moved.
        tree.nodes.push(Node::EMPTY);
        let mut frontier = vec![(0u32, 0u32)];
        while frontier.len() < 64 {
            let Some(k) =
                (0..frontier.len()).max_by_key(|&k| (count[frontier[k].0 as usize], usize::MAX - k))
            else {
                break;
            };
            if count[frontier[k].0 as usize] < 8192 {
                break;
            }
            let (at, slot) = frontier.remove(k);
            c.emit(at, slot, &mut tree, &mut |kid, slot| frontier.push((kid, slot)));
        }
        let subtrees: Vec<Tree> = frontier
            .par_iter()
            .map(|&(at, _)| {
                let mut sub = Tree::default();
                sub.nodes.push(Node::EMPTY);
                let mut work = vec![(at, 0u32)];
                while let Some((at, slot)) = work.pop() {
                    c.emit(at, slot, &mut sub, &mut |kid, slot| work.push((kid, slot)));
                }
                sub
            })
            .collect();
        for (&(_, root), sub) in frontier.iter().zip(subtrees) {
            // The subtree's node 0 takes the place kept for it; its others follow the tree.
            let base = tree.nodes.len() as u32 - 1;
            let slots = tree.order.len() as u32;
            let moved = |mut n: Node| {
                for lane in 0..8 {
                    if n.lo[0][lane] > n.hi[0][lane] {
                        continue;
                    }
                    if n.count[lane] > 0 {
                        n.child[lane] += slots;
                    } else {
                        n.child[lane] += base;
                    }
                }
                n
            };
            tree.nodes[root as usize] = moved(sub.nodes[0]);
            tree.nodes.extend(sub.nodes[1..].iter().map(|&n| moved(n)));
            tree.order.extend_from_slice(&sub.order);
        }
        tree
    }
}

/// What the collapse reads: the binary nodes, their subtree sizes and the primitive list.
struct Collapse<'a> {
    b: &'a [Bvh2Node],
    count: &'a [u32],
    prims: &'a [u32],
}

impl Collapse<'_> {
    /// Whether a binary node becomes an eight-wide node (rather than a leaf).
    fn opens(&self, k: u32) -> bool {
        !self.b[k as usize].is_leaf() && self.count[k as usize] > LEAF_MAX as u32
    }

    /// Fills `tree.nodes[slot]` from the binary node `at`: its children, the widest opened
    /// until there are eight; leaves get their primitives' slots, and every child that opens
    /// gets a node kept for it and is handed to `later` with that node's index.
    fn emit(&self, at: u32, slot: u32, tree: &mut Tree, later: &mut impl FnMut(u32, u32)) {
        let b = self.b;
        // (binary node, its half area, whether it opens)
        let kid = |k: u32| (k, b[k as usize].aabb().half_area(), self.opens(k));
        let mut kids = [(0u32, 0f32, false); 8];
        let mut n = 1;
        kids[0] = kid(at);
        while n < 8 {
            let widest = (0..n)
                .filter(|&k| kids[k].2)
                .max_by(|&x, &y| kids[x].1.total_cmp(&kids[y].1).then(y.cmp(&x)));
            let Some(k) = widest else { break };
            let first = b[kids[k].0 as usize].first_index;
            kids[k] = kid(first);
            kids[n] = kid(first + 1);
            n += 1;
        }
        let mut node = Node::EMPTY;
        for (lane, &(k, _, opens)) in kids[..n].iter().enumerate() {
            let aabb = b[k as usize].aabb();
            for axis in 0..3 {
                node.lo[axis][lane] = aabb.min[axis];
                node.hi[axis][lane] = aabb.max[axis];
            }
            if opens {
                node.child[lane] = tree.nodes.len() as u32;
                tree.nodes.push(Node::EMPTY);
                later(k, node.child[lane]);
                continue;
            }
            // A leaf: the primitives of the binary leaves beneath, left to right.
            node.child[lane] = tree.order.len() as u32;
            node.count[lane] = self.count[k as usize].min(255) as u8;
            let mut stack = [0u32; 2 * LEAF_MAX];
            let mut top = 1;
            stack[0] = k;
            while top > 0 {
                top -= 1;
                let l = &b[stack[top] as usize];
                if l.is_leaf() {
                    let first = l.first_index as usize;
                    tree.order.extend_from_slice(&self.prims[first..first + l.prim_count as usize]);
                } else {
                    stack[top] = l.first_index + 1;
                    stack[top + 1] = l.first_index;
                    top += 2;
                }
            }
        }
        tree.nodes[slot as usize] = node;
    }
}

/// The number of primitives beneath every binary node.
fn subtree_counts(b: &[Bvh2Node], children_after_parents: bool) -> Vec<u32> {
    let mut count = vec![0u32; b.len()];
    if children_after_parents {
        // One pass from the end: a node's children are already summed.
        for at in (0..b.len()).rev() {
            let n = &b[at];
            let first = n.first_index as usize;
            count[at] = if n.is_leaf() { n.prim_count } else { count[first] + count[first + 1] };
        }
        return count;
    }
    // Post-order with an explicit stack: a node is summed once both children are.
    let mut stack = vec![(0u32, false)];
    while let Some((at, summed)) = stack.pop() {
        let n = &b[at as usize];
        let first = n.first_index as usize;
        if n.is_leaf() {
            count[at as usize] = n.prim_count;
        } else if summed {
            count[at as usize] = count[first] + count[first + 1];
        } else {
            stack.extend([(at, true), (n.first_index, false), (n.first_index + 1, false)]);
        }
    }
    count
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
    pub fn new(origin: Vec3A, direction: Vec3A, tmin: f32, tmax: f32) -> WalkRay {
        let inv = |d: f32| {
            let i = 1.0 / d;
            if i.is_finite() && i.abs() <= 1e30 { i } else { 1e30f32.copysign(d) }
        };
        let inv = Vec3A::new(inv(direction.x), inv(direction.y), inv(direction.z));
        WalkRay { origin, direction, tmin, tmax, inv }
    }
}

/// A child waiting to be visited: its entry distance, node index or first slot, and count
/// (0 for a node).
#[derive(Debug, Clone, Copy)]
struct Entry {
    t: f32,
    child: u32,
    count: u32,
}

/// The walk's stack: a fixed array for every ordinary tree, spilling to the heap for a
/// degenerate deep one. The array is left uninitialised (a walk is set up per ray).
struct Stack {
    inline: [MaybeUninit<Entry>; 96],
    len: usize,
    spill: Vec<Entry>,
}

impl Stack {
    fn new() -> Stack {
        Stack { inline: [MaybeUninit::uninit(); 96], len: 0, spill: Vec::new() }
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

/// The slab intervals a ray's node tests share: per axis whether the near plane is `hi`.
#[derive(Clone, Copy)]
struct Octant {
    near_hi: [bool; 3],
}

/// One ray's closest-hit walk, which [`run`] advances a step at a time: front to back, the
/// nearest entered child next and the others on the stack with their entry distance.
pub struct Walk {
    ray: WalkRay,
    octant: Octant,
    next: Option<Entry>,
    stack: Stack,
    best: Option<(usize, f32)>,
    /// Slots of the last leaf that passed `keep`, to be `hit`-tested on the next step.
    pending: [u32; LEAF_MAX],
    n_pending: usize,
}

impl Walk {
    pub fn new(ray: WalkRay) -> Walk {
        let octant = Octant { near_hi: [ray.inv.x < 0.0, ray.inv.y < 0.0, ray.inv.z < 0.0] };
        let next = Some(Entry { t: ray.tmin, child: 0, count: 0 });
        Walk { ray, octant, next, stack: Stack::new(), best: None, pending: [0; LEAF_MAX], n_pending: 0 }
    }

    /// The slot whose leaf test set the final far limit, and that limit, once the walk is
    /// over.
    pub fn result(&self) -> Option<(usize, f32)> {
        self.best
    }

    #[inline(always)]
    fn offer(&mut self, slot: usize, t: f32) {
        if t < self.ray.tmax {
            self.ray.tmax = t;
            self.best = Some((slot, t));
        }
    }

    /// One step: the tests of the primitives kept by the last step, or one node test, or
    /// one leaf's `keep` (skipping what a hit found since has culled). `false` when the walk
    /// is over.
    #[inline(always)]
    fn step<T, K, H, P>(&mut self, nodes: &[Node], test: &T, prefetch: &P, keep: &K, hit: &mut H) -> bool
    where
        T: Fn(&Node, &WalkRay, Octant) -> (u32, [f32; 8]),
        K: Fn(&WalkRay, usize) -> bool,
        H: FnMut(&WalkRay, usize) -> f32,
        P: Fn(usize, usize),
    {
        if self.n_pending > 0 {
            for i in 0..std::mem::take(&mut self.n_pending) {
                let slot = self.pending[i] as usize;
                let t = hit(&self.ray, slot);
                self.offer(slot, t);
            }
            return true;
        }
        loop {
            let Some(e) = self.next.take().or_else(|| self.stack.pop()) else { return false };
            if e.t > self.ray.tmax {
                continue;
            }
            if e.count > 0 {
                for slot in e.child as usize..(e.child + e.count) as usize {
                    if !keep(&self.ray, slot) {
                        continue;
                    }
                    if self.n_pending < LEAF_MAX {
                        self.pending[self.n_pending] = slot as u32;
                        self.n_pending += 1;
                    } else {
                        // A binary leaf larger than LEAF_MAX (not one PLOC makes): no room to wait.
                        let t = hit(&self.ray, slot);
                        self.offer(slot, t);
                    }
                }
                return true;
            }
            let node = &nodes[e.child as usize];
            let (mut mask, t) = test(node, &self.ray, self.octant);
            // The entered children, nearest first (insertion sort: there are at most eight),
            // each requested from memory now: it is visited a step (of each walk) later.
            let mut hits = [Entry { t: 0.0, child: 0, count: 0 }; 8];
            let mut n = 0;
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let h = Entry { t: t[lane], child: node.child[lane], count: node.count[lane] as u32 };
                if h.count == 0 {
                    prefetch_bytes(nodes.as_ptr().wrapping_add(h.child as usize), 1);
                } else {
                    prefetch(h.child as usize, (h.child + h.count - 1) as usize);
                }
                let mut k = n;
                while k > 0 && hits[k - 1].t > h.t {
                    hits[k] = hits[k - 1];
                    k -= 1;
                }
                hits[k] = h;
                n += 1;
            }
            if n > 0 {
                for h in hits[1..n].iter().rev() {
                    self.stack.push(*h);
                }
                self.next = Some(hits[0]);
            }
            return true;
        }
    }
}

/// Runs `walks` (at most 64) to their ends, a step of each in turn, so that each walk's next
/// node (and leaf) arrives from memory while the others work. A leaf's primitives are
/// looked at in two steps: `keep(k, ray, slot)`, a cheap test for walk `k` that rules a
/// primitive out (and requests what the full test will read), then a step later
/// `hit(k, ray, slot)`, which returns the new far limit (a hit's parameter, perhaps with a
/// margin), or ∞; the smallest so far bounds the rest of that walk. `prefetch(first, last)`
/// is told the slots of each leaf a walk will visit, ahead of time.
/// With `avx2` (which the caller has checked with [`available`]) nodes are tested eight
/// lanes at a time.
#[inline(always)]
pub fn run<K, H, P>(nodes: &[Node], walks: &mut [Walk], avx2: bool, prefetch: P, keep: K, hit: H)
where
    K: Fn(usize, &WalkRay, usize) -> bool,
    H: FnMut(usize, &WalkRay, usize) -> f32,
    P: Fn(usize, usize),
{
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is only set where `available()` found AVX2.
        return unsafe { x86::run(nodes, walks, prefetch, keep, hit) };
    }
    let _ = avx2;
    run_with(nodes, walks, test_portable, prefetch, keep, hit)
}

#[inline(always)]
fn run_with<T, K, H, P>(nodes: &[Node], walks: &mut [Walk], test: T, prefetch: P, keep: K, mut hit: H)
where
    T: Fn(&Node, &WalkRay, Octant) -> (u32, [f32; 8]),
    K: Fn(usize, &WalkRay, usize) -> bool,
    H: FnMut(usize, &WalkRay, usize) -> f32,
    P: Fn(usize, usize),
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
            let keep = |r: &WalkRay, slot| keep(k, r, slot);
            if !walks[k].step(nodes, &test, &prefetch, &keep, &mut |r: &WalkRay, slot| hit(k, r, slot)) {
                live &= !(1 << k);
            }
        }
    }
}

/// The eight children's slab test, one lane at a time (the reference for the AVX2 test).
#[inline(always)]
fn test_portable(node: &Node, r: &WalkRay, octant: Octant) -> (u32, [f32; 8]) {
    let o = r.origin.to_array();
    let inv = r.inv.to_array();
    let mut near = [r.tmin; 8];
    let mut far = [r.tmax; 8];
    for axis in 0..3 {
        let (n, f) = if octant.near_hi[axis] {
            (&node.hi[axis], &node.lo[axis])
        } else {
            (&node.lo[axis], &node.hi[axis])
        };
        for lane in 0..8 {
            near[lane] = near[lane].max((n[lane] - o[axis]) * inv[axis]);
            far[lane] = far[lane].min((f[lane] - o[axis]) * inv[axis]);
        }
    }
    let mut mask = 0;
    for lane in 0..8 {
        mask |= ((near[lane] <= far[lane]) as u32) << lane;
    }
    (mask, near)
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

    use super::{Node, Octant, Walk, WalkRay};

    #[target_feature(enable = "avx2")]
    pub(super) fn run<K, H, P>(nodes: &[Node], walks: &mut [Walk], prefetch: P, keep: K, hit: H)
    where
        K: Fn(usize, &WalkRay, usize) -> bool,
        H: FnMut(usize, &WalkRay, usize) -> f32,
        P: Fn(usize, usize),
    {
        super::run_with(nodes, walks, |n, r, o| test8(n, r, o), prefetch, keep, hit)
    }

    /// [`super::test_portable`], eight lanes at once: the same subtractions, products,
    /// maxima and minima, so the same mask and distances (as values: where both operands of
    /// a maximum are zeros the sign of the result may differ, which no comparison sees).
    #[target_feature(enable = "avx2")]
    pub(super) fn test8(node: &Node, r: &WalkRay, octant: Octant) -> (u32, [f32; 8]) {
        let o = r.origin.to_array();
        let inv = r.inv.to_array();
        let mut near = _mm256_set1_ps(r.tmin);
        let mut far = _mm256_set1_ps(r.tmax);
        for axis in 0..3 {
            let (n, f) = if octant.near_hi[axis] {
                (&node.hi[axis], &node.lo[axis])
            } else {
                (&node.lo[axis], &node.hi[axis])
            };
            // SAFETY: each plane row is eight f32 (32 bytes, aligned to 32 within the node).
            let (n, f) = unsafe { (_mm256_load_ps(n.as_ptr()), _mm256_load_ps(f.as_ptr())) };
            let (oa, ia) = (_mm256_set1_ps(o[axis]), _mm256_set1_ps(inv[axis]));
            // `max(a, b)` and `min(a, b)` of the portable test: no NaN arises (finite origin,
            // finite nonzero inverse), so the operand order does not matter.
            near = _mm256_max_ps(near, _mm256_mul_ps(_mm256_sub_ps(n, oa), ia));
            far = _mm256_min_ps(far, _mm256_mul_ps(_mm256_sub_ps(f, oa), ia));
        }
        let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
        let mut t = [0f32; 8];
        // SAFETY: `t` is eight writable f32; the store is unaligned.
        unsafe { _mm256_storeu_ps(t.as_mut_ptr(), near) };
        (mask, t)
    }
}

#[cfg(test)]
mod tests;

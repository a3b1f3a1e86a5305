//! trisect's eight-wide BVH: obvhs' binary PLOC tree collapsed into nodes of eight children
//! with plain f32 boxes ([`super::walk`] walks it).
//!
//! A node holds its children's boxes as structure-of-arrays, so one node test computes all
//! eight slab intervals at once.
//!
//! The collapse is greedy and linear: a node's children start as its binary children, and
//! the child with the largest surface area is opened until there are eight (or nothing left
//! to open). A child of at most [`LEAF_MAX`] triangles becomes a leaf; its triangles take
//! consecutive slots, in depth-first order, in blocks of four ([`super::leaf`]), so a leaf
//! reads consecutive memory.

use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use rayon::prelude::*;

use super::leaf;

/// The most triangles in a leaf.
pub const LEAF_MAX: usize = 4;

/// Set on a child that is a leaf: the rest is its first block.
pub const LEAF: u32 = 1 << 31;

/// Eight children: their boxes as six rows of planes (`planes[axis][lane]` the low planes,
/// `planes[3 + axis][lane]` the high ones), and what each is.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct Node {
    pub planes: [[f32; 8]; 6],
    /// An inner child's node index, or [`LEAF`] with a leaf's first block.
    pub child: [u32; 8],
    /// 0 for an inner child (or an unused lane), else the leaf's number of blocks.
    pub count: [u8; 8],
}

impl Node {
    /// A node whose lanes are all unused: inverted boxes that no ray enters.
    const EMPTY: Node = Node {
        planes: [
            [f32::INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::NEG_INFINITY; 8],
        ],
        child: [0; 8],
        count: [0; 8],
    };

    /// Whether `lane` holds a child.
    pub fn used(&self, lane: usize) -> bool {
        self.planes[0][lane] <= self.planes[3][lane]
    }
}

/// The collapsed tree: its nodes (the root at 0) and, per slot, the primitive it holds
/// ([`leaf::EMPTY`] in the lanes a leaf's last block leaves unused; block `b` is slots
/// `4b..4b + 4`).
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
            let blocks = (tree.order.len() / 4) as u32;
            let moved = |mut n: Node| {
                for lane in 0..8 {
                    if n.used(lane) {
                        n.child[lane] += if n.child[lane] & LEAF != 0 { blocks } else { base };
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
                node.planes[axis][lane] = aabb.min[axis];
                node.planes[3 + axis][lane] = aabb.max[axis];
            }
            if opens {
                node.child[lane] = tree.nodes.len() as u32;
                tree.nodes.push(Node::EMPTY);
                later(k, node.child[lane]);
                continue;
            }
            // A leaf: the primitives of the binary leaves beneath, left to right, in blocks of
            // four (the last one padded).
            let first = tree.order.len();
            node.child[lane] = LEAF | (first / 4) as u32;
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
            let blocks = (tree.order.len() - first).div_ceil(4);
            tree.order.resize(first + 4 * blocks, leaf::EMPTY);
            // The builders make leaves of one primitive, so a leaf holds at most LEAF_MAX.
            node.count[lane] = u8::try_from(blocks).expect("a binary leaf of at most 1020 primitives");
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

#[cfg(test)]
mod tests;

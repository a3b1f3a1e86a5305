use super::*;

use glam::Vec3A;

use crate::scene::bvh::walk::{self, Slabs, WalkRay};

fn node_with(lane: usize, lo: [f32; 3], hi: [f32; 3]) -> Node {
    let mut n = Node::EMPTY;
    for a in 0..3 {
        n.planes[a][lane] = lo[a];
        n.planes[3 + a][lane] = hi[a];
    }
    n
}

#[test]
fn the_slab_test_enters_boxes_along_and_off_the_axes() {
    let n = node_with(3, [-1.0; 3], [1.0; 3]);
    let cases = [
        (Vec3A::new(-3.0, 0.0, 0.0), Vec3A::X, true),
        (Vec3A::new(-3.0, 0.0, 0.0), -Vec3A::X, false),
        (Vec3A::new(-3.0, 2.0, 0.0), Vec3A::X, false),
        (Vec3A::new(0.0, 1.0, 0.0), Vec3A::new(-0.0, -1.0, 0.0), true),
        (Vec3A::new(2.0, 0.0, 0.0), Vec3A::new(0.0, 0.0, -0.0), false),
        (Vec3A::new(-3.0, -3.0, -3.0), Vec3A::ONE.normalize(), true),
    ];
    for (o, d, enters) in cases {
        let r = WalkRay::new(o, d, 0.0, f32::INFINITY);
        let slabs = Slabs::of(&r);
        let (mask, keys) = walk::test_portable(&n, &slabs, r.tmax);
        let wanted = if enters { 1 << 3 } else { 0 };
        assert_eq!(mask, wanted, "{o} {d}");
        #[cfg(target_arch = "x86_64")]
        if walk::available() {
            // SAFETY: AVX2 was found.
            let (m8, k8) = unsafe { x86_test(&n, &slabs, r.tmax) };
            assert_eq!((m8, k8), (mask, keys));
        }
    }
}

/// The boxes beneath each lane of `tree`, checked against the lane's box, and every slot
/// reached exactly once.
fn check_tree(tree: &Tree, boxes: &[obvhs::aabb::Aabb]) {
    let mut seen = vec![0u32; boxes.len()];
    let mut nodes_seen = vec![false; tree.nodes.len()];
    // (node, the box it must lie in)
    let mut stack = vec![(0usize, None::<([f32; 3], [f32; 3])>)];
    while let Some((at, outer)) = stack.pop() {
        assert!(!std::mem::replace(&mut nodes_seen[at], true), "node {at} reached twice");
        let node = &tree.nodes[at];
        let mut used = 0;
        for lane in 0..8 {
            let lo = [node.planes[0][lane], node.planes[1][lane], node.planes[2][lane]];
            let hi = [node.planes[3][lane], node.planes[4][lane], node.planes[5][lane]];
            if !node.used(lane) {
                assert_eq!(node.count[lane], 0);
                continue;
            }
            used += 1;
            if let Some((olo, ohi)) = outer {
                assert!((0..3).all(|a| olo[a] <= lo[a] && hi[a] <= ohi[a]), "lane outside its node");
            }
            let blocks = node.count[lane] as usize;
            if node.child[lane] & LEAF == 0 {
                assert_eq!(blocks, 0);
                stack.push((node.child[lane] as usize, Some((lo, hi))));
                continue;
            }
            assert!(blocks >= 1);
            let first = 4 * (node.child[lane] & !LEAF) as usize;
            let prims = &tree.order[first..first + 4 * blocks];
            let filled = prims.iter().take_while(|&&p| p != leaf::EMPTY).count();
            assert!(filled > 4 * (blocks - 1), "a leaf takes as few blocks as it needs");
            assert!(prims[filled..].iter().all(|&p| p == leaf::EMPTY), "a leaf's blocks fill from lane 0");
            for &p in &prims[..filled] {
                seen[p as usize] += 1;
                let b = &boxes[p as usize];
                assert!((0..3).all(|a| lo[a] <= b.min[a] && b.max[a] <= hi[a]), "primitive outside its leaf");
            }
        }
        assert!(used >= 1 && (at == 0 || used >= 2), "node {at} has {used} children");
    }
    assert!(seen.iter().all(|&n| n == 1), "every primitive in exactly one leaf");
    assert!(nodes_seen.iter().all(|&s| s), "every node reachable");
    assert_eq!(tree.order.len() % 4, 0);
    assert_eq!(tree.order.iter().filter(|&&p| p != leaf::EMPTY).count(), boxes.len());
}

/// Boxes scattered with `seed` (or `n` copies of about the same box when `same`), and
/// obvhs' PLOC tree over them.
fn seeded_tree(seed: u64, n: usize, same: bool) -> (Vec<obvhs::aabb::Aabb>, Bvh2) {
    let mut rng = crate::rng::SplitMix64::new(seed);
    let mut next = move || rng.range(-1.0, 1.0) as f32;
    let boxes: Vec<obvhs::aabb::Aabb> = (0..n)
        .map(|_| {
            let c = if same { Vec3A::splat(0.25) } else { Vec3A::new(next(), next(), next()) };
            let h = Vec3A::new(next(), next(), next()).abs() * 0.01 + 1e-4;
            obvhs::aabb::Aabb::new(c - h, c + h)
        })
        .collect();
    let bvh2 = obvhs::ploc::PlocBuilder::with_capacity(n).build(
        obvhs::ploc::PlocSearchDistance::Minimum,
        &boxes,
        (0..n as u32).collect(),
        obvhs::ploc::SortPrecision::U64,
        1,
    );
    (boxes, bvh2)
}

/// Large enough that the top of the tree is collapsed first and its subtrees in parallel,
/// then joined: the joined tree keeps the same invariants, and is the same tree whatever
/// the number of threads.
#[test]
fn the_collapse_of_a_large_tree_joins_its_subtrees_correctly() {
    for (seed, same) in [(5, false), (6, true)] {
        let (boxes, bvh2) = seeded_tree(seed, 60_000, same);
        let tree = Tree::collapse(&bvh2, Vec::new(), Vec::new());
        check_tree(&tree, &boxes);
        assert!(bvh2.children_are_ordered_after_parents, "PLOC's layout, which the counts' fast pass uses");
        assert_eq!(subtree_counts(&bvh2.nodes, true), subtree_counts(&bvh2.nodes, false));
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let again = one.install(|| Tree::collapse(&bvh2, Vec::new(), Vec::new()));
        assert_eq!(tree.order, again.order);
        assert_eq!(format!("{:?}", tree.nodes), format!("{:?}", again.nodes));
    }
}

/// A tree with binary leaves of several primitives (obvhs' leaf collapser, not one of our
/// builders): each becomes a leaf of consecutive blocks, its last one padded.
#[test]
fn binary_leaves_of_many_primitives_take_several_blocks() {
    let (boxes, mut bvh2) = seeded_tree(8, 3000, false);
    obvhs::bvh2::leaf_collapser::collapse(&mut bvh2, 13, 1000.0);
    let tree = Tree::collapse(&bvh2, Vec::new(), Vec::new());
    check_tree(&tree, &boxes);
    let most = tree.nodes.iter().flat_map(|n| n.count).max().unwrap();
    assert!(most >= 2, "some leaf takes several blocks (most: {most})");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// Seeded boxes — scattered, or many of them identical — collapse into a tree that
    /// holds every primitive once, in boxes that contain what lies beneath them, with
    /// every node holding at least two children (one only for a one-primitive root).
    #[test]
    fn the_collapse_keeps_every_primitive_inside_its_boxes(
        seed in 0u64..1_000_000,
        n in 1usize..2500,
        same in proptest::bool::ANY,
    ) {
        let (boxes, bvh2) = seeded_tree(seed, n, same);
        let tree = Tree::collapse(&bvh2, Vec::new(), Vec::new());
        check_tree(&tree, &boxes);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn x86_test(n: &Node, s: &Slabs, tmax: f32) -> (u32, [u32; 8]) {
    walk::x86::test8(n, s, tmax)
}

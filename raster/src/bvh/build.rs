//! Binned-SAH construction and flattening of a [`Bvh`].

use super::{Bvh, BvhOptions, COUNT_MASK, LEAF, MAX_TRIANGLES, Node, PACK, TriPack, WIDTH};
use crate::Aabb;
use crate::ray::{corners, offset_scale};
use alloc::vec;
use alloc::vec::Vec;
use shlight_core::Vec3;

/// SAH bins per axis.
const BINS: usize = 16;

/// Below this depth splits follow the SAH; from it on nodes are halved by count, which bounds
/// the depth by `SAH_DEPTH + 32` (at most `2³¹` triangles).
const SAH_DEPTH: u32 = 32;

/// Node boxes are enlarged by this fraction of the mesh's [`offset_scale`] (16 `f32` ulps of
/// its largest coordinate), so that a ray the triangle test says touches a triangle (decided
/// on rounded, transformed coordinates) also enters every box around it.
const BOX_PAD: f32 = 1.0 / (1u32 << 20) as f32;

/// An axis-aligned box as arrays; empty when `lo > hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bounds {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl Bounds {
    const EMPTY: Self = Self {
        lo: [f32::INFINITY; 3],
        hi: [f32::NEG_INFINITY; 3],
    };

    #[inline]
    fn grow(&mut self, o: &Self) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(o.lo[k]);
            self.hi[k] = self.hi[k].max(o.hi[k]);
        }
    }

    #[inline]
    fn grow_point(&mut self, p: [f32; 3]) {
        for (k, &c) in p.iter().enumerate() {
            self.lo[k] = self.lo[k].min(c);
            self.hi[k] = self.hi[k].max(c);
        }
    }

    /// Half the surface area, in `f64` (0 for an empty box).
    fn half_area(&self) -> f64 {
        let d = |k: usize| (f64::from(self.hi[k]) - f64::from(self.lo[k])).max(0.0);
        let (x, y, z) = (d(0), d(1), d(2));
        x * y + y * z + z * x
    }
}

/// A triangle's box and box centre.
#[derive(Clone, Copy, Debug)]
struct Prim {
    bounds: Bounds,
    centre: [f32; 3],
}

/// A node of the binary build tree: a range of `refs`, and children once split.
#[derive(Clone, Copy, Debug)]
struct BuildNode {
    bounds: Bounds,
    start: usize,
    count: usize,
    children: Option<[usize; 2]>,
}

#[inline]
fn bin_of(c: f32, lo: f32, scale: f32) -> usize {
    // `as` saturates (NaN → 0), and the `min` keeps the top edge in the last bin.
    (((c - lo) * scale) as usize).min(BINS - 1)
}

/// Leaf cost of `n` triangles in the SAH: the packets of [`PACK`] they take (one packet test
/// costs about one triangle test, whatever the lanes used).
#[inline]
fn packets(n: usize) -> f64 {
    n.div_ceil(PACK) as f64
}

/// The best SAH split of `refs` as `(axis, first bin of the right side, Σ area · packets)`, or
/// `None` when every centroid falls in one bin on every axis.
fn sah_split(prims: &[Prim], refs: &[u32], centroids: &Bounds) -> Option<(usize, usize, f64)> {
    let mut best: Option<(usize, usize, f64)> = None;
    for axis in 0..3 {
        let lo = centroids.lo[axis];
        let extent = centroids.hi[axis] - lo;
        // Also skips a NaN or infinite extent (overflowing coordinates).
        if extent.is_nan() || extent <= 0.0 || extent.is_infinite() {
            continue;
        }
        let scale = BINS as f32 / extent;
        let mut boxes = [Bounds::EMPTY; BINS];
        let mut counts = [0usize; BINS];
        for &r in refs {
            let p = &prims[r as usize];
            let b = bin_of(p.centre[axis], lo, scale);
            boxes[b].grow(&p.bounds);
            counts[b] += 1;
        }
        // Right-hand sides, accumulated from the top bin down.
        let mut right_cost = [0.0f64; BINS];
        let mut acc = Bounds::EMPTY;
        let mut n = 0usize;
        for b in (1..BINS).rev() {
            acc.grow(&boxes[b]);
            n += counts[b];
            right_cost[b] = if n > 0 {
                acc.half_area() * packets(n)
            } else {
                -1.0
            };
        }
        let mut acc = Bounds::EMPTY;
        let mut n = 0usize;
        for b in 1..BINS {
            acc.grow(&boxes[b - 1]);
            n += counts[b - 1];
            if n == 0 || right_cost[b] < 0.0 {
                continue;
            }
            let cost = acc.half_area() * packets(n) + right_cost[b];
            if best.is_none_or(|(_, _, c)| cost < c) {
                best = Some((axis, b, cost));
            }
        }
    }
    best
}

/// Moves the refs whose centroid bin on `axis` is below `split` to the front; returns how many.
fn partition(
    prims: &[Prim],
    refs: &mut [u32],
    centroids: &Bounds,
    axis: usize,
    split: usize,
) -> usize {
    let lo = centroids.lo[axis];
    let scale = BINS as f32 / (centroids.hi[axis] - lo);
    let left = |r: u32| bin_of(prims[r as usize].centre[axis], lo, scale) < split;
    let (mut i, mut j) = (0, refs.len());
    while i < j {
        if left(refs[i]) {
            i += 1;
        } else {
            j -= 1;
            refs.swap(i, j);
        }
    }
    i
}

pub(super) fn build(positions: &[Vec3], triangles: &[[u32; 3]], options: &BvhOptions) -> Bvh {
    let max_leaf = options.max_leaf_size.clamp(1, BvhOptions::MAX_LEAF_SIZE) as usize;
    let traversal_cost = if options.traversal_cost.is_finite() && options.traversal_cost >= 0.0 {
        f64::from(options.traversal_cost)
    } else {
        f64::from(BvhOptions::DEFAULT.traversal_cost)
    };

    let mut tris = Vec::new();
    let mut ids = Vec::new();
    for (i, t) in triangles.iter().enumerate().take(MAX_TRIANGLES) {
        if let (Some(c), Ok(id)) = (corners(positions, t), u32::try_from(i)) {
            tris.push(c);
            ids.push(id);
        }
    }
    let empty_node = Node {
        planes: [
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
        ],
        child: [LEAF; WIDTH],
        count: [0; WIDTH],
    };
    if tris.is_empty() {
        let mut root = empty_node;
        set_orders(&mut root);
        return Bvh {
            nodes: vec![root],
            packs: Vec::new(),
            ids: Vec::new(),
            triangles: 0,
            bounds: None,
            depth: 1,
        };
    }

    let prims: Vec<Prim> = tris
        .iter()
        .map(|c| {
            let mut b = Bounds::EMPTY;
            for &v in c {
                b.grow_point(v);
            }
            let centre = core::array::from_fn(|k| b.lo[k] * 0.5 + b.hi[k] * 0.5);
            Prim { bounds: b, centre }
        })
        .collect();
    let mut all = Bounds::EMPTY;
    for p in &prims {
        all.grow(&p.bounds);
    }
    let bounds = Aabb {
        min: Vec3::from(all.lo),
        max: Vec3::from(all.hi),
    };
    let pad = BOX_PAD * offset_scale(&bounds);

    let mut refs: Vec<u32> = (0..tris.len() as u32).collect();
    let mut nodes = vec![BuildNode {
        bounds: all,
        start: 0,
        count: refs.len(),
        children: None,
    }];
    let mut work = vec![(0usize, 0u32)];
    while let Some((ni, depth)) = work.pop() {
        let BuildNode { start, count, .. } = nodes[ni];
        let range = &mut refs[start..start + count];
        let mut bb = Bounds::EMPTY;
        let mut cb = Bounds::EMPTY;
        for &r in range.iter() {
            let p = &prims[r as usize];
            bb.grow(&p.bounds);
            cb.grow_point(p.centre);
        }
        nodes[ni].bounds = bb;
        if count <= 1 {
            continue;
        }
        let split = if depth < SAH_DEPTH {
            sah_split(&prims, range, &cb)
        } else {
            None
        };
        let mid = match split {
            Some((axis, bin, cost)) => {
                let area = bb.half_area();
                let ratio = if area > 0.0 {
                    cost / area
                } else {
                    packets(count)
                };
                if count <= max_leaf && packets(count) <= traversal_cost + ratio {
                    continue;
                }
                partition(&prims, range, &cb, axis, bin)
            }
            None if count <= max_leaf => continue,
            None => count / 2,
        };
        let mid = if mid == 0 || mid == count {
            count / 2
        } else {
            mid
        };
        let left = nodes.len();
        for (s, c) in [(start, mid), (start + mid, count - mid)] {
            nodes.push(BuildNode {
                bounds: Bounds::EMPTY,
                start: s,
                count: c,
                children: None,
            });
        }
        nodes[ni].children = Some([left, left + 1]);
        work.push((left + 1, depth + 1));
        work.push((left, depth + 1));
    }

    let tree = Tree {
        nodes: &nodes,
        prims: &prims,
        refs: &refs,
        tris: &tris,
        ids: &ids,
        pad,
        empty: empty_node,
    };
    let mut out = Out {
        nodes: Vec::with_capacity(nodes.len() / 2 + 1),
        packs: Vec::with_capacity(tris.len() / 2 + 1),
        ids: Vec::with_capacity(tris.len() / 2 + 1),
    };
    let depth = match nodes[0].children {
        Some(_) => flatten(&tree, 0, &mut out),
        None => {
            // A root that is one leaf: one inner node with the leaf and an empty child.
            let mut n = empty_node;
            tree.set_child(&mut n, 0, &nodes[0], LEAF, &mut out);
            out.nodes.push(n);
            1
        }
    };
    let Out {
        nodes: mut flat,
        packs,
        ids: pack_ids,
    } = out;
    for n in &mut flat {
        set_orders(n);
    }
    Bvh {
        nodes: flat,
        packs,
        ids: pack_ids,
        triangles: tris.len(),
        bounds: Some(bounds),
        depth,
    }
}

/// Stores in `n` the order in which rays of each direction octant meet its children: by the
/// projection of the box centres on the octant's diagonal `(±1, ±1, ±1)`, nearest first
/// (ties by child index), empty slots last.
fn set_orders(n: &mut Node) {
    for octant in 0..8usize {
        let key = |i: usize| {
            if n.planes[0][i] > n.planes[3][i] {
                return f64::INFINITY;
            }
            (0..3)
                .map(|k| {
                    let c = 0.5 * (f64::from(n.planes[k][i]) + f64::from(n.planes[3 + k][i]));
                    if octant >> k & 1 != 0 { -c } else { c }
                })
                .sum::<f64>()
        };
        let mut order: [usize; WIDTH] = core::array::from_fn(|i| i);
        order.sort_by(|&a, &b| key(a).total_cmp(&key(b)));
        let bits = order
            .iter()
            .enumerate()
            .fold(0u32, |b, (j, &i)| b | (i as u32) << (3 * j));
        n.count[octant] |= bits << 8;
    }
}

/// What [`flatten`] reads: the binary build tree, the triangles' boxes, corners and original
/// indices, and the leaf order.
struct Tree<'a> {
    nodes: &'a [BuildNode],
    prims: &'a [Prim],
    refs: &'a [u32],
    tris: &'a [[[f32; 3]; 3]],
    ids: &'a [u32],
    pad: f32,
    empty: Node,
}

/// What [`flatten`] writes: the flattened nodes, and the leaves' triangle packets and their
/// lanes' original indices.
struct Out {
    nodes: Vec<Node>,
    packs: Vec<TriPack>,
    ids: Vec<[u32; PACK]>,
}

impl Tree<'_> {
    /// Writes build node `child` as slot `side` of `n`: its padded box, and either the inner
    /// node `reference` or, for a leaf, its triangles appended to `out` as packets.
    fn set_child(
        &self,
        n: &mut Node,
        side: usize,
        child: &BuildNode,
        reference: u32,
        out: &mut Out,
    ) {
        for k in 0..3 {
            n.planes[k][side] = child.bounds.lo[k] - self.pad;
            n.planes[3 + k][side] = child.bounds.hi[k] + self.pad;
        }
        if child.children.is_some() {
            n.child[side] = reference;
            n.count[side] = 0;
            return;
        }
        let first = out.packs.len();
        let refs = self
            .refs
            .get(child.start..child.start + child.count)
            .unwrap_or(&[]);
        for chunk in refs.chunks(PACK) {
            let mut pack = TriPack {
                v: [[[f32::NAN; PACK]; 3]; 3],
            };
            let mut ids = [u32::MAX; PACK];
            for (lane, &r) in chunk.iter().enumerate() {
                let (Some(tri), Some(&id)) = (self.tris.get(r as usize), self.ids.get(r as usize))
                else {
                    continue;
                };
                for (corner, p) in tri.iter().enumerate() {
                    for (axis, &x) in p.iter().enumerate() {
                        pack.v[corner][axis][lane] = x;
                    }
                }
                ids[lane] = id;
            }
            out.packs.push(pack);
            out.ids.push(ids);
        }
        // A leaf holds at most `MAX_LEAF_SIZE` triangles, so its packet count fits the mask;
        // `first` fits below `LEAF` as there are fewer packets than triangles.
        n.child[side] = LEAF | first as u32;
        n.count[side] = (out.packs.len() - first) as u32 & COUNT_MASK;
    }

    /// A leaf over `count` triangles of the leaf order from `start`, with their box.
    fn leaf(&self, start: usize, count: usize) -> BuildNode {
        let mut bounds = Bounds::EMPTY;
        for &r in self.refs.get(start..start + count).unwrap_or(&[]) {
            if let Some(p) = self.prims.get(r as usize) {
                bounds.grow(&p.bounds);
            }
        }
        BuildNode {
            bounds,
            start,
            count,
            children: None,
        }
    }
}

/// Writes inner build node `ni` and its subtree depth-first into `out`, collapsing binary
/// levels into nodes of up to [`WIDTH`] children (the largest-area inner child is opened
/// first). Slots still free then (every child a leaf) are used by splitting the largest leaf
/// of more than one packet in two at a packet boundary, so that its packets are culled by
/// their own boxes in the same node test instead of all being tested: no extra memory, fewer
/// packet tests. Returns the subtree's depth in flattened levels. Recursion depth is bounded
/// by the tree depth (≤ 64).
fn flatten(t: &Tree<'_>, ni: usize, out: &mut Out) -> u32 {
    let nodes = t.nodes;
    let Some([l, r]) = nodes[ni].children else {
        return 0;
    };
    // Each child: its build node, and its index when it is an inner build node.
    let mut kids = [(nodes[l], Some(l)); WIDTH];
    kids[1] = (nodes[r], Some(r));
    let mut k = 2;
    while k < WIDTH {
        let mut open: Option<(usize, f64)> = None;
        for (j, (c, _)) in kids[..k].iter().enumerate() {
            if c.children.is_some() {
                let a = c.bounds.half_area();
                if open.is_none_or(|(_, best)| a > best) {
                    open = Some((j, a));
                }
            }
        }
        let Some((j, _)) = open else {
            break;
        };
        let Some([a, b]) = kids[j].0.children else {
            break;
        };
        kids[j] = (nodes[a], Some(a));
        kids[k] = (nodes[b], Some(b));
        k += 1;
    }
    while k < WIDTH {
        let mut split: Option<(usize, f64)> = None;
        for (j, (c, _)) in kids[..k].iter().enumerate() {
            if c.children.is_none() && c.count > PACK {
                let a = c.bounds.half_area() * c.count as f64;
                if split.is_none_or(|(_, best)| a > best) {
                    split = Some((j, a));
                }
            }
        }
        let Some((j, _)) = split else {
            break;
        };
        let c = kids[j].0;
        let h = c.count.div_ceil(2 * PACK) * PACK;
        kids[j] = (t.leaf(c.start, h), None);
        kids[k] = (t.leaf(c.start + h, c.count - h), None);
        k += 1;
    }
    let at = out.nodes.len();
    out.nodes.push(t.empty);
    let mut node = t.empty;
    let mut depth = 0;
    for (side, (c, index)) in kids[..k].iter().enumerate() {
        let reference = match (c.children, index) {
            (Some(_), Some(i)) => {
                let r = out.nodes.len() as u32;
                depth = depth.max(flatten(t, *i, out));
                r
            }
            _ => 0,
        };
        t.set_child(&mut node, side, c, reference, out);
    }
    if let Some(slot) = out.nodes.get_mut(at) {
        *slot = node;
    }
    depth + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every node's leaf mask (from its child references, on both paths) names exactly its
    /// leaf (and empty) children, and the orders and counts sharing the `count` words are
    /// intact: each octant's order is a permutation of the children.
    #[test]
    fn leaf_masks_match_the_children() {
        let bunny = crate::Mesh::bunny();
        for leaf in [1, 4, 8] {
            let o = BvhOptions {
                max_leaf_size: leaf,
                ..BvhOptions::DEFAULT
            };
            let bvh = Bvh::with_options(&bunny, &o);
            let empty = Bvh::from_triangles(&[], &[], &o);
            for n in bvh.nodes.iter().chain(&empty.nodes) {
                let mask = super::super::traverse::leaf_mask(shlight_dispatch::Isa::BASELINE, n);
                let avx2 = shlight_dispatch::run(
                    #[inline(always)]
                    |isa| super::super::traverse::leaf_mask(isa, n),
                );
                assert_eq!(mask, avx2);
                for i in 0..WIDTH {
                    assert_eq!(mask >> i & 1 != 0, n.child[i] & LEAF != 0, "{n:?}");
                    if n.child[i] & LEAF == 0 {
                        assert_eq!(n.count[i] & COUNT_MASK, 0);
                    }
                }
                for octant in 0..8 {
                    let mut order = super::super::traverse::visit_order(n, octant);
                    order.sort_unstable();
                    assert_eq!(order, [0, 1, 2, 3, 4, 5, 6, 7], "octant {octant} of {n:?}");
                }
            }
        }
    }

    /// The leaves' packets hold every triangle exactly once, bit for bit, their padding lanes
    /// are NaN with id `u32::MAX`, each leaf's box holds its triangles' corners, and the leaf
    /// splitting leaves few slots empty. Tolerance: none (exact).
    // Packets and their lanes are indexed across several arrays at once.
    #[allow(clippy::needless_range_loop)]
    #[test]
    fn leaves_partition_the_triangles_inside_their_boxes() {
        let bunny = crate::Mesh::bunny();
        for leaf in [1, 2, 4, 8, 16] {
            let o = BvhOptions {
                max_leaf_size: leaf,
                ..BvhOptions::DEFAULT
            };
            let bvh = Bvh::with_options(&bunny, &o);
            assert_eq!(bvh.packs.len(), bvh.ids.len());
            let mut seen = vec![0u32; bunny.triangle_count()];
            let mut packets = vec![0u32; bvh.packs.len()];
            let (mut slots, mut empty) = (0, 0);
            for n in &bvh.nodes {
                for i in 0..WIDTH {
                    slots += 1;
                    if n.child[i] & LEAF == 0 {
                        continue;
                    }
                    let count = (n.count[i] & COUNT_MASK) as usize;
                    empty += usize::from(count == 0);
                    let start = (n.child[i] & !LEAF) as usize;
                    for j in start..start + count {
                        packets[j] += 1;
                        let (pack, ids) = (&bvh.packs[j], &bvh.ids[j]);
                        for lane in 0..PACK {
                            let corner = |c: usize| [0, 1, 2].map(|k| pack.v[c][k][lane]);
                            if ids[lane] == u32::MAX {
                                assert!(
                                    (0..3).all(|c| corner(c).iter().all(|x| x.is_nan())),
                                    "leaf {leaf}: padding lane {lane} of packet {j} is not NaN"
                                );
                                continue;
                            }
                            let id = ids[lane] as usize;
                            seen[id] += 1;
                            for (c, &v) in bunny.triangles()[id].iter().enumerate() {
                                let p = bunny.positions()[v as usize].to_array();
                                assert_eq!(
                                    p.map(f32::to_bits),
                                    corner(c).map(f32::to_bits),
                                    "leaf {leaf}: triangle {id} corner {c}"
                                );
                                for (k, &x) in p.iter().enumerate() {
                                    assert!(
                                        n.planes[k][i] <= x && x <= n.planes[3 + k][i],
                                        "leaf {leaf}"
                                    );
                                }
                            }
                        }
                    }
                }
            }
            assert!(seen.iter().all(|&s| s == 1), "leaf size {leaf}");
            assert!(
                packets.iter().all(|&s| s == 1),
                "leaf size {leaf}: packets shared"
            );
            // (Leaves of one packet are not split: then the slots stay as the SAH left them.
            // Eight-wide nodes over the 3,674-triangle bunny keep many of their slots empty
            // even so: a node whose children are all one-packet leaves has nothing to split.)
            assert!(
                leaf <= PACK as u32 || empty * 2 < slots,
                "leaf size {leaf}: {empty} of {slots} slots empty"
            );
        }
    }
}

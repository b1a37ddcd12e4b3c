//! Stack traversal of a [`Bvh`]: any-hit occlusion and closest hit.
//!
//! Each query is specialised at compile time for the ray's direction octant (the signs of
//! `1 / dir`), which picks the near and far slab of every box without a per-node branch, and
//! runs through `shlight_dispatch` (its AVX2 copy tests a node's eight boxes in one pass).

use super::{Bvh, COUNT_MASK, LEAF, Node, PACK, WIDTH};
use crate::ray::{BOX_FAR_SLACK, Hit, Prepared, Ray, TriHit};
use shlight_dispatch::Isa;

/// Traversal stack entries. Each level of the tree leaves at most `WIDTH − 1` entries on the
/// stack, so a tree of depth 32 or less never fills it (real meshes are far shallower: the
/// 200k-triangle dragon's tree has depth 7); should it fill, the query falls back to testing
/// every triangle (the same answer, slower) instead of failing.
const STACK: usize = 32 * (WIDTH - 1) + 1;

/// Slab test of all children of `n` against the segment `[t_min, t_max]` (inclusive, so a tie
/// with the best hit so far is still visited). Returns per child whether it is entered and
/// its entry distance. A NaN slab distance (origin exactly in the plane of a face, direction
/// parallel to it) is ignored: the ray lies in that slab's closure.
#[inline(always)]
fn test_node<const NX: bool, const NY: bool, const NZ: bool>(
    isa: Isa,
    n: &Node,
    p: &Prepared,
    t_min: f32,
    t_max: f32,
) -> (u32, [f32; WIDTH]) {
    test_node_signs(isa, n, p, [NX, NY, NZ], t_min, t_max)
}

/// [`test_node`] with the direction signs (`1 / dir < 0` per axis) known at run time only:
/// the near and far slab arrays of each axis are picked by reference (a conditional move of
/// an address, no arithmetic per lane), so the eight children are still tested in SIMD lanes.
#[inline(always)]
pub(super) fn test_node_signs(
    isa: Isa,
    n: &Node,
    p: &Prepared,
    neg: [bool; 3],
    t_min: f32,
    t_max: f32,
) -> (u32, [f32; WIDTH]) {
    let pick = |neg: bool, k: usize| {
        if neg {
            (&n.planes[3 + k], &n.planes[k])
        } else {
            (&n.planes[k], &n.planes[3 + k])
        }
    };
    let (nx, fx) = pick(neg[0], 0);
    let (ny, fy) = pick(neg[1], 1);
    let (nz, fz) = pick(neg[2], 2);
    slabs(isa, p, [nx, ny, nz], [fx, fy, fz], t_min, t_max)
}

/// The slab test of [`WIDTH`] boxes given their near and far planes per axis.
#[inline(always)]
fn slabs(
    isa: Isa,
    p: &Prepared,
    [nx, ny, nz]: [&[f32; WIDTH]; 3],
    [fx, fy, fz]: [&[f32; WIDTH]; 3],
    t_min: f32,
    t_max: f32,
) -> (u32, [f32; WIDTH]) {
    let [ox, oy, oz] = p.org;
    let [ix, iy, iz] = p.inv;
    let [jx, jy, jz] = p.inv_far;
    // A box reaching `t_max` only after rounding still counts (a hit just before the end of
    // the segment, or at the best hit's exact `t`, in a box whose entry rounds above).
    let t_far = t_max + BOX_FAR_SLACK * t_max.abs();
    let mut near = [0.0f32; WIDTH];
    let mut entered = [0u32; WIDTH];
    for i in 0..WIDTH {
        let x0 = (nx[i] - ox) * ix;
        let y0 = (ny[i] - oy) * iy;
        let z0 = (nz[i] - oz) * iz;
        let x1 = (fx[i] - ox) * jx;
        let y1 = (fy[i] - oy) * jy;
        let z1 = (fz[i] - oz) * jz;
        // `if a > acc { a } else { acc }` keeps `acc` when `a` is NaN.
        let mut tn = t_min;
        tn = if x0 > tn { x0 } else { tn };
        tn = if y0 > tn { y0 } else { tn };
        tn = if z0 > tn { z0 } else { tn };
        let mut tf = t_far;
        tf = if x1 < tf { x1 } else { tf };
        tf = if y1 < tf { y1 } else { tf };
        tf = if z1 < tf { z1 } else { tf };
        near[i] = tn;
        entered[i] = if tn <= tf + p.far_slack { u32::MAX } else { 0 };
    }
    (isa.sign_mask8(entered), near)
}

/// Bit `i` set when child `i` of `n` is a leaf (or an empty slot): the top bits ([`LEAF`]) of
/// its references.
#[inline(always)]
pub(super) fn leaf_mask(isa: Isa, n: &Node) -> u32 {
    isa.sign_mask8(n.child)
}

#[inline(always)]
pub(super) fn leaf_range(child: u32, count: u32) -> core::ops::Range<usize> {
    let start = (child & !LEAF) as usize;
    start..start + (count & COUNT_MASK) as usize
}

/// The children of `n` in the order a ray of direction octant `octant` (bit 0: `x < 0`,
/// bit 1: `y < 0`, bit 2: `z < 0`) meets them, precomputed at build time.
#[inline(always)]
pub(super) fn visit_order(n: &Node, octant: usize) -> [usize; WIDTH] {
    let bits = n.count[octant % WIDTH] >> 8;
    core::array::from_fn(|j| ((bits >> (3 * j)) & 7) as usize)
}

macro_rules! by_octant {
    ($f:ident, $isa:expr, $bvh:expr, $p:expr) => {
        match ($p.inv[0] < 0.0, $p.inv[1] < 0.0, $p.inv[2] < 0.0) {
            (false, false, false) => $f::<false, false, false>($isa, $bvh, $p),
            (false, false, true) => $f::<false, false, true>($isa, $bvh, $p),
            (false, true, false) => $f::<false, true, false>($isa, $bvh, $p),
            (false, true, true) => $f::<false, true, true>($isa, $bvh, $p),
            (true, false, false) => $f::<true, false, false>($isa, $bvh, $p),
            (true, false, true) => $f::<true, false, true>($isa, $bvh, $p),
            (true, true, false) => $f::<true, true, false>($isa, $bvh, $p),
            (true, true, true) => $f::<true, true, true>($isa, $bvh, $p),
        }
    };
}

pub(super) fn occluded(bvh: &Bvh, ray: &Ray) -> bool {
    let Some(p) = Prepared::new(ray) else {
        return false;
    };
    occluded_prepared(bvh, &p)
}

/// [`occluded`] for a prepared (valid) ray.
pub(super) fn occluded_prepared(bvh: &Bvh, p: &Prepared) -> bool {
    shlight_dispatch::run(
        #[inline(always)]
        |isa| by_octant!(occluded_in, isa, bvh, p),
    )
}

pub(super) fn closest_hit(bvh: &Bvh, ray: &Ray) -> Option<Hit> {
    let p = Prepared::new(ray)?;
    let (h, id) = closest_prepared(bvh, &p)?;
    Some(h.to_hit(id))
}

/// [`closest_hit`] for a prepared (valid) ray: the hit and its original triangle index.
pub(super) fn closest_prepared(bvh: &Bvh, p: &Prepared) -> Option<(TriHit, u32)> {
    shlight_dispatch::run(
        #[inline(always)]
        |isa| by_octant!(closest_in, isa, bvh, p),
    )
}

/// Whether a triangle of the packets `r` is hit inside the segment.
#[inline(always)]
pub(super) fn leaf_occluded(bvh: &Bvh, p: &Prepared, r: core::ops::Range<usize>) -> bool {
    let Some(packs) = bvh.packs.get(r) else {
        return false;
    };
    // Every packet of the leaf without early exit: fewer unpredictable branches.
    let mut any = false;
    for pack in packs {
        any |= p.intersect_pack(&pack.v).any_in_segment(p.t_min, p.t_max);
    }
    any
}

#[inline(always)]
fn occluded_in<const NX: bool, const NY: bool, const NZ: bool>(
    isa: Isa,
    bvh: &Bvh,
    p: &Prepared,
) -> bool {
    let mut stack = [0u32; STACK];
    let mut sp = 0usize;
    let mut cur = 0u32;
    loop {
        let Some(n) = bvh.nodes.get(cur as usize) else {
            return false;
        };
        let (hit, _) = test_node::<NX, NY, NZ>(isa, n, p, p.t_min, p.t_max);
        let leaves = leaf_mask(isa, n);
        let mut m = hit & leaves;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            // Inlined: with packets of eight, 9-12 % faster than the out-of-line call that
            // was faster with packets of four (dragon, probe alternated, BENCHMARKS.md).
            if leaf_occluded(bvh, p, leaf_range(n.child[i % WIDTH], n.count[i % WIDTH])) {
                return true;
            }
        }
        // Push the entered inner children without a branch per child: each child is written
        // to the next free slot, and the stack pointer only advances past the entered ones.
        let inner = hit & !leaves;
        let Some(slots) = stack.get_mut(sp..sp + WIDTH) else {
            return leaf_occluded(bvh, p, 0..bvh.packs.len());
        };
        let mut k = 0;
        for i in 0..WIDTH {
            slots[k % WIDTH] = n.child[i];
            k += ((inner >> i) & 1) as usize;
        }
        sp += k;
        if sp == 0 {
            return false;
        }
        sp -= 1;
        cur = stack[sp];
    }
}

/// Closest hit state: the best `t` so far, and the best hit with its original triangle
/// index.
pub(super) struct Best {
    pub t: f32,
    pub id: u32,
    pub hit: Option<(TriHit, u32)>,
}

impl Best {
    /// Tests the triangles of the packets `r`, keeping the smallest `t` (ties: lowest
    /// original index).
    #[inline(always)]
    pub(super) fn leaf(&mut self, bvh: &Bvh, p: &Prepared, r: core::ops::Range<usize>) {
        let (Some(packs), Some(ids)) = (bvh.packs.get(r.clone()), bvh.ids.get(r)) else {
            return;
        };
        for (pack, ids) in packs.iter().zip(ids) {
            let h = p.intersect_pack(&pack.v);
            let mut m = h.in_segment_closed(p.t_min, self.t);
            while m != 0 {
                let i = m.trailing_zeros() as usize % PACK;
                m &= m - 1;
                let (l, id) = (p.lane_hit(&pack.v, i), ids[i]);
                // A later lane may beat an earlier one of the same packet: `self.t` moves.
                if l.t < self.t || (l.t == self.t && id < self.id) {
                    self.t = l.t;
                    self.id = id;
                    self.hit = Some((l, id));
                }
            }
        }
    }

    /// Tests the leaves of node `n` in `mask` (entered, at entry distances `entry`), skipping
    /// those entered beyond the best hit so far. In child order: the answer does not depend
    /// on the order, up to the documented exception (a spurious hit outside its own box).
    #[inline(always)]
    pub(super) fn leaves(
        &mut self,
        bvh: &Bvh,
        p: &Prepared,
        n: &Node,
        mask: u32,
        entry: &[f32; WIDTH],
    ) {
        let mut m = mask;
        while m != 0 {
            let i = m.trailing_zeros() as usize % WIDTH;
            m &= m - 1;
            if entry[i] <= p.reach(self.t) {
                self.leaf(bvh, p, leaf_range(n.child[i], n.count[i]));
            }
        }
    }
}

#[inline(always)]
fn closest_in<const NX: bool, const NY: bool, const NZ: bool>(
    isa: Isa,
    bvh: &Bvh,
    p: &Prepared,
) -> Option<(TriHit, u32)> {
    // `id: 0` never wins a tie before the first hit, and `t < t_max` keeps the end open.
    let mut best = Best {
        t: p.t_max,
        id: 0,
        hit: None,
    };
    let mut stack = [(0u32, 0.0f32); STACK];
    let mut sp = 0usize;
    let mut cur = 0u32;
    'nodes: loop {
        let Some(n) = bvh.nodes.get(cur as usize) else {
            return best.hit;
        };
        let (hit, entry) = test_node::<NX, NY, NZ>(isa, n, p, p.t_min, best.t);
        let order = visit_order(
            n,
            usize::from(NX) | usize::from(NY) << 1 | usize::from(NZ) << 2,
        );
        let leaves = leaf_mask(isa, n);
        best.leaves(bvh, p, n, hit & leaves, &entry);
        // Inner children onto the stack far first, without a branch per child.
        let inner = hit & !leaves;
        let Some(slots) = stack.get_mut(sp..sp + WIDTH) else {
            let mut all = Best {
                t: p.t_max,
                id: 0,
                hit: None,
            };
            all.leaf(bvh, p, 0..bvh.packs.len());
            return all.hit;
        };
        let mut k = 0;
        for &i in order.iter().rev() {
            slots[k % WIDTH] = (n.child[i], entry[i]);
            k += ((inner >> i) & 1) as usize;
        }
        sp += k;
        // No hit changes `best` while popping.
        let reach = p.reach(best.t);
        while sp > 0 {
            sp -= 1;
            let (node, entry) = stack[sp];
            if entry <= reach {
                cur = node;
                continue 'nodes;
            }
        }
        return best.hit;
    }
}

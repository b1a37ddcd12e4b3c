//! Batch traversal: a stream of rays walked [`LANES`] at a time, interleaved.
//!
//! Each lane holds one ray's traversal state; every round advances each lane by one node, and
//! a lane whose ray is finished takes the next ray of the batch. The rays are independent, so
//! while one waits for a node or a triangle to arrive from memory the processor works on the
//! others: the latency of cache misses, which dominates single-ray traversal of a large tree,
//! overlaps — the more so as each lane, having picked its next node, asks for it ahead
//! (`shlight_dispatch::prefetch`) and then waits out the other lanes' turns. Each ray does
//! exactly the work (same boxes, same triangles, same order) and gets exactly the answer of
//! the single-ray traversal.

use super::traverse::{
    Best, closest_prepared, leaf_mask, leaf_occluded, leaf_range, occluded_prepared,
    test_node_signs, visit_order,
};
use super::{Bvh, WIDTH};
use crate::ray::{Hit, Prepared, Ray};
use shlight_dispatch::Isa;

/// Rays in flight per batch.
const LANES: usize = 8;

/// Stack entries per lane: enough for trees of depth 16 (the 200k-triangle dragon's has depth
/// 10); a lane that would overflow finishes its ray with the single-ray traversal (the same
/// answer).
const LANE_STACK: usize = 16 * (WIDTH - 1) + WIDTH;

#[inline(always)]
fn octant(p: &Prepared) -> usize {
    let [x, y, z] = signs(p);
    usize::from(x) | usize::from(y) << 1 | usize::from(z) << 2
}

#[inline(always)]
fn signs(p: &Prepared) -> [bool; 3] {
    [p.inv[0] < 0.0, p.inv[1] < 0.0, p.inv[2] < 0.0]
}

/// One ray in flight.
#[derive(Clone, Copy)]
struct Lane<E: Copy> {
    ray: Prepared,
    neg: [bool; 3],
    /// Direction octant (bit `k` set when axis `k` is negative).
    octant: usize,
    /// Index of the ray in the batch.
    index: usize,
    cur: u32,
    sp: usize,
    stack: [E; LANE_STACK],
}

/// Feeds the valid rays of a batch to lanes, answering invalid ones with `miss` at once.
struct Feed<'a, T> {
    rays: &'a [Ray],
    out: &'a mut [T],
    next: usize,
    miss: T,
}

impl<T: Copy> Feed<'_, T> {
    /// The next valid ray and its index.
    #[inline(always)]
    fn next(&mut self) -> Option<(Prepared, usize)> {
        while let Some(ray) = self.rays.get(self.next) {
            let i = self.next;
            self.next += 1;
            match Prepared::new(ray) {
                Some(p) => return Some((p, i)),
                None => {
                    if let Some(o) = self.out.get_mut(i) {
                        *o = self.miss;
                    }
                }
            }
        }
        None
    }

    fn answer(&mut self, i: usize, value: T) {
        if let Some(o) = self.out.get_mut(i) {
            *o = value;
        }
    }
}

/// Fills the lanes; returns the mask of those holding a ray.
fn fill<T: Copy, E: Copy>(
    feed: &mut Feed<'_, T>,
    lanes: &mut [Option<Lane<E>>; LANES],
    e: E,
) -> u32 {
    let mut active = 0;
    for (l, lane) in lanes.iter_mut().enumerate() {
        *lane = feed.next().map(|(ray, index)| Lane {
            ray,
            neg: signs(&ray),
            octant: octant(&ray),
            index,
            cur: 0,
            sp: 0,
            stack: [e; LANE_STACK],
        });
        active |= u32::from(lane.is_some()) << l;
    }
    active
}

/// Puts the next ray of the feed into `lane`; `false` when the feed is empty.
#[inline(always)]
fn refill<T: Copy, E: Copy>(feed: &mut Feed<'_, T>, lane: &mut Lane<E>) -> bool {
    match feed.next() {
        Some((ray, index)) => {
            lane.ray = ray;
            lane.neg = signs(&ray);
            lane.octant = octant(&ray);
            lane.index = index;
            lane.cur = 0;
            lane.sp = 0;
            true
        }
        None => false,
    }
}

pub(super) fn occluded_batch(bvh: &Bvh, rays: &[Ray], out: &mut [bool]) {
    shlight_dispatch::run(
        #[inline(always)]
        |isa| occluded_batch_body(isa, bvh, rays, out),
    );
}

#[inline(always)]
fn occluded_batch_body(isa: Isa, bvh: &Bvh, rays: &[Ray], out: &mut [bool]) {
    let n = rays.len().min(out.len());
    let (rays, out) = (&rays[..n], &mut out[..n]);
    let mut feed = Feed {
        rays,
        out,
        next: 0,
        miss: false,
    };
    let mut lanes: [Option<Lane<u32>>; LANES] = [None; LANES];
    let mut active = fill(&mut feed, &mut lanes, 0u32);
    while active != 0 {
        for (l, slot) in lanes.iter_mut().enumerate() {
            let Some(lane) = slot else {
                continue;
            };
            let Some(answer) = occluded_step(isa, bvh, lane) else {
                continue;
            };
            feed.answer(lane.index, answer);
            if !refill(&mut feed, lane) {
                *slot = None;
                active &= !(1 << l);
            }
        }
    }
}

/// Advances a lane by one node; `Some(occluded)` once its ray is answered.
#[inline(always)]
fn occluded_step(isa: Isa, bvh: &Bvh, lane: &mut Lane<u32>) -> Option<bool> {
    let p = &lane.ray;
    let n = bvh.nodes.get(lane.cur as usize)?;
    let (hit, _) = test_node_signs(n, p, lane.neg, p.t_min, p.t_max);
    let leaves = leaf_mask(n);
    let mut lm = hit & leaves;
    let mut found = false;
    while lm != 0 {
        let i = lm.trailing_zeros() as usize % WIDTH;
        lm &= lm - 1;
        found |= leaf_occluded(bvh, p, leaf_range(n.child[i], n.count[i]));
    }
    if found {
        return Some(true);
    }
    let inner = hit & !leaves;
    let sp = lane.sp;
    let Some(slots) = lane.stack.get_mut(sp..sp + WIDTH) else {
        return Some(occluded_prepared(bvh, p));
    };
    // The entered children to the front, written in one go; the stack pointer advances
    // past them only (popcounts of 0..16, a nibble each).
    slots.copy_from_slice(&isa.compact(inner, n.child));
    let sp = sp + ((0x4332_3221_3221_2110u64 >> (4 * (inner & 15))) & 15) as usize;
    if sp == 0 {
        return Some(false);
    }
    lane.sp = sp - 1;
    lane.cur = lane.stack[sp - 1];
    // The other lanes run before this one's next node is read: time for it to arrive.
    bvh.prefetch_node(lane.cur);
    None
}

pub(super) fn closest_hit_batch(bvh: &Bvh, rays: &[Ray], out: &mut [Option<Hit>]) {
    shlight_dispatch::run(
        #[inline(always)]
        |_| closest_hit_batch_body(bvh, rays, out),
    );
}

#[inline(always)]
fn closest_hit_batch_body(bvh: &Bvh, rays: &[Ray], out: &mut [Option<Hit>]) {
    let n = rays.len().min(out.len());
    let (rays, out) = (&rays[..n], &mut out[..n]);
    let mut feed = Feed {
        rays,
        out,
        next: 0,
        miss: None,
    };
    let mut lanes: [Option<Lane<(u32, f32)>>; LANES] = [None; LANES];
    let mut active = fill(&mut feed, &mut lanes, (0u32, 0.0f32));
    let fresh = |p: &Prepared| Best {
        t: p.t_max,
        id: 0,
        hit: None,
    };
    let mut best: [Best; LANES] = core::array::from_fn(|l| {
        lanes[l].as_ref().map_or(
            Best {
                t: 0.0,
                id: 0,
                hit: None,
            },
            |lane| fresh(&lane.ray),
        )
    });
    while active != 0 {
        for (l, slot) in lanes.iter_mut().enumerate() {
            let Some(lane) = slot else {
                continue;
            };
            let b = &mut best[l];
            if !closest_step(bvh, lane, b) {
                continue;
            }
            let hit = b.hit.map(|(h, id)| h.to_hit(id));
            feed.answer(lane.index, hit);
            if refill(&mut feed, lane) {
                *b = fresh(&lane.ray);
            } else {
                *slot = None;
                active &= !(1 << l);
            }
        }
    }
}

/// Advances a closest-hit lane by one node; `true` once its ray is answered (in `best`).
#[inline(always)]
fn closest_step(bvh: &Bvh, lane: &mut Lane<(u32, f32)>, best: &mut Best) -> bool {
    let p = &lane.ray;
    let Some(n) = bvh.nodes.get(lane.cur as usize) else {
        return true;
    };
    let (hit, entry) = test_node_signs(n, p, lane.neg, p.t_min, best.t);
    let order = visit_order(n, lane.octant);
    let leaves = leaf_mask(n);
    best.leaves(bvh, p, n, hit & leaves, &entry);
    // Inner children onto the stack far first, without a branch per child.
    let inner = hit & !leaves;
    let mut sp = lane.sp;
    let Some(slots) = lane.stack.get_mut(sp..sp + WIDTH) else {
        // Never for real trees (see `LANE_STACK`): answer this ray alone.
        best.hit = closest_prepared(bvh, p);
        return true;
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
        let (node, entry) = lane.stack[sp];
        if entry <= reach {
            lane.cur = node;
            lane.sp = sp;
            // As in `occluded_step`: the node has the other lanes' turns to arrive.
            bvh.prefetch_node(node);
            return false;
        }
    }
    true
}

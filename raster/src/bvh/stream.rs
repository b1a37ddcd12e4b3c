//! Batch traversal: a stream of rays walked [`LANES`] at a time, interleaved.
//!
//! Each lane holds one ray's traversal state; every round advances each lane by one node, and
//! a lane whose ray is finished takes the next ray of the batch. The rays are independent, so
//! while one waits for a node or a triangle to arrive from memory the processor works on the
//! others: the latency of cache misses, which dominates single-ray traversal of a large tree,
//! overlaps — the more so as each lane, having picked its next node, asks for it ahead
//! (`shlight_dispatch::prefetch`) and then waits out the other lanes' turns. Occlusion rounds
//! come in two phases on trees below [`DEFER_BYTES`] (see [`occluded_batch_rounds`]): every
//! lane's node test first, which only notes the leaves it enters, then all of those leaves'
//! tests in one loop. On larger trees an occlusion lane asks for the triangle packets of the
//! leaves it enters, as for its next node, and tests them at its next turn (see
//! [`occluded_step`]). Each ray tests the same boxes and triangles as in the single-ray
//! traversal (occlusion may test a few more before it stops) and gets exactly its answer.

use super::traverse::{
    Best, closest_prepared, leaf_mask, leaf_occluded, leaf_range, occluded_prepared,
    test_node_signs, visit_order,
};
use super::{Bvh, Node, WIDTH};
use crate::ray::{Hit, Prepared, Ray};
use shlight_dispatch::Isa;

/// Rays in flight per batch.
const LANES: usize = 8;

/// Stack entries per lane: enough for trees of depth 16 (the 200k-triangle dragon's has depth
/// 7); a lane that would overflow finishes its ray with the single-ray traversal (the same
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
    /// Occlusion: the leaves of node `pending_node` entered, to be tested at the lane's next
    /// turn (deferred) or in this round's leaf phase (rounds, which keep only the node).
    pending: u32,
    pending_node: u32,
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
            pending: 0,
            pending_node: 0,
            sp: 0,
            stack: [e; LANE_STACK],
        });
        active |= u32::from(lane.is_some()) << l;
    }
    active
}

/// The feed of a batch (`rays` answered into `out`, the shorter of the two deciding; `miss` for
/// invalid rays), its lanes filled with the first rays (stack entries `e`), and the mask of the
/// lanes holding one.
#[inline(always)]
fn start<'a, T: Copy, E: Copy>(
    rays: &'a [Ray],
    out: &'a mut [T],
    miss: T,
    e: E,
) -> (Feed<'a, T>, [Option<Lane<E>>; LANES], u32) {
    let n = rays.len().min(out.len());
    let mut feed = Feed {
        rays: &rays[..n],
        out: &mut out[..n],
        next: 0,
        miss,
    };
    let mut lanes = [None; LANES];
    let active = fill(&mut feed, &mut lanes, e);
    (feed, lanes, active)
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
            lane.pending = 0;
            lane.sp = 0;
            true
        }
        None => false,
    }
}

pub(super) fn occluded_batch(bvh: &Bvh, rays: &[Ray], out: &mut [bool]) {
    shlight_dispatch::run(
        #[inline(always)]
        |isa| {
            if bvh.memory_bytes() >= DEFER_BYTES {
                occluded_batch_deferred(isa, bvh, rays, out);
            } else {
                occluded_batch_rounds(isa, bvh, rays, out);
            }
        },
    );
}

// The leaf phase's mask holds eight bits per lane in a `u64`.
const _: () = assert!(LANES <= 8 && WIDTH <= 8);

/// The occlusion batch, in rounds of two phases. First every lane tests its node, pushes the
/// inner children it enters, picks (and asks for) its next node, and only notes the leaves it
/// entered: eight bits per lane in one mask, without a branch on how many. Then one loop tests
/// all the noted leaves of all the lanes, and the lanes whose ray is answered (a hit, or its
/// stack ran empty) take the next rays. Against testing each lane's leaves right after its
/// node test, in a loop of its own per lane (twelfth session, probe alternated): 1.01–1.06×
/// on the 202,520-triangle dragon (10.5 MiB tree), 1.10–1.18× on the 47,794-triangle one
/// (2.7 MiB), 1.11–1.13× on the bunny, though it runs 6 % more instructions (callgrind:
/// 1,530 per ray against 1,448; the simulated branch predictor misses 4.1 branches per ray
/// against 4.8, most of them those loops' exits). Occlusion is any hit, so a lane may still
/// test a leaf in the round it is answered; the answers are those of the single-ray query.
#[inline(always)]
fn occluded_batch_rounds(isa: Isa, bvh: &Bvh, rays: &[Ray], out: &mut [bool]) {
    let (mut feed, mut lanes, mut active) = start(rays, out, false, 0u32);
    while active != 0 {
        // Bit `8 l + i`: lane `l` entered leaf child `i` of its node `pending_node`.
        let mut leaves_entered = 0u64;
        // Lanes whose stack ran empty, and those a single-ray fallback found occluded.
        let (mut finished, mut alone) = (0u32, 0u32);
        for (l, slot) in lanes.iter_mut().enumerate() {
            let Some(lane) = slot else {
                continue;
            };
            let p = &lane.ray;
            let Some(node) = bvh.nodes.get(lane.cur as usize) else {
                finished |= 1 << l;
                continue;
            };
            let (hit, _) = test_node_signs(isa, node, p, lane.neg, p.t_min, p.t_max);
            let leaves = leaf_mask(isa, node);
            leaves_entered |= u64::from(hit & leaves) << (8 * l);
            lane.pending_node = lane.cur;
            let inner = hit & !leaves;
            let sp = lane.sp;
            let Some(slots) = lane.stack.get_mut(sp..sp + WIDTH) else {
                // Never for real trees (see `LANE_STACK`): this ray alone.
                alone |= u32::from(occluded_prepared(bvh, p)) << l;
                finished |= 1 << l;
                continue;
            };
            // The entered children to the front, written in one go; the stack pointer
            // advances past them only.
            let (packed, k) = isa.compact8(inner, node.child);
            slots.copy_from_slice(&packed);
            let sp = sp + k;
            if sp == 0 {
                finished |= 1 << l;
                continue;
            }
            lane.sp = sp - 1;
            lane.cur = lane.stack[sp - 1];
            // The other lanes run before this one's next node is read: time for it to arrive.
            bvh.prefetch_node(lane.cur);
        }
        let mut hits = alone;
        while leaves_entered != 0 {
            let b = leaves_entered.trailing_zeros() as usize;
            leaves_entered &= leaves_entered - 1;
            let (l, i) = ((b / 8) % LANES, b % 8 % WIDTH);
            if let Some(lane) = &lanes[l]
                && let Some(node) = bvh.nodes.get(lane.pending_node as usize)
                && leaf_occluded(bvh, &lane.ray, leaf_range(node.child[i], node.count[i]))
            {
                hits |= 1 << l;
            }
        }
        let mut answered = hits | finished;
        while answered != 0 {
            let l = answered.trailing_zeros() as usize % LANES;
            answered &= answered - 1;
            let Some(lane) = &mut lanes[l] else {
                continue;
            };
            feed.answer(lane.index, hits >> l & 1 != 0);
            if !refill(&mut feed, lane) {
                lanes[l] = None;
                active &= !(1 << l);
            }
        }
    }
}

/// Trees of at least this many bytes ([`Bvh::memory_bytes`]) get their occlusion leaf tests
/// deferred (see [`occluded_step`]) instead of tested in rounds. Measured with leaf packets of
/// eight (8 rays per vertex, probe binaries alternated, on a processor with 2 MiB of L2 cache
/// per core), against testing each lane's leaves right after its node test (before the
/// rounds): deferring ran 0.95× on the 202,520-triangle dragon (10.5 MiB tree), 0.95× and
/// 1.01× on trees over the first quarter and half of the 871,291-triangle one's triangles
/// (11.7 and 24.0 MiB), 1.10× on all of it (47 MiB); the rounds ran 1.01–1.06× on the first
/// and 0.92–0.95× deferring on the last (twelfth session). (With packets of four deferring
/// already paid from about 6 MiB.)
const DEFER_BYTES: usize = 24 << 20;

#[inline(always)]
fn occluded_batch_deferred(isa: Isa, bvh: &Bvh, rays: &[Ray], out: &mut [bool]) {
    let (mut feed, mut lanes, mut active) = start(rays, out, false, 0u32);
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

/// Whether a triangle of the leaves of `n` in `mask` is hit (each tested: fewer
/// unpredictable branches than stopping at the first).
#[inline(always)]
fn leaves_occluded(bvh: &Bvh, p: &Prepared, n: &Node, mut mask: u32) -> bool {
    let mut found = false;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize % WIDTH;
        mask &= mask - 1;
        found |= leaf_occluded(bvh, p, leaf_range(n.child[i], n.count[i]));
    }
    found
}

/// Advances a lane by one node; `Some(occluded)` once its ray is answered. The leaves the
/// node's test enters are not tested now: their packets are prefetched, and they are tested
/// at the lane's next turn, before its next node (whose box test runs meanwhile, wasted if
/// one of them is hit). Occlusion is any hit, so the answer does not depend on the
/// order; a stack run empty leaves one more turn for the deferred leaves (`cur` is then
/// `u32::MAX`).
#[inline(always)]
fn occluded_step(isa: Isa, bvh: &Bvh, lane: &mut Lane<u32>) -> Option<bool> {
    let p = &lane.ray;
    if lane.pending != 0 {
        let lm = lane.pending;
        lane.pending = 0;
        if let Some(n) = bvh.nodes.get(lane.pending_node as usize)
            && leaves_occluded(bvh, p, n, lm)
        {
            return Some(true);
        }
    }
    // No node (`u32::MAX`) once the stack ran empty and the deferred leaves are tested.
    let Some(n) = bvh.nodes.get(lane.cur as usize) else {
        return Some(false);
    };
    let (hit, _) = test_node_signs(isa, n, p, lane.neg, p.t_min, p.t_max);
    let leaves = leaf_mask(isa, n);
    let lm = hit & leaves;
    if lm != 0 {
        lane.pending = lm;
        lane.pending_node = lane.cur;
        let mut m = lm;
        while m != 0 {
            let i = m.trailing_zeros() as usize % WIDTH;
            m &= m - 1;
            bvh.prefetch_packs(leaf_range(n.child[i], n.count[i]));
        }
    }
    let inner = hit & !leaves;
    let sp = lane.sp;
    let Some(slots) = lane.stack.get_mut(sp..sp + WIDTH) else {
        return Some(occluded_prepared(bvh, p));
    };
    // The entered children to the front, written in one go; the stack pointer advances past
    // them only.
    let (packed, k) = isa.compact8(inner, n.child);
    slots.copy_from_slice(&packed);
    let sp = sp + k;
    if sp == 0 {
        lane.cur = u32::MAX;
        return if lane.pending == 0 { Some(false) } else { None };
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
        |isa| closest_hit_batch_body(isa, bvh, rays, out),
    );
}

#[inline(always)]
fn closest_hit_batch_body(isa: Isa, bvh: &Bvh, rays: &[Ray], out: &mut [Option<Hit>]) {
    let (mut feed, mut lanes, mut active) = start(rays, out, None, (0u32, 0.0f32));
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
            if !closest_step(isa, bvh, lane, b) {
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
fn closest_step(isa: Isa, bvh: &Bvh, lane: &mut Lane<(u32, f32)>, best: &mut Best) -> bool {
    let p = &lane.ray;
    let Some(n) = bvh.nodes.get(lane.cur as usize) else {
        return true;
    };
    let (hit, entry) = test_node_signs(isa, n, p, lane.neg, p.t_min, best.t);
    let order = visit_order(n, lane.octant);
    let leaves = leaf_mask(isa, n);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ray::{RayCaster, spawn_ray};
    use alloc::vec;
    use alloc::vec::Vec;
    use shlight_core::Vec3;
    use shlight_core::sampling::{Pcg32, uniform_sphere};

    /// Occlusion batches, in rounds and deferred, through both compiled copies (the AVX2 one
    /// where the CPU has it) and in batches of several lengths (1 to all), answer exactly as
    /// single rays: spawned rays from every bunny vertex (about half occluded), rays from
    /// outside, degenerate and invalid ones. Tolerance: none.
    #[test]
    fn deferred_and_round_occlusion_batches_match_single_rays() {
        let bunny = crate::Mesh::bunny();
        let bvh = Bvh::new(&bunny);
        let scale = bvh.offset_scale();
        let mut rng = Pcg32::from_seed(7);
        let mut rays = Vec::new();
        for (&p, &n) in bunny.positions().iter().zip(bunny.normals()) {
            for _ in 0..3 {
                let d = uniform_sphere(rng.next_f32(), rng.next_f32());
                rays.push(spawn_ray(p, n, d, scale));
            }
        }
        let c = bvh.bounds().map_or(Vec3::ZERO, |b| b.center());
        for _ in 0..500 {
            let d = uniform_sphere(rng.next_f32(), rng.next_f32());
            rays.push(Ray::new(c + d * 0.3, -d));
        }
        rays.push(Ray::new(c, Vec3::ZERO));
        rays.push(Ray::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X));
        let want: Vec<bool> = rays.iter().map(|r| bvh.occluded(r)).collect();
        assert!(want.iter().filter(|&&o| o).count() > rays.len() / 4);
        for chunk in [rays.len(), 1, 3, 8, 9, 17, 256] {
            for isa in [Some(Isa::BASELINE), None] {
                let (mut deferred, mut rounds) = (vec![false; rays.len()], vec![true; rays.len()]);
                for (r, (g0, g1)) in rays
                    .chunks(chunk)
                    .zip(deferred.chunks_mut(chunk).zip(rounds.chunks_mut(chunk)))
                {
                    match isa {
                        Some(isa) => {
                            occluded_batch_deferred(isa, &bvh, r, g0);
                            occluded_batch_rounds(isa, &bvh, r, g1);
                        }
                        None => shlight_dispatch::run(
                            #[inline(always)]
                            |isa| {
                                occluded_batch_deferred(isa, &bvh, r, g0);
                                occluded_batch_rounds(isa, &bvh, r, g1);
                            },
                        ),
                    }
                }
                assert_eq!(deferred, want, "deferred, batches of {chunk}, {isa:?}");
                assert_eq!(rounds, want, "rounds, batches of {chunk}, {isa:?}");
            }
        }
    }
}

//! A bounding volume hierarchy over a mesh's triangles, for occlusion and closest-hit rays.
//!
//! [`Bvh`] is built top-down as a binary tree with the **binned surface area heuristic** (SAH;
//! 16 bins per axis over the triangle box centres, all three axes tried), then collapsed into
//! an **8-wide** tree (each node takes the largest-area grandchildren until it has eight
//! children; a node whose children are all leaves gives its free slots to halves of its
//! largest leaves of more than one packet, split at a packet boundary, whose halves are then
//! culled by their own boxes) and flattened depth-first into one array of 256-byte nodes that
//! hold their children's boxes in structure-of-arrays form, so one node fetch decides which of
//! eight children a ray enters with eight-lane arithmetic (one pass of 256-bit AVX2
//! instructions; two of SSE2 on the baseline). A leaf's triangles are stored inline, in
//! **packets of eight** whose corners are laid out in structure-of-arrays form (288 bytes per
//! packet, NaN padding, no index indirection), and a ray tests a whole packet at once with
//! eight-lane arithmetic (as for the nodes); the SAH counts a leaf's cost in packets, so
//! leaves fill up to eight triangles where that pays. The 200k-triangle dragon's tree has
//! 7,809 nodes (depth 6) and about 28,300 packets holding 7.2 triangles each (10.5 MiB in
//! all, ids included; with packets of four it had 12,152 nodes and 11.2 MiB).
//!
//! - **Deterministic**: the build is sequential and uses no hashing or randomness: the same
//!   input gives the same tree, bit for bit, on every run and platform.
//! - **Queries** ([`RayCaster`]): any-hit occlusion that stops at the first hit found, and
//!   closest hit with barycentrics: a node's entered leaves are tested first (in child
//!   order), then its inner children are visited nearest first, in an order stored per node
//!   for each of the eight direction octants (by the projection of the child box centres on
//!   the octant's diagonal), and leaves and subtrees beyond the best hit are skipped. Both
//!   use the watertight triangle test of [`crate::ray`], so they give the same answers as
//!   [`BruteForce`](crate::ray::BruteForce): the same occlusion, the same closest `t` and
//!   triangle (ties at exactly equal `t` go to the lower triangle index), up to the one
//!   exception under *Robust boxes* below (checked by the `rays` fuzz target, `fuzz/`).
//!   Single-ray queries are specialised per direction octant at compile time and run through
//!   a copy compiled for AVX2 where the processor has it (`shlight_dispatch`; the same
//!   operations, so the same bits).
//! - **Batches** ([`RayCaster::occluded_batch`], [`RayCaster::closest_hit_batch`]): the rays
//!   are traced eight at a time, interleaved node by node, so that the cache misses of
//!   different rays overlap, by the AVX2 copy where there is one; an occlusion round tests
//!   every lane's node first and then all the leaves they entered in one loop (fewer
//!   mispredicted branches than a loop per lane), and on a tree of 24 MiB or more an occlusion
//!   ray's entered leaves are instead only asked for (prefetched) when it meets them and
//!   tested at its next turn. The answers are those of the single-ray queries, bit for bit. On
//!   a tree much larger than the processor's L2 cache (the 200k-triangle dragon: 10.5 MiB)
//!   this measured 1.6–1.7× the single-ray rate for occlusion and 1.2× for closest hit
//!   (BENCHMARKS.md); prefer it whenever several rays are at hand
//!   (e.g. all the rays of one vertex).
//! - **Robust boxes**: the slab test enlarges the far distance by `2γ(3)` (Ize 2013) — and,
//!   for a segment starting behind its origin (`t_min < 0`), by `4γ(3)·|t_min|` more, since
//!   the relative slack shrinks negative distances — boxes are padded by `2⁻²⁰` of
//!   [`Bvh::offset_scale`], a ray lying exactly in a box face counts as inside, and boxes are
//!   pruned against the segment's end or the best hit only beyond `2γ(3)` of it (so a hit
//!   at exactly the best `t`, a tie, is still found). No triangle is culled by rounding whose
//!   hit the triangle test puts inside the triangle's padded box. The one difference from
//!   [`BruteForce`](crate::ray::BruteForce): where the `f32` triangle test's own rounding puts
//!   a hit outside the triangle's padded box — coordinates of very different magnitudes,
//!   e.g. a sliver 10⁵ times longer than the ray's distance to it, whose `t` is then wrong by
//!   order 1 — the BVH may cull the box and not report that (spurious) hit; whether it does
//!   depends on where the traversal meets the box (the `rays` fuzz target allows a
//!   difference only for hits more than half the padding outside the box).
//! - **Bounded depth**: below depth 32 the split is the SAH one; deeper (only for adversarial
//!   inputs) nodes are halved by count, so the depth is at most 64 binary levels; traversal
//!   uses fixed stacks and no allocation (a stack that would overflow, which no real mesh
//!   comes near, falls back to testing every triangle: slower, same answer).
//! - **`no_std` + `alloc`**: builds for `wasm32-unknown-unknown`; queries allocate nothing and
//!   take `&self`, so one tree serves many threads.
//!
//! ```
//! use shlight_raster::bvh::Bvh;
//! use shlight_raster::ray::{Ray, RayCaster, spawn_ray};
//! use shlight_raster::{Mesh, Vec3};
//! let bunny = Mesh::bunny();
//! let bvh = Bvh::new(&bunny);
//! // A ray from above the bunny straight down hits it.
//! let top = bunny.bounds().max + Vec3::Y;
//! let centre = bunny.bounds().center();
//! let down = Ray::new(Vec3::new(centre.x, top.y, centre.z), -Vec3::Y);
//! let hit = bvh.closest_hit(&down).unwrap();
//! assert!(hit.t > 1.0);
//! // A ray leaving the top of the bunny upward, spawned off its surface, escapes.
//! let p = down.at(hit.t);
//! let up = spawn_ray(p, Vec3::Y, Vec3::Y, bvh.offset_scale());
//! assert!(!bvh.occluded(&up));
//! ```

mod build;
mod stream;
mod traverse;

use crate::Aabb;
use crate::Mesh;
use crate::ray::{Hit, Ray, RayCaster};
use alloc::vec::Vec;
use shlight_core::Vec3;

/// How [`Bvh::with_options`] builds the tree. Plain data; start from [`Default`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhOptions {
    /// Most triangles in a leaf; clamped to `1..=`[`BvhOptions::MAX_LEAF_SIZE`]. Default 8
    /// (one packet of eight).
    pub max_leaf_size: u32,
    /// Cost of visiting a node relative to testing one packet of eight triangles, for the
    /// SAH. Default `1.0`;
    /// non-finite or negative values are replaced by the default.
    pub traversal_cost: f32,
}

impl BvhOptions {
    /// The largest accepted [`BvhOptions::max_leaf_size`].
    pub const MAX_LEAF_SIZE: u32 = 16;

    /// The defaults: leaves of at most 8 triangles, traversal cost 1.
    pub const DEFAULT: Self = Self {
        max_leaf_size: 8,
        traversal_cost: 1.0,
    };
}

impl Default for BvhOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The most triangles a [`Bvh`] indexes: `2³¹ − 1` (child references keep one bit for "leaf").
pub const MAX_TRIANGLES: usize = (1 << 31) - 1;

/// A child reference with this bit set is a leaf: the low bits are its first triangle packet
/// ([`TriPack`]) and the node's `count` the number of packets.
pub(crate) const LEAF: u32 = 1 << 31;

/// Children per flattened node: eight, the lanes of [`shlight_dispatch::Isa::sign_mask8`] and
/// [`shlight_dispatch::Isa::compact8`], which the node test and the batch push use.
pub(crate) const WIDTH: usize = 8;

/// The low byte of a node's `count` entries holds the child's packet count.
pub(crate) const COUNT_MASK: u32 = 0xFF;

/// A flattened inner node of [`WIDTH`] children (256 bytes): their boxes (`[plane][child]`),
/// and per child a reference (inner-node index, or [`LEAF`] | first packet; the leaf mask is
/// the references' top bits) and a packet count (low byte of `count`; 0 for an inner child).
/// Bits 8–31 of `count[o]` hold the visiting order for direction octant `o` (eight 3-bit
/// child indices, nearest first). Unused slots are empty leaves with an inverted box, which
/// no ray enters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Node {
    /// The children's box minima per axis (`planes[k]`, axis `k`), then their maxima
    /// (`planes[3 + k]`).
    pub planes: [[f32; WIDTH]; 6],
    pub child: [u32; WIDTH],
    pub count: [u32; WIDTH],
}

/// Triangles per leaf packet ([`TriPack`]).
pub(crate) const PACK: usize = crate::ray::PACK_LANES;

/// Up to [`PACK`] triangles of a leaf, their corners in structure-of-arrays form
/// (`[corner][axis][lane]`, 288 bytes), so that one ray tests them all at once
/// ([`Prepared::intersect_pack`](crate::ray::Prepared::intersect_pack)). Lanes past the end of
/// a leaf are padding: NaN corners, which never hit.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct TriPack {
    pub v: crate::ray::PackCorners,
}

impl PartialEq for TriPack {
    /// Bitwise, so that NaN padding equals itself.
    fn eq(&self, o: &Self) -> bool {
        let bits = |p: &Self| p.v.map(|c| c.map(|a| a.map(f32::to_bits)));
        bits(self) == bits(o)
    }
}

/// A bounding volume hierarchy over triangles; see the [module docs](self).
///
/// Build it once per mesh ([`Bvh::new`]); it owns a copy of the triangles and answers
/// [`RayCaster`] queries. The tree of a validated [`Mesh`] has at least one triangle; a tree
/// built by [`Bvh::from_triangles`] from nothing usable is empty and misses every ray.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Inner nodes; node 0 is the root (always present).
    nodes: Vec<Node>,
    /// The leaves' triangles in packets of [`PACK`], in leaf order.
    packs: Vec<TriPack>,
    /// Original triangle index of each lane of `packs` (`u32::MAX` for padding).
    ids: Vec<[u32; PACK]>,
    /// Number of triangles indexed.
    triangles: usize,
    /// Bounds of all indexed triangles (`None` when empty).
    bounds: Option<Aabb>,
    /// Number of node levels on the longest root-to-leaf path.
    depth: u32,
}

impl Bvh {
    /// The tree over `mesh`'s triangles, with [`BvhOptions::DEFAULT`]. Triangle indices in
    /// hits are indices into [`Mesh::triangles`].
    ///
    /// Cost: `O(n log n)` for `n` triangles (about 0.25 s for the 200k-triangle dragon, single
    /// threaded).
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::with_options(mesh, &BvhOptions::DEFAULT)
    }

    /// The tree over `mesh`'s triangles, built with `options`.
    #[must_use]
    pub fn with_options(mesh: &Mesh, options: &BvhOptions) -> Self {
        Self::from_triangles(mesh.positions(), mesh.triangles(), options)
    }

    /// The tree over `triangles` (indices into `positions`; hits report indices into this
    /// list). As for [`BruteForce::from_triangles`](crate::ray::BruteForce::from_triangles), a
    /// triangle with an index out of range or a non-finite corner is skipped, zero-area ones
    /// are kept (and never hit), and entries past [`MAX_TRIANGLES`] are ignored. Nothing
    /// usable gives an empty tree that misses every ray.
    #[must_use]
    pub fn from_triangles(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        options: &BvhOptions,
    ) -> Self {
        build::build(positions, triangles, options)
    }

    /// Number of triangles indexed.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles
    }

    /// Number of inner nodes (each 256 bytes; the leaves' triangle packets come on top, see
    /// [`Bvh::memory_bytes`]).
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Levels of inner nodes on the longest root-to-leaf path (1 for a tree whose root holds
    /// leaves only; at most 64).
    #[must_use]
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// Bounding box of the indexed triangles, `None` for an empty tree.
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        self.bounds
    }

    /// [`offset_scale`](crate::ray::offset_scale) of [`Bvh::bounds`], for
    /// [`spawn_ray`](crate::ray::spawn_ray); `0` for an empty tree.
    #[must_use]
    pub fn offset_scale(&self) -> f32 {
        self.bounds.map_or(0.0, |b| crate::ray::offset_scale(&b))
    }

    /// Approximate heap memory held, in bytes.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node>()
            + self.packs.len() * size_of::<TriPack>()
            + self.ids.len() * size_of::<[u32; PACK]>()
    }
}

impl RayCaster for Bvh {
    /// Any-hit: `true` as soon as one triangle is found in the segment. An invalid ray
    /// ([`Ray::is_valid`]) or an empty tree gives `false`.
    #[inline]
    fn occluded(&self, ray: &Ray) -> bool {
        traverse::occluded(self, ray)
    }

    /// The nearest hit, exactly as [`BruteForce`](crate::ray::BruteForce) finds it. An invalid
    /// ray or an empty tree gives `None`.
    #[inline]
    fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        traverse::closest_hit(self, ray)
    }

    /// Traces the rays 8 at a time, interleaved, in rounds of node tests then leaf tests, or
    /// deferring leaf tests on large trees (see the [module docs](self)); the same answers as
    /// [`Bvh::occluded`](RayCaster::occluded) ray by ray.
    fn occluded_batch(&self, rays: &[Ray], out: &mut [bool]) {
        stream::occluded_batch(self, rays, out);
    }

    /// Traces the rays 8 at a time, interleaved; the same answers as
    /// [`Bvh::closest_hit`](RayCaster::closest_hit) ray by ray.
    fn closest_hit_batch(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        stream::closest_hit_batch(self, rays, out);
    }
}

impl Bvh {
    /// Asks for the triangle packets `r` ahead of reading them (a cache hint: nothing for a
    /// range out of bounds).
    #[inline(always)]
    pub(crate) fn prefetch_packs(&self, r: core::ops::Range<usize>) {
        if let Some(ps) = self.packs.get(r) {
            for p in ps {
                shlight_dispatch::prefetch(p);
            }
        }
    }

    /// Asks for node `i` ahead of reading it (a cache hint: nothing for an index out of range).
    #[inline(always)]
    pub(crate) fn prefetch_node(&self, i: u32) {
        if let Some(n) = self.nodes.get(i as usize) {
            shlight_dispatch::prefetch(n);
        }
    }
}

//! Rays, hits and the [`RayCaster`] interface that the transfer precompute traces against.
//!
//! Implemented by the BVH ([`crate::bvh::Bvh`]) and by [`BruteForce`], the slow
//! obviously-right reference that tests every triangle; any implementation must give the same
//! answers as the brute force.
//!
//! Conventions: `dir` need not be unit length, `t` is measured in units of `dir` (the hit point
//! is `origin + t · dir`), a ray hits a triangle when `t_min < t < t_max` (both ends open), from
//! either side (no back-face culling). Barycentrics: the hit point is
//! `(1 − u − v) · a + u · b + v · c` for triangle `[a, b, c]`.
//!
//! ## The triangle test
//! Every caster in this crate uses the same **watertight** ray–triangle test (S. Woop,
//! C. Benthin, I. Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013): the triangle
//! is translated to the ray origin and sheared so that the ray becomes the `+z` axis; the
//! three 2D edge functions are evaluated from the transformed *vertices* (never from
//! precomputed edges), and recomputed in `f64` when one is exactly zero. An edge shared by two
//! triangles gives each of them the same edge-function value with opposite signs, bit for bit,
//! so a ray through the edge (or a shared vertex) can never pass between them: edges and
//! vertices are *inclusive*, a ray exactly through a shared edge hits both triangles, and
//! [`RayCaster::closest_hit`] reports exactly one of them (the smaller `t`, then the lower
//! index). A ray in the plane of a triangle (edge-on) does not hit it.
//!
//! ## Bad input
//! A ray that is not [`Ray::is_valid`] (a NaN or infinite origin or direction component, a zero
//! or subnormal direction, `t_min ≥ t_max` or a NaN bound) **misses everything**: every caster
//! here answers `occluded = false` and `closest_hit = None`. Nothing panics.
//!
//! ## Self-intersection
//! A ray leaving a surface point must not hit the surface it starts on because of rounding
//! ("shadow acne"). [`spawn_ray`] offsets the origin along the surface normal, toward the side
//! the ray goes, by [`SPAWN_OFFSET`] times a length derived from the mesh's bounding box
//! ([`offset_scale`]), so the same mesh at any scale gives the same answers.

use crate::Aabb;
use crate::Mesh;
use alloc::vec::Vec;
use shlight_core::Vec3;

/// A ray segment `origin + t · dir`, `t_min < t < t_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction (any non-zero length; `t` is in units of it).
    pub dir: Vec3,
    /// Lower bound of the segment (exclusive).
    pub t_min: f32,
    /// Upper bound of the segment (exclusive); `f32::INFINITY` for an unbounded ray.
    pub t_max: f32,
}

impl Ray {
    /// An unbounded ray `t ∈ (0, ∞)`.
    #[inline]
    #[must_use]
    pub const fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir,
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    /// The segment `t_min < t < t_max` of the ray `origin + t · dir`.
    #[inline]
    #[must_use]
    pub const fn segment(origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Self {
        Self {
            origin,
            dir,
            t_min,
            t_max,
        }
    }

    /// The point `origin + t · dir`.
    #[inline]
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }

    /// Whether the ray can hit anything: finite origin and direction, a direction whose
    /// largest component is at least `f32::MIN_POSITIVE` in magnitude (zero and subnormal
    /// directions are invalid), and `t_min < t_max` (so neither bound is NaN; `t_max` may be
    /// `+∞`, `t_min` may be negative or `−∞`). Every caster in this crate answers "miss" for an
    /// invalid ray.
    ///
    /// ```
    /// use shlight_raster::ray::Ray;
    /// use shlight_raster::Vec3;
    /// assert!(Ray::new(Vec3::ZERO, Vec3::X).is_valid());
    /// assert!(!Ray::new(Vec3::ZERO, Vec3::ZERO).is_valid());
    /// assert!(!Ray::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X).is_valid());
    /// assert!(!Ray::segment(Vec3::ZERO, Vec3::X, 1.0, 1.0).is_valid());
    /// ```
    #[inline(always)]
    #[must_use]
    pub fn is_valid(&self) -> bool {
        let d = self.dir;
        let largest = d.x.abs().max(d.y.abs()).max(d.z.abs());
        self.origin.is_finite()
            && d.is_finite()
            && largest >= f32::MIN_POSITIVE
            && self.t_min < self.t_max
    }
}

/// The nearest intersection of a ray with a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit point.
    pub t: f32,
    /// Index of the triangle hit (into the mesh's triangle list).
    pub triangle: u32,
    /// Barycentric weight of the triangle's second vertex.
    pub u: f32,
    /// Barycentric weight of the triangle's third vertex.
    pub v: f32,
}

/// Occlusion and closest-hit queries against a fixed set of triangles.
pub trait RayCaster {
    /// `true` when any triangle intersects the segment (any-hit, may stop at the first found).
    fn occluded(&self, ray: &Ray) -> bool;

    /// The intersection with the smallest `t` in the segment, if any. Ties between triangles at
    /// exactly the same `t` resolve to the lowest triangle index, so the answer is deterministic.
    fn closest_hit(&self, ray: &Ray) -> Option<Hit>;

    /// [`RayCaster::occluded`] for each ray of `rays`, written to `out`: the first
    /// `min(rays.len(), out.len())` entries are answered, the rest of `out` is untouched. The
    /// same answers as one call per ray (the default does exactly that); an implementation may
    /// trace rays together, which pays off when consecutive rays are coherent, e.g. several
    /// rays leaving one surface point ([`crate::bvh::Bvh`] traces packets of 8).
    fn occluded_batch(&self, rays: &[Ray], out: &mut [bool]) {
        for (ray, o) in rays.iter().zip(out.iter_mut()) {
            *o = self.occluded(ray);
        }
    }

    /// [`RayCaster::closest_hit`] for each ray of `rays`, written to `out`, as
    /// [`RayCaster::occluded_batch`] does for occlusion.
    fn closest_hit_batch(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        for (ray, o) in rays.iter().zip(out.iter_mut()) {
            *o = self.closest_hit(ray);
        }
    }
}

/// The relative self-intersection offset of [`spawn_ray`]: `1e-5` of [`offset_scale`].
///
/// Rounding in the triangle test and in the stored positions is a few `f32` ulps of the
/// largest coordinate, about `1e-7` of the scale: the offset is a hundred times that. It is
/// also far below the features of real meshes (the median edge of the 100k-vertex dragon is
/// `3.5e-3` of its diagonal, its shortest `7e-5`), so the offset does not step over real
/// geometry.
pub const SPAWN_OFFSET: f32 = 1e-5;

/// The length that self-intersection offsets are relative to, for a mesh with bounding box
/// `bounds`: the larger of the box diagonal and the largest coordinate magnitude of its
/// corners (rounding of a position is relative to its magnitude, so a mesh far from the origin
/// needs a larger offset than its size alone says). Scales exactly with the mesh: scaling the
/// positions by `s` scales this by `s` (up to `f32` rounding). Non-finite corners give a
/// non-finite or NaN result (a validated [`Mesh`] has finite ones).
#[must_use]
pub fn offset_scale(bounds: &Aabb) -> f32 {
    let largest = [bounds.min, bounds.max]
        .iter()
        .flat_map(|p| [p.x.abs(), p.y.abs(), p.z.abs()])
        .fold(0.0f32, f32::max);
    (bounds.diagonal() as f32).max(largest)
}

/// A ray leaving the surface point `point` in direction `dir`, with its origin offset against
/// self-intersection: moved by `SPAWN_OFFSET · scale` along the unit `normal`, to the side of
/// the surface that `dir` points to (`+normal` when `dir · normal ≥ 0`, else `−normal`). The
/// segment is `(0, ∞)`.
///
/// `normal` need not be unit length (it is normalised); the geometric normal of the triangle,
/// or at a vertex the vertex normal, both work. `scale` is [`offset_scale`] of the mesh's
/// bounding box ([`crate::bvh::Bvh::offset_scale`] gives it), so the same mesh scaled by any
/// factor gives the same answers.
///
/// Bad input: a zero, NaN or infinite `normal` or a NaN/negative `scale` leaves the origin
/// where it is (no offset); a bad `point` or `dir` gives an invalid ray
/// ([`Ray::is_valid`] is false), which misses everything.
///
/// ```
/// use shlight_raster::ray::{SPAWN_OFFSET, spawn_ray};
/// use shlight_raster::Vec3;
/// let r = spawn_ray(Vec3::ZERO, Vec3::Z, Vec3::new(1.0, 0.0, -1.0), 10.0);
/// assert_eq!(r.origin, Vec3::new(0.0, 0.0, -SPAWN_OFFSET * 10.0));
/// ```
#[must_use]
pub fn spawn_ray(point: Vec3, normal: Vec3, dir: Vec3, scale: f32) -> Ray {
    let offset = SPAWN_OFFSET * scale;
    let n = match normal.try_normalize() {
        Some(n) if offset >= 0.0 && offset.is_finite() => n,
        _ => return Ray::new(point, dir),
    };
    let side = if n.dot(dir) < 0.0 { -offset } else { offset };
    Ray::new(point + n * side, dir)
}

/// `γ(3) = 3ε / (1 − 3ε)` with `ε = 2⁻²⁴`: the relative rounding bound of three `f32`
/// operations (Pharr, Jakob, Humphreys, *PBR* 3rd ed., §3.9).
const GAMMA3: f32 = 3.0 * (f32::EPSILON * 0.5) / (1.0 - 3.0 * (f32::EPSILON * 0.5));

/// The slab test's far distances are enlarged by `2 γ(3)` of their magnitude, so rounding can
/// never make a box that a ray touches look missed (T. Ize, "Robust BVH Ray Traversal",
/// JCGT 2(2), 2013). The factor is folded into the reciprocal direction used for the far
/// slabs: `(b − o) · (inv · (1 + 2γ(3)))` rounds four times, `(1 + 2γ(3))(1 − ε/2)⁴ > 1`, so the
/// computed far distance of a box in front of the origin is never below the exact one.
pub(crate) const BOX_FAR_SLACK: f32 = 2.0 * GAMMA3;

/// For a segment that starts before the origin (`t_min < 0`) the relative slack above works
/// the wrong way for boxes behind the origin (it moves a negative far distance further from
/// zero), so the slab test also allows `near ≤ far + 4γ(3)·|t_min|`: the far distances that
/// matter then lie in `[t_min, 0)`, where a relative error of `γ(3)` in the near and the far
/// distance and the `2γ(3)` shrinking stay below that. `0` for `t_min ≥ 0` (the usual rays:
/// the test is then the plain one).
pub(crate) const BOX_BEHIND_SLACK: f32 = 4.0 * GAMMA3;

/// A valid ray, precomputed for the watertight triangle test and the slab test.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prepared {
    /// Ray origin.
    pub org: [f32; 3],
    /// `1 / dir` per axis (`±∞` for a zero component, by its sign).
    pub inv: [f32; 3],
    /// `inv · (1 + 2γ(3))`, for the far slabs: see [`BOX_FAR_SLACK`].
    pub inv_far: [f32; 3],
    /// The axis permutation `[kx, ky, kz]`: `kz` is the largest `|dir|` component; `kx`, `ky`
    /// follow it cyclically, swapped when `dir[kz] < 0` to keep the winding.
    pub k: [usize; 3],
    /// Shear `[dir[kx] / dir[kz], dir[ky] / dir[kz], 1 / dir[kz]]`.
    pub shear: [f32; 3],
    /// `BOX_BEHIND_SLACK · |t_min|` when `t_min < 0`, else `0`: added to the far distance of
    /// every slab test.
    pub far_slack: f32,
    /// Segment start (exclusive).
    pub t_min: f32,
    /// Segment end (exclusive).
    pub t_max: f32,
}

/// The edge function `p.x · q.y − p.y · q.x` evaluated in `f64`, where the products of `f32`
/// values are exact and the difference has the exact sign, rounded back to `f32`: the
/// watertight test's tie-break for a value that is exactly zero in `f32`.
#[inline(always)]
fn edge_f64(px: f32, py: f32, qx: f32, qy: f32) -> f32 {
    (f64::from(px) * f64::from(qy) - f64::from(py) * f64::from(qx)) as f32
}

impl Prepared {
    /// `None` for an invalid ray. Always inlined: it runs once per ray, also inside the
    /// AVX2 copy of the batch traversal (`shlight_dispatch`), where a call would run the
    /// baseline code.
    #[inline(always)]
    pub fn new(ray: &Ray) -> Option<Self> {
        if !ray.is_valid() {
            return None;
        }
        let d = ray.dir.to_array();
        let a = [d[0].abs(), d[1].abs(), d[2].abs()];
        let kz = if a[0] >= a[1] && a[0] >= a[2] {
            0
        } else if a[1] >= a[2] {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        let dz = d[kz];
        if dz < 0.0 {
            core::mem::swap(&mut kx, &mut ky);
        }
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        Some(Self {
            org: ray.origin.to_array(),
            inv,
            inv_far: inv.map(|i| i * (1.0 + BOX_FAR_SLACK)),
            k: [kx, ky, kz],
            shear: [d[kx] / dz, d[ky] / dz, 1.0 / dz],
            far_slack: if ray.t_min < 0.0 {
                BOX_BEHIND_SLACK * -ray.t_min
            } else {
                0.0
            },
            t_min: ray.t_min,
            t_max: ray.t_max,
        })
    }

    /// The largest entry distance a box may show and still hold a hit at `t` or before
    /// (rounding of the slab test: [`BOX_FAR_SLACK`] of `|t|`, plus `far_slack`); boxes
    /// entered beyond it are skipped. `+∞` stays `+∞`.
    #[inline(always)]
    pub fn reach(&self, t: f32) -> f32 {
        t + BOX_FAR_SLACK * t.abs() + self.far_slack
    }

    /// The watertight test against triangle `[a, b, c]`. Returns the
    /// (unclamped) ray parameter and the scaled barycentrics; `None` when the ray passes
    /// outside, is edge-on, or a NaN arose. The caller checks `t` against its segment.
    #[inline(always)]
    pub fn intersect(&self, tri: &[[f32; 3]; 3]) -> Option<TriHit> {
        let (h, ok) = self.intersect_flat(&tri[0], &tri[1], &tri[2]);
        ok.then_some(h)
    }

    /// [`Prepared::intersect`] without branches on the outcome (only the rare exact-zero edge
    /// case branches): the hit, and whether it is one. The same arithmetic, so the same bits.
    #[inline(always)]
    pub fn intersect_flat(&self, a: &[f32; 3], b: &[f32; 3], c: &[f32; 3]) -> (TriHit, bool) {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.shear;
        let o = self.org;
        // Vertices relative to the origin.
        let a = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
        let b = [b[0] - o[0], b[1] - o[1], b[2] - o[2]];
        let c = [c[0] - o[0], c[1] - o[1], c[2] - o[2]];
        let (az, bz, cz) = (a[kz], b[kz], c[kz]);
        // Shear so the ray is the +z axis.
        let ax = a[kx] - sx * az;
        let ay = a[ky] - sy * az;
        let bx = b[kx] - sx * bz;
        let by = b[ky] - sy * bz;
        let cx = c[kx] - sx * cz;
        let cy = c[ky] - sy * cz;
        // Edge functions (twice the signed areas seen from the ray).
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if (u == 0.0) | (v == 0.0) | (w == 0.0) {
            // Exactly on an edge in f32: decide in f64 (see `edge_f64`).
            u = edge_f64(cx, cy, bx, by);
            v = edge_f64(ax, ay, cx, cy);
            w = edge_f64(bx, by, ax, ay);
        }
        let negative = (u < 0.0) | (v < 0.0) | (w < 0.0);
        let positive = (u > 0.0) | (v > 0.0) | (w > 0.0);
        let det = u + v + w;
        let t_scaled = u * (sz * az) + v * (sz * bz) + w * (sz * cz);
        let hit = TriHit {
            t: t_scaled / det,
            v,
            w,
            det,
        };
        (hit, !(negative & positive) & (det != 0.0))
    }
}

/// Triangles per [`Prepared::intersect_pack`] call (the BVH's leaf packets): eight, one
/// 256-bit register per coordinate with AVX2. Measured against packets of four on the
/// 200k-triangle dragon (BENCHMARKS.md, eleventh session): occlusion batches +11–18 %,
/// closest-hit batches +10–13 %, single closest-hit rays +21 %.
pub(crate) const PACK_LANES: usize = 8;

/// A packet's triangle corners in structure-of-arrays form: `[corner][axis][lane]`.
pub(crate) type PackCorners = [[[f32; PACK_LANES]; 3]; 3];

/// The results of [`Prepared::intersect_pack`], one lane per triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PackHit {
    /// Ray parameters (as [`TriHit::t`]); NaN for a lane that misses (the `false` of
    /// [`Prepared::intersect_flat`]).
    pub t: [f32; PACK_LANES],
}

/// A condition as a lane mask: all ones when `c` holds, else zero.
#[inline(always)]
fn mask(c: bool) -> u32 {
    u32::from(c).wrapping_neg()
}

impl PackHit {
    /// Whether some lane's `t` lies in the open segment `(t_min, t_max)`.
    #[inline(always)]
    pub fn any_in_segment(&self, t_min: f32, t_max: f32) -> bool {
        let m: [u32; PACK_LANES] =
            core::array::from_fn(|i| mask(t_min < self.t[i]) & mask(self.t[i] < t_max));
        m.iter().fold(0, |a, &b| a | b) != 0
    }

    /// The lanes whose `t` lies in `(t_min, t_max]`, as bits (bit `i` for lane `i`).
    #[inline(always)]
    pub fn in_segment_closed(&self, t_min: f32, t_max: f32) -> u32 {
        let m: [u32; PACK_LANES] =
            core::array::from_fn(|i| mask(t_min < self.t[i]) & mask(self.t[i] <= t_max));
        // Most packets have no lane in the segment: one vector test decides.
        if m.iter().fold(0, |a, &b| a | b) == 0 {
            return 0;
        }
        let mut bits = 0;
        for (i, m) in m.iter().enumerate() {
            bits |= (m & 1) << i;
        }
        bits
    }
}

impl Prepared {
    /// Lane `i` of [`Prepared::intersect_pack`] as a [`TriHit`] (for a lane found in the
    /// segment): [`Prepared::intersect_flat`] on that triangle, whose `t` has the same bits as
    /// the lane's. Returning only `t` from the packet test keeps its lanes in registers.
    #[inline(always)]
    pub fn lane_hit(&self, tri: &PackCorners, i: usize) -> TriHit {
        self.intersect_flat_lane(tri, i).0
    }

    /// [`Prepared::intersect_flat`] on lane `i` of `tri`.
    #[inline(always)]
    fn intersect_flat_lane(&self, tri: &PackCorners, i: usize) -> (TriHit, bool) {
        let i = i % PACK_LANES;
        let corner = |c: &[[f32; PACK_LANES]; 3]| [c[0][i], c[1][i], c[2][i]];
        self.intersect_flat(&corner(&tri[0]), &corner(&tri[1]), &corner(&tri[2]))
    }

    /// [`Prepared::intersect_flat`] for [`PACK_LANES`] triangles at once, lane by lane: exactly
    /// the same operations in the same order per lane (so the same bits), written as one loop
    /// over the lanes, with all of a lane's steps in its body, so that the compiler evaluates
    /// the lanes together in SIMD registers. (Written as a chain of per-step array
    /// expressions, eight lanes wide, the closest-hit copies were compiled into scalar and
    /// mixed-width code, three times the instructions.) A lane with an edge function exactly
    /// zero is redone by the scalar test (rare: it decides that case in `f64`). A lane that
    /// misses, or whose corners are NaN (padding), gives `t = NaN`, which no segment test
    /// accepts.
    #[inline(always)]
    pub fn intersect_pack(&self, tri: &PackCorners) -> PackHit {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.shear;
        let o = self.org;
        // `min(2)`: the axes are in range by construction; this only spares bounds checks.
        let (kx, ky, kz) = (kx.min(2), ky.min(2), kz.min(2));
        let (ox, oy, oz) = (o[kx], o[ky], o[kz]);
        let [ta, tb, tc] = tri;
        let mut t = [0.0f32; PACK_LANES];
        let mut zero = [0u32; PACK_LANES];
        for i in 0..PACK_LANES {
            let az = ta[kz][i] - oz;
            let ax = (ta[kx][i] - ox) - sx * az;
            let ay = (ta[ky][i] - oy) - sy * az;
            let bz = tb[kz][i] - oz;
            let bx = (tb[kx][i] - ox) - sx * bz;
            let by = (tb[ky][i] - oy) - sy * bz;
            let cz = tc[kz][i] - oz;
            let cx = (tc[kx][i] - ox) - sx * cz;
            let cy = (tc[ky][i] - oy) - sy * cz;
            let u = cx * by - cy * bx;
            let v = ax * cy - ay * cx;
            let w = bx * ay - by * ax;
            zero[i] = mask(u == 0.0) | mask(v == 0.0) | mask(w == 0.0);
            let d = u + v + w;
            let q = (u * (sz * az) + v * (sz * bz) + w * (sz * cz)) / d;
            let negative = mask(u < 0.0) | mask(v < 0.0) | mask(w < 0.0);
            let positive = mask(0.0 < u) | mask(0.0 < v) | mask(0.0 < w);
            let ok = !(negative & positive) & mask(d != 0.0);
            t[i] = f32::from_bits((q.to_bits() & ok) | (f32::NAN.to_bits() & !ok));
        }
        if zero.iter().fold(0, |a, &b| a | b) != 0 {
            // Rare: an edge function exactly zero, decided in f64 by the scalar test.
            for (i, z) in zero.iter().enumerate() {
                if *z != 0 {
                    let (h, ok) = self.intersect_flat_lane(tri, i);
                    t[i] = if ok { h.t } else { f32::NAN };
                }
            }
        }
        PackHit { t }
    }
}

/// The result of [`Prepared::intersect`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriHit {
    /// Ray parameter (may lie outside the segment, or be NaN).
    pub t: f32,
    /// Edge function of `b`'s corner (its barycentric times `det`).
    pub v: f32,
    /// Edge function of `c`'s corner.
    pub w: f32,
    /// Sum of the three edge functions (non-zero).
    pub det: f32,
}

impl TriHit {
    /// The [`Hit`] for triangle `triangle`, with barycentrics `u = v / det`, `v = w / det`.
    #[inline]
    pub fn to_hit(self, triangle: u32) -> Hit {
        Hit {
            t: self.t,
            triangle,
            u: self.v / self.det,
            v: self.w / self.det,
        }
    }
}

/// Triangle corners `[a, b, c]`, or `None` when an index is out of range or a coordinate is
/// not finite.
pub(crate) fn corners(positions: &[Vec3], tri: &[u32; 3]) -> Option<[[f32; 3]; 3]> {
    let p = |i: u32| positions.get(usize::try_from(i).ok()?).copied();
    let (a, b, c) = (p(tri[0])?, p(tri[1])?, p(tri[2])?);
    (a.is_finite() && b.is_finite() && c.is_finite()).then_some([
        a.to_array(),
        b.to_array(),
        c.to_array(),
    ])
}

/// The brute-force reference caster: tests **every** triangle with the same watertight test as
/// the BVH. Obviously right and **slow** (linear in the triangle count per ray): meant for
/// tests and for tiny sets of triangles (a vertex's one-ring, a handful of occluders).
///
/// Answers follow the [module conventions](self); triangle indices in [`Hit`]s are indices
/// into the list it was built from.
///
/// ```
/// use shlight_raster::ray::{BruteForce, Ray, RayCaster};
/// use shlight_raster::{Mesh, Vec3};
/// let m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]])?;
/// let bf = BruteForce::new(&m);
/// let hit = bf.closest_hit(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z)).unwrap();
/// assert_eq!((hit.t, hit.triangle, hit.u, hit.v), (1.0, 0, 0.25, 0.25));
/// # Ok::<(), shlight_raster::MeshError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct BruteForce {
    tris: Vec<[[f32; 3]; 3]>,
    ids: Vec<u32>,
}

impl BruteForce {
    /// A brute-force caster over all of `mesh`'s triangles.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::from_triangles(mesh.positions(), mesh.triangles())
    }

    /// A brute-force caster over `triangles` (indices into `positions`). A triangle with an
    /// index out of range or a non-finite corner is skipped (it can never be hit); triangle
    /// indices past `u32::MAX` are not reachable and are skipped too. Zero-area triangles
    /// are kept and never hit. An empty list gives a caster that misses every ray.
    #[must_use]
    pub fn from_triangles(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let mut tris = Vec::new();
        let mut ids = Vec::new();
        for (i, t) in triangles.iter().enumerate() {
            if let (Some(c), Ok(id)) = (corners(positions, t), u32::try_from(i)) {
                tris.push(c);
                ids.push(id);
            }
        }
        Self { tris, ids }
    }

    /// Number of triangles tested per ray.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }
}

impl RayCaster for BruteForce {
    fn occluded(&self, ray: &Ray) -> bool {
        let Some(p) = Prepared::new(ray) else {
            return false;
        };
        self.tris.iter().any(|tri| {
            p.intersect(tri)
                .is_some_and(|h| h.t > p.t_min && h.t < p.t_max)
        })
    }

    fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        let p = Prepared::new(ray)?;
        let mut best: Option<(TriHit, u32)> = None;
        let mut t_max = p.t_max;
        // In index order with a strict `<`: an exact tie keeps the lower index.
        for (tri, &id) in self.tris.iter().zip(&self.ids) {
            if let Some(h) = p.intersect(tri)
                && h.t > p.t_min
                && h.t < t_max
            {
                t_max = h.t;
                best = Some((h, id));
            }
        }
        best.map(|(h, id)| h.to_hit(id))
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use alloc::format;
    use shlight_core::sampling::Pcg32;

    /// Each lane of the packet test against the scalar test: the same bits for `t` on a hit
    /// (and, through [`Prepared::lane_hit`], for `v`, `w`, `det`), and `t = NaN` (never in a
    /// segment) on a miss; the segment masks agree with the lanes' `t`. Tolerance: none
    /// (bitwise).
    fn check_lanes(p: &Prepared, tri: &PackCorners, what: &str) -> usize {
        let h = p.intersect_pack(tri);
        let mut hits = 0;
        let mut closed = 0;
        for (i, &t) in h.t.iter().enumerate() {
            let corner = |c: usize| [tri[c][0][i], tri[c][1][i], tri[c][2][i]];
            let (s, ok) = p.intersect_flat(&corner(0), &corner(1), &corner(2));
            if ok {
                let l = p.lane_hit(tri, i);
                let same = [(s.t, t), (s.t, l.t), (s.v, l.v), (s.w, l.w), (s.det, l.det)]
                    .iter()
                    .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
                assert!(
                    same,
                    "{what} lane {i}: scalar {s:?}, lanes t = {t}, lane {l:?}"
                );
                hits += 1;
            } else {
                assert!(t.is_nan(), "{what} lane {i}: scalar miss, lanes t = {t}");
            }
            closed |= u32::from(0.0 < t && t <= 2.0) << i;
        }
        assert_eq!(h.in_segment_closed(0.0, 2.0), closed, "{what}");
        assert_eq!(
            h.any_in_segment(0.0, f32::INFINITY),
            h.t.iter().any(|&t| 0.0 < t),
            "{what}"
        );
        hits
    }

    #[test]
    fn pack_lanes_equal_the_scalar_test_bit_for_bit() {
        let mut r = Pcg32::from_seed(41);
        let mut hits = 0;
        let mut f = |lo: f32, hi: f32| lo + (hi - lo) * r.next_f32();
        for case in 0..20_000 {
            // Coordinates on a coarse grid (exact edges, shared vertices, edge-on rays and
            // zero edge functions happen often) or continuous.
            let grid = case % 2 == 0;
            let mut g = |lo: f32, hi: f32| {
                let x = f(lo, hi);
                if grid { (x * 2.0).round() * 0.5 } else { x }
            };
            let origin = Vec3::new(g(-2.0, 2.0), g(-2.0, 2.0), g(-2.0, 2.0));
            let mut dir = Vec3::new(g(-1.0, 1.0), g(-1.0, 1.0), g(-1.0, 1.0));
            if dir.length_squared() == 0.0 {
                dir = Vec3::new(0.0, -0.0, 1.0);
            }
            let Some(p) = Prepared::new(&Ray::new(origin, dir)) else {
                continue;
            };
            let mut tri: PackCorners = [[[0.0; PACK_LANES]; 3]; 3];
            for lane in 0..PACK_LANES {
                for corner in tri.iter_mut() {
                    for axis in corner.iter_mut() {
                        axis[lane] = g(-2.0, 2.0);
                    }
                }
            }
            // Lane 3 of some cases: padding (NaN) or a degenerate (point) triangle.
            if case % 5 == 0 {
                for corner in tri.iter_mut() {
                    for axis in corner.iter_mut() {
                        axis[3] = f32::NAN;
                    }
                }
            } else if case % 5 == 1 {
                for corner in tri.iter_mut() {
                    for (k, axis) in corner.iter_mut().enumerate() {
                        axis[3] = origin.to_array()[k] + dir.to_array()[k];
                    }
                }
            }
            hits += check_lanes(&p, &tri, &format!("case {case}"));
        }
        // Enough hits that the comparison means something (about 1 in 7 lanes).
        assert!(hits > 10_000, "only {hits} hits");
    }
}

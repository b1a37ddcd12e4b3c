//! The triangle mesh: validated construction, degenerate-triangle handling, vertex normals,
//! welding, and a content hash.
//!
//! Build a [`Mesh`] from a [`MeshData`] with [`Mesh::from_data`]; it checks everything the
//! later stages rely on and reports what it changed in a [`BuildReport`]. The pipeline, in
//! order:
//!
//! 1. **Validate** ([`MeshError`] on the first problem found, in array order): at least one
//!    triangle, at most `u32::MAX` vertices, attribute arrays one per vertex, finite
//!    positions and normals, albedo in `[0, 1]`, every index in range.
//! 2. **Weld** (only if [`BuildOptions::weld`] is set): vertices closer than
//!    `weld × bbox diagonal` are merged (see below).
//! 3. **Drop degenerate triangles**, counting them: a triangle with a repeated vertex index
//!    (`[a, a, b]`, also when welding made it so), or whose area is zero to within the
//!    precision of its positions: its height (thickness) `|(b−a)×(c−a)| / longest edge` is at
//!    most `degenerate_height × diagonal`. Dropped triangles are removed; the vertices stay
//!    (a vertex that no triangle uses any more is counted as *isolated* and is harmless).
//!    If nothing is left the build fails with [`MeshError::AllDegenerate`].
//!    **Duplicate triangles** — the same three vertices as an earlier kept triangle, wound
//!    the same way or the opposite way (a back-to-back pair, as scanned meshes such as the
//!    decimated dragons contain) — are kept and counted: they are harmless to ray casting
//!    (the same hits), to the rasterizer (the depth test or culling picks one) and to the
//!    normals (opposite faces cancel, which the normal fallback handles).
//! 4. **Normals**: given normals are normalised (those already unit to `f32` precision are
//!    kept bit for bit; a zero-length one is replaced by the computed normal and counted);
//!    with none given, or with [`BuildOptions::recompute_normals`], or after welding,
//!    **angle-weighted** vertex normals are computed from the kept triangles.
//!
//! Every tolerance is relative to the bounding box, so scaling a mesh by any factor (within
//! `f32` range) drops, welds and renumbers exactly the same; normals agree to the rounding of
//! the scaled positions.
//!
//! Welding keeps, for each group of merged vertices, the position of the lowest-indexed one,
//! averages their albedo, and discards given normals (a weld joins vertices that a file split
//! on purpose or by accident; the normals are recomputed over the joined surface). Vertices
//! are renumbered in order of their first occurrence.

mod bunny;
mod error;
mod normals;
mod weld;

pub use bunny::BUNNY_OBJ;
pub use error::MeshError;
pub use normals::ISOLATED_NORMAL;

use crate::Aabb;
use crate::hash::Fnv1a64;
use crate::math;
use alloc::vec;
use alloc::vec::Vec;
use normals::d3;
use shlight_core::Vec3;

/// Raw mesh arrays, before validation. Plain data with public fields: fill it in, then call
/// [`Mesh::from_data`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Optional per-vertex normals (need not be unit length; zero ones are recomputed).
    pub normals: Option<Vec<Vec3>>,
    /// Optional per-vertex albedo, linear RGB, each channel in `[0, 1]`.
    pub albedo: Option<Vec<[f32; 3]>>,
    /// Triangles as vertex indices, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
}

/// How [`Mesh::from_data`] treats its input. Plain data; start from [`Default`] or one of the
/// named constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// Weld vertices closer than this fraction of the bounding-box diagonal (`Some(0.0)`
    /// merges exactly equal positions only). `None` (the default): no welding.
    pub weld: Option<f32>,
    /// A triangle whose height (twice its area over its longest edge) is at most
    /// `degenerate_height × diagonal` is dropped as having zero area. Default
    /// [`BuildOptions::DEFAULT_DEGENERATE_HEIGHT`]; `0.0` drops exactly-zero areas only.
    pub degenerate_height: f32,
    /// Ignore given normals and compute angle-weighted ones. Default `false`.
    pub recompute_normals: bool,
}

impl BuildOptions {
    /// The default degenerate-height threshold, relative to the bounding-box diagonal:
    /// `1e-7`, about two `f32` ulps of a coordinate as large as the box. A triangle thinner
    /// than that is collinear to within the rounding of its positions: it covers no area and
    /// its normal is noise (which angle weighting would spread to its obtuse corner).
    pub const DEFAULT_DEGENERATE_HEIGHT: f32 = 1e-7;

    /// The default relative weld distance of [`BuildOptions::WELDED`]: `1e-6` of the
    /// bounding-box diagonal (about 16 `f32` ulps of the largest coordinate).
    pub const DEFAULT_WELD: f32 = 1e-6;

    /// Validate, drop degenerate triangles, keep given normals: the [`Default`].
    pub const DEFAULT: Self = Self {
        weld: None,
        degenerate_height: Self::DEFAULT_DEGENERATE_HEIGHT,
        recompute_normals: false,
    };

    /// As [`BuildOptions::DEFAULT`], and weld vertices within
    /// [`BuildOptions::DEFAULT_WELD`] of the diagonal (normals are then recomputed).
    pub const WELDED: Self = Self {
        weld: Some(Self::DEFAULT_WELD),
        ..Self::DEFAULT
    };
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where a mesh's normals came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalSource {
    /// The normals given in [`MeshData::normals`], normalised.
    Input,
    /// Computed angle-weighted normals.
    Computed,
}

/// What [`Mesh::from_data`] changed. All counts are of the input as given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildReport {
    /// Vertices in the input.
    pub input_vertices: usize,
    /// Triangles in the input.
    pub input_triangles: usize,
    /// Vertices merged into an earlier vertex by welding (0 without welding).
    pub welded_vertices: usize,
    /// Triangles dropped because two corners have the same index (after welding).
    pub repeated_index: usize,
    /// Triangles dropped because their area is zero relative to the bounding box.
    pub zero_area: usize,
    /// Where the normals came from.
    pub normals: NormalSource,
    /// Given normals of zero length that were replaced by computed ones.
    pub normals_repaired: usize,
    /// Computed normals that needed a fallback: a vertex used by no triangle gets
    /// [`ISOLATED_NORMAL`]; one whose face normals cancel gets its first triangle's normal.
    pub normal_fallbacks: usize,
    /// Vertices that no kept triangle uses (they stay in the mesh; nothing renders them).
    pub isolated_vertices: usize,
    /// Kept triangles with the same three vertex indices, in the same cyclic order, as an
    /// earlier kept triangle (after welding). Kept, only counted.
    pub duplicate_triangles: usize,
    /// Kept triangles with the same three vertex indices as an earlier kept triangle but the
    /// opposite winding (back to back with it). Kept, only counted.
    pub back_to_back_triangles: usize,
}

impl BuildReport {
    /// All triangles dropped: `repeated_index + zero_area`.
    #[must_use]
    pub fn dropped_triangles(&self) -> usize {
        self.repeated_index + self.zero_area
    }
}

/// A validated triangle mesh: positions, unit vertex normals, optional albedo, and `u32`
/// triangles that are all in range and non-degenerate. See the [module docs](self) for what
/// construction guarantees. Immutable once built (so its [`content_hash`](Mesh::content_hash)
/// describes it for good).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    albedo: Option<Vec<[f32; 3]>>,
    triangles: Vec<[u32; 3]>,
    bounds: Aabb,
}

impl Mesh {
    /// Builds a mesh from positions and triangles with [`BuildOptions::DEFAULT`] (normals
    /// computed), discarding the report.
    ///
    /// # Errors
    /// Whatever [`Mesh::from_data`] rejects.
    ///
    /// ```
    /// use shlight_raster::{Mesh, Vec3};
    /// let m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]])?;
    /// assert_eq!(m.normals()[0], Vec3::Z);
    /// # Ok::<(), shlight_raster::MeshError>(())
    /// ```
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let data = MeshData {
            positions,
            triangles,
            ..MeshData::default()
        };
        Self::from_data(data, &BuildOptions::DEFAULT).map(|(m, _)| m)
    }

    /// Validates `data` and builds the mesh, as described in the [module docs](self).
    ///
    /// Cost: linear in the input (welding uses a hash grid: linear unless the weld distance
    /// is so large that many vertices share a cell).
    ///
    /// # Errors
    /// The first problem found, as a [`MeshError`] naming the vertex or triangle: no
    /// triangles, too many vertices, attribute arrays of the wrong length, a non-finite
    /// position or normal, an albedo outside `[0, 1]`, an index out of range, every triangle
    /// degenerate, or an invalid option.
    ///
    /// ```
    /// use shlight_raster::{BuildOptions, Mesh, MeshData, Vec3};
    /// let data = MeshData {
    ///     // Vertex 3 duplicates vertex 1, as in a file split along a seam.
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X, Vec3::new(1.0, 1.0, 0.0)],
    ///     triangles: vec![[0, 1, 2], [3, 4, 2], [0, 0, 1]],
    ///     ..MeshData::default()
    /// };
    /// let (mesh, report) = Mesh::from_data(data, &BuildOptions::WELDED)?;
    /// assert_eq!(report.welded_vertices, 1);
    /// assert_eq!(report.repeated_index, 1); // [0, 0, 1], dropped
    /// assert_eq!(mesh.vertex_count(), 4);
    /// assert_eq!(mesh.triangles(), &[[0, 1, 2], [1, 3, 2]]);
    /// # Ok::<(), shlight_raster::MeshError>(())
    /// ```
    pub fn from_data(
        data: MeshData,
        options: &BuildOptions,
    ) -> Result<(Self, BuildReport), MeshError> {
        let MeshData {
            mut positions,
            normals,
            mut albedo,
            triangles,
        } = data;
        check_option("degenerate_height", options.degenerate_height)?;
        if let Some(w) = options.weld {
            check_option("weld", w)?;
        }
        let n = positions.len();
        if u32::try_from(n).is_err() {
            return Err(MeshError::TooManyVertices { count: n });
        }
        validate(
            &positions,
            normals.as_deref(),
            albedo.as_deref(),
            &triangles,
        )?;
        let input_triangles = triangles.len();
        let Some(bounds) = Aabb::from_points(positions.iter().copied()) else {
            return Err(MeshError::NoTriangles); // unreachable: validate saw a triangle
        };
        let diagonal = bounds.diagonal();

        let mut given_normals = normals;
        let mut triangles = triangles;
        let mut welded_vertices = 0;
        if let Some(w) = options.weld {
            let weld = weld::weld(&positions, bounds.min, diagonal, f64::from(w) * diagonal);
            welded_vertices = n - weld.kept.len();
            if welded_vertices > 0 {
                for t in &mut triangles {
                    *t = t.map(|i| weld.remap.get(i as usize).copied().unwrap_or(i));
                }
                albedo = albedo.map(|a| average_albedo(&a, &weld.remap, weld.kept.len()));
                positions = weld
                    .kept
                    .iter()
                    .filter_map(|&i| positions.get(i as usize).copied())
                    .collect();
            }
            given_normals = None;
        }

        let height_limit = f64::from(options.degenerate_height) * diagonal;
        let (mut repeated_index, mut zero_area) = (0, 0);
        triangles.retain(|t| {
            if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
                repeated_index += 1;
                return false;
            }
            let p = t.map(|i| positions.get(i as usize).map_or([0.0; 3], |&v| d3(v)));
            let e = [
                math::sub(p[1], p[0]),
                math::sub(p[2], p[1]),
                math::sub(p[0], p[2]),
            ];
            let twice_area = math::length(math::cross(e[0], e[2]));
            let longest = math::length(e[0])
                .max(math::length(e[1]))
                .max(math::length(e[2]));
            if twice_area <= height_limit * longest {
                zero_area += 1;
                return false;
            }
            true
        });
        if triangles.is_empty() {
            return Err(MeshError::AllDegenerate {
                repeated_index,
                zero_area,
            });
        }

        let mut used = vec![false; positions.len()];
        for t in &triangles {
            for &i in t {
                if let Some(u) = used.get_mut(i as usize) {
                    *u = true;
                }
            }
        }
        let isolated_vertices = used.iter().filter(|&&u| !u).count();
        let (duplicate_triangles, back_to_back_triangles) = count_duplicates(&triangles);

        let mut normals_repaired = 0;
        let mut normal_fallbacks = 0;
        let (normals, source) = match given_normals {
            Some(given) if !options.recompute_normals => {
                let mut out: Vec<Option<Vec3>> =
                    given.iter().map(|&v| normals::normalized(v)).collect();
                normals_repaired = out.iter().filter(|v| v.is_none()).count();
                if normals_repaired > 0 {
                    let (computed, _) = normals::angle_weighted(&positions, &triangles);
                    for (o, c) in out.iter_mut().zip(computed) {
                        o.get_or_insert(c);
                    }
                }
                let out = out
                    .into_iter()
                    .map(|v| v.unwrap_or(ISOLATED_NORMAL))
                    .collect();
                (out, NormalSource::Input)
            }
            _ => {
                let (computed, fallbacks) = normals::angle_weighted(&positions, &triangles);
                normal_fallbacks = fallbacks;
                (computed, NormalSource::Computed)
            }
        };

        let report = BuildReport {
            input_vertices: n,
            input_triangles,
            welded_vertices,
            repeated_index,
            zero_area,
            normals: source,
            normals_repaired,
            normal_fallbacks,
            isolated_vertices,
            duplicate_triangles,
            back_to_back_triangles,
        };
        let mesh = Self {
            positions,
            normals,
            albedo,
            triangles,
            bounds,
        };
        Ok((mesh, report))
    }

    /// Vertex positions.
    #[inline]
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Unit vertex normals, one per vertex.
    #[inline]
    #[must_use]
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Per-vertex albedo (linear RGB in `[0, 1]`), if the mesh has one.
    #[inline]
    #[must_use]
    pub fn albedo(&self) -> Option<&[[f32; 3]]> {
        self.albedo.as_deref()
    }

    /// Triangles (counter-clockwise), every index `< vertex_count()`, none degenerate.
    #[inline]
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Number of vertices (isolated ones included).
    #[inline]
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    #[inline]
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Bounding box of all positions (isolated vertices included).
    #[inline]
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The three corner positions of triangle `t`, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn triangle_positions(&self, t: usize) -> Option<[Vec3; 3]> {
        let tri = self.triangles.get(t)?;
        Some([
            *self.positions.get(tri[0] as usize)?,
            *self.positions.get(tri[1] as usize)?,
            *self.positions.get(tri[2] as usize)?,
        ])
    }

    /// Total surface area, summed in `f64`.
    #[must_use]
    pub fn surface_area(&self) -> f64 {
        (0..self.triangles.len())
            .filter_map(|t| self.triangle_positions(t))
            .map(|p| {
                let p = p.map(d3);
                0.5 * math::length(math::cross(math::sub(p[1], p[0]), math::sub(p[2], p[0])))
            })
            .sum()
    }

    /// Signed enclosed volume `Σ a·(b×c) / 6`, in `f64`: positive for a closed mesh whose
    /// triangles face outward, negative if they all face inward; for an open mesh, the
    /// volume of the cone from the origin. A quick orientation check.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .filter_map(|t| self.triangle_positions(t))
            .map(|p| {
                let p = p.map(d3);
                math::dot(p[0], math::cross(p[1], p[2])) / 6.0
            })
            .sum()
    }

    /// Replaces the albedo (one linear RGB value in `[0, 1]` per vertex).
    ///
    /// # Errors
    /// [`MeshError::LengthMismatch`] or [`MeshError::AlbedoOutOfRange`]; the mesh is
    /// consumed either way (clone it first to keep it).
    pub fn with_albedo(mut self, albedo: Vec<[f32; 3]>) -> Result<Self, MeshError> {
        check_albedo(&albedo, self.positions.len())?;
        self.albedo = Some(albedo);
        Ok(self)
    }

    /// Gives every vertex the albedo `rgb`.
    ///
    /// # Errors
    /// [`MeshError::AlbedoOutOfRange`] (reported for vertex 0) if a channel is NaN or outside
    /// `[0, 1]`.
    pub fn with_uniform_albedo(self, rgb: [f32; 3]) -> Result<Self, MeshError> {
        let n = self.positions.len();
        self.with_albedo(vec![rgb; n])
    }

    /// Removes the albedo.
    #[must_use]
    pub fn without_albedo(mut self) -> Self {
        self.albedo = None;
        self
    }

    /// The mesh as plain arrays (normals always present). `Mesh::from_data` of the result
    /// with [`BuildOptions::DEFAULT`] gives back an equal mesh.
    #[must_use]
    pub fn into_data(self) -> MeshData {
        MeshData {
            positions: self.positions,
            normals: Some(self.normals),
            albedo: self.albedo,
            triangles: self.triangles,
        }
    }

    /// A stable 64-bit content hash of the mesh, for keying cached transfer files.
    ///
    /// FNV-1a 64 ([`hash::Fnv1a64`](crate::hash::Fnv1a64)) over, in order: the ASCII tag
    /// `shlight-mesh-v1`, the vertex count and the triangle count (`u64`), a byte `1` or `0`
    /// for albedo present, then every position, every normal, every albedo (if present) as
    /// `f32` bit patterns, then every index (`u32`), all little-endian, vertex by vertex and
    /// component by component. Bitwise: `-0.0` and `0.0` differ. The same on every platform
    /// and run; any change to any value changes it (up to 64-bit collisions).
    ///
    /// Cost: one pass over the mesh (about 36 bytes per vertex plus 12 per triangle).
    #[must_use]
    pub fn content_hash(&self) -> u64 {
        let mut h = Fnv1a64::new();
        h.write(b"shlight-mesh-v1");
        h.write_u64(self.positions.len() as u64);
        h.write_u64(self.triangles.len() as u64);
        h.write_u8(u8::from(self.albedo.is_some()));
        let vec3 = |h: &mut Fnv1a64, v: &Vec3| {
            h.write_f32(v.x);
            h.write_f32(v.y);
            h.write_f32(v.z);
        };
        for p in &self.positions {
            vec3(&mut h, p);
        }
        for n in &self.normals {
            vec3(&mut h, n);
        }
        for a in self.albedo.iter().flatten() {
            for &c in a {
                h.write_f32(c);
            }
        }
        for t in &self.triangles {
            for &i in t {
                h.write_u32(i);
            }
        }
        h.finish()
    }
}

fn check_option(option: &'static str, value: f32) -> Result<(), MeshError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(MeshError::InvalidOption { option, value })
    }
}

fn check_albedo(albedo: &[[f32; 3]], n: usize) -> Result<(), MeshError> {
    if albedo.len() != n {
        return Err(MeshError::LengthMismatch {
            attribute: "albedo",
            expected: n,
            found: albedo.len(),
        });
    }
    match albedo
        .iter()
        .position(|a| !a.iter().all(|c| (0.0..=1.0).contains(c)))
    {
        Some(vertex) => Err(MeshError::AlbedoOutOfRange {
            vertex,
            value: albedo[vertex],
        }),
        None => Ok(()),
    }
}

fn validate(
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    albedo: Option<&[[f32; 3]]>,
    triangles: &[[u32; 3]],
) -> Result<(), MeshError> {
    let n = positions.len();
    let finite = |v: &Vec3| v.x.is_finite() && v.y.is_finite() && v.z.is_finite();
    let arr = |v: &Vec3| [v.x, v.y, v.z];
    if let Some(normals) = normals
        && normals.len() != n
    {
        return Err(MeshError::LengthMismatch {
            attribute: "normals",
            expected: n,
            found: normals.len(),
        });
    }
    if let Some(albedo) = albedo {
        check_albedo(albedo, n)?;
    }
    if let Some((vertex, v)) = positions.iter().enumerate().find(|(_, v)| !finite(v)) {
        return Err(MeshError::NonFinitePosition {
            vertex,
            value: arr(v),
        });
    }
    if let Some((vertex, v)) = normals
        .into_iter()
        .flatten()
        .enumerate()
        .find(|(_, v)| !finite(v))
    {
        return Err(MeshError::NonFiniteNormal {
            vertex,
            value: arr(v),
        });
    }
    if triangles.is_empty() {
        return Err(MeshError::NoTriangles);
    }
    for (triangle, t) in triangles.iter().enumerate() {
        for (corner, &index) in t.iter().enumerate() {
            if index as usize >= n {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    corner,
                    index,
                    vertex_count: n,
                });
            }
        }
    }
    Ok(())
}

/// The mean albedo of each group of welded vertices.
fn average_albedo(albedo: &[[f32; 3]], remap: &[u32], groups: usize) -> Vec<[f32; 3]> {
    let mut sum = vec![[0.0f64; 3]; groups];
    let mut count = vec![0u32; groups];
    for (a, &g) in albedo.iter().zip(remap) {
        if let (Some(s), Some(c)) = (sum.get_mut(g as usize), count.get_mut(g as usize)) {
            for k in 0..3 {
                s[k] += f64::from(a[k]);
            }
            *c += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| {
            let c = f64::from(c.max(1));
            // The mean of values in [0, 1] stays in [0, 1]; clamp guards the last rounding.
            s.map(|v| ((v / c) as f32).clamp(0.0, 1.0))
        })
        .collect()
}

/// Counts, among `triangles`, those repeating an earlier triangle's vertex set: with the same
/// winding (`.0`) and the opposite one (`.1`). A triangle repeating several earlier ones
/// counts once, as a duplicate if any earlier one has its winding. `O(n log n)`, one `n`-entry
/// allocation of 20 bytes each (about 15 ms of the 80 ms build of the 871k-triangle dragon).
fn count_duplicates(triangles: &[[u32; 3]]) -> (usize, usize) {
    // Key: the corners rotated so the smallest comes first (the same for every rotation of
    // one winding), then the winding as a bit: 0 if the rest ascend, 1 if they descend.
    let mut keys: Vec<([u32; 3], u32, u32)> = triangles
        .iter()
        .zip(0u32..)
        .map(|(t, i)| {
            let r = match (t[0] <= t[1], t[0] <= t[2], t[1] <= t[2]) {
                (true, true, _) => *t,
                (false, _, true) => [t[1], t[2], t[0]],
                _ => [t[2], t[0], t[1]],
            };
            let winding = u32::from(r[1] > r[2]);
            let set = if winding == 0 { r } else { [r[0], r[2], r[1]] };
            (set, i, winding)
        })
        .collect();
    keys.sort_unstable();
    let (mut same, mut opposite) = (0, 0);
    for group in keys.chunk_by(|a, b| a.0 == b.0) {
        // In index order: each triangle after the first of its set is a repeat.
        let mut seen = [false; 2];
        if let Some(first) = group.first() {
            seen[first.2 as usize] = true;
        }
        for k in group.iter().skip(1) {
            let w = k.2 as usize & 1;
            if seen[w] {
                same += 1;
            } else {
                opposite += 1;
            }
            seen[w] = true;
        }
    }
    (same, opposite)
}

//! A CPU scanline rasterizer (`no_std` + `alloc`).
//!
//! Pipeline per triangle, in this order: finite check (a triangle with a NaN/∞ clip
//! coordinate or an out-of-range index is **skipped** and counted) → clipping in homogeneous
//! clip space against the near plane `z = 0`, the far plane `z = w` and a guard band
//! `|x|, |y| ≤ G·w` with `G = 2^19 / max(width, height)` (a triangle crossing a plane becomes a
//! convex polygon, drawn as a fan of 1–7 triangles, never dropped; the guard band keeps every
//! fixed-point product inside `i64`, far outside the image so its cut edges are never seen) → viewport transform to **fixed point with 8 sub-pixel bits**
//! ([`SUBPIXEL_BITS`]), screen `+Y` down → backface culling ([`Cull`], counter-clockwise seen
//! from the front, as [`Mesh`](crate::Mesh) winds triangles) → scanline traversal: for each
//! pixel row the covered span is solved exactly from the three integer edge functions under
//! the **top-left fill rule** (pixel centres at `+0.5`) → optional `f32` depth test (less,
//! with write) → [`FragmentSink::fragment`] with the pixel, its depth and the
//! perspective-correct interpolated attributes.
//!
//! Determinism: a pixel's coverage, depth and attributes depend only on the triangle and the
//! pixel coordinates (integer edge functions stepped exactly along the row; the `f32`
//! screen weights of a pixel are those of the first pixel of the triangle's whole row,
//! converted once, plus the pixel's distance from it times the per-pixel step), never on the
//! scissor, so a frame rendered as several row bands ([`RasterOptions::scissor`]) or tiles is
//! bit-identical to one pass.
//!
//! Every vertex is projected once per draw (outcode, and fixed-point screen position for
//! vertices inside every plane); a triangle whose vertices are all inside goes straight to
//! the scanline loop. Two ways to get fragments: [`draw`] interpolates up to
//! [`MAX_ATTRIBUTES`] per-vertex attributes into a [`FragmentSink`]; a [`VisibilityBuffer`]
//! stores per pixel the nearest triangle and its perspective-correct barycentrics, to be
//! shaded afterwards (once per visible pixel, with any number of attributes).
//!
//! ## Example
//! ```
//! use shlight_raster::raster::{Camera, ClipMesh, Framebuffer, RasterOptions, Viewport};
//! use shlight_raster::{Mesh, Vec3};
//!
//! let mesh = Mesh::bunny();
//! let vp = Viewport::new(64, 48)?;
//! let cam = Camera::frame_mesh(&mesh, 40.0, vp.aspect())?;
//! let m = cam.view_projection(vp.aspect())?;
//! let clip: Vec<[f32; 4]> = mesh.positions().iter().map(|&p| m.transform_point(p)).collect();
//! // Colour each vertex by its normal.
//! let attrs: Vec<f32> = mesh.normals().iter().flat_map(|n| [n.x.abs(), n.y.abs(), n.z.abs()]).collect();
//! let mut fb = Framebuffer::new(vp);
//! let stats = fb.draw(
//!     &ClipMesh { positions: &clip, attributes: &attrs, attributes_per_vertex: 3, triangles: mesh.triangles() },
//!     &RasterOptions::default(),
//! )?;
//! assert!(stats.drawn > 0 && stats.skipped == 0);
//! assert!(fb.depth.as_slice().iter().any(|&d| d < 1.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod camera;
pub(crate) mod pipeline;

use alloc::vec;
use alloc::vec::Vec;
use pipeline::{Band, Emit, Pipe};

pub use camera::{Camera, CameraError, Mat4, bounding_sphere};

/// Sub-pixel precision of the fixed-point screen coordinates (1/256 pixel).
pub const SUBPIXEL_BITS: u32 = 8;
const SUB: i64 = 1 << SUBPIXEL_BITS;
/// Largest viewport width or height.
pub const MAX_DIMENSION: u32 = 16_384;
/// Largest viewport pixel count (`width · height`), bounding the buffers to 256 MiB of `f32`.
pub const MAX_PIXELS: u64 = 1 << 26;
/// Largest number of `f32` attributes per vertex.
pub const MAX_ATTRIBUTES: usize = 32;
/// Screen coordinates are kept within `±GUARD_PIXELS` by guard-band clipping, so every
/// fixed-point product fits an `i64` exactly.
const GUARD_PIXELS: f64 = (1u32 << 19) as f64;
/// Hard bound on screen coordinates (pixels) before snapping.
const CLAMP_PIXELS: f64 = (1u32 << 20) as f64;

/// Why a draw or a buffer could not be set up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RasterError {
    /// Width or height is zero.
    ZeroSize,
    /// Width or height above [`MAX_DIMENSION`], or more than [`MAX_PIXELS`] pixels.
    TooLarge,
    /// More than [`MAX_ATTRIBUTES`] attributes per vertex, or an attribute slice whose length
    /// is not `vertices · attributes`.
    Attributes,
    /// A depth buffer or framebuffer of another size than the viewport.
    BufferSize,
}

impl core::fmt::Display for RasterError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let s = match self {
            Self::ZeroSize => "viewport has zero width or height",
            Self::TooLarge => "viewport is larger than the supported maximum",
            Self::Attributes => "bad vertex attribute count or slice length",
            Self::BufferSize => "buffer size does not match the viewport",
        };
        f.write_str(s)
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RasterError {}

/// The pixel grid: `width × height`, row 0 at the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Viewport {
    width: u32,
    height: u32,
}

impl Viewport {
    /// A viewport; [`RasterError::ZeroSize`] or [`RasterError::TooLarge`] on bad sizes.
    pub fn new(width: u32, height: u32) -> Result<Self, RasterError> {
        if width == 0 || height == 0 {
            return Err(RasterError::ZeroSize);
        }
        if width > MAX_DIMENSION
            || height > MAX_DIMENSION
            || u64::from(width) * u64::from(height) > MAX_PIXELS
        {
            return Err(RasterError::TooLarge);
        }
        Ok(Self { width, height })
    }
    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }
    /// `width / height`.
    #[must_use]
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }
    fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// A pixel rectangle `x0 ≤ x < x1`, `y0 ≤ y < y1` (clamped to the viewport when used).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

/// Which triangles backface culling removes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cull {
    /// Draw both sides.
    None,
    /// Remove triangles seen from the back (clockwise on screen in NDC `+Y` up).
    #[default]
    Back,
    /// Remove triangles seen from the front.
    Front,
}

/// Per-draw settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RasterOptions {
    /// Backface culling.
    pub cull: Cull,
    /// Only pixels inside this rectangle are produced (`None`: the whole viewport). A row band
    /// `Rect { x0: 0, x1: width, y0, y1 }` renders that band exactly as a full pass would.
    pub scissor: Option<Rect>,
    /// Depth test (`less`, then write) against the depth buffer; off: every covered pixel
    /// reaches the sink and the depth buffer is untouched.
    pub depth_test: bool,
}

impl Default for RasterOptions {
    fn default() -> Self {
        Self {
            cull: Cull::Back,
            scissor: None,
            depth_test: true,
        }
    }
}

/// Counts of what happened to the input triangles of a draw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RasterStats {
    /// Triangles rasterized (possibly covering no pixel centre).
    pub drawn: u64,
    /// Triangles removed by backface culling or of zero area after snapping.
    pub culled: u64,
    /// Triangles that crossed a clip plane (counted in addition to drawn/culled).
    pub clipped: u64,
    /// Triangles entirely outside the clip volume.
    pub outside: u64,
    /// Triangles with a non-finite clip coordinate or an out-of-range vertex index.
    pub skipped: u64,
}

/// Receives the fragments of a draw.
pub trait FragmentSink {
    /// Pixel `(x, y)` is covered, with depth `z/w ∈ [0, 1]` and the perspective-correct
    /// interpolated attributes (as many as the draw has per vertex).
    fn fragment(&mut self, x: u32, y: u32, depth: f32, attributes: &[f32]);
}

impl<F: FnMut(u32, u32, f32, &[f32])> FragmentSink for F {
    #[inline]
    fn fragment(&mut self, x: u32, y: u32, depth: f32, attributes: &[f32]) {
        self(x, y, depth, attributes);
    }
}

/// An `f32` depth buffer, cleared to `1.0` (the far plane).
#[derive(Clone, Debug, PartialEq)]
pub struct DepthBuffer {
    viewport: Viewport,
    data: Vec<f32>,
}

impl DepthBuffer {
    /// A buffer for `viewport`, every value `1.0`.
    #[must_use]
    pub fn new(viewport: Viewport) -> Self {
        Self {
            viewport,
            data: vec![1.0; viewport.pixels()],
        }
    }
    /// Reset every value to `1.0`.
    pub fn clear(&mut self) {
        self.data.fill(1.0);
    }
    /// The depth at `(x, y)`, `None` outside.
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> Option<f32> {
        self.index(x, y).and_then(|i| self.data.get(i).copied())
    }
    /// Row-major values.
    #[must_use]
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }
    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.viewport.width && y < self.viewport.height)
            .then(|| y as usize * self.viewport.width as usize + x as usize)
    }
}

/// A linear `f32` RGB image with its depth buffer, for tests and simple output: as a sink it
/// writes the first three attributes (missing ones as `0`) as the colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Framebuffer {
    viewport: Viewport,
    color: Vec<[f32; 3]>,
    /// The depth buffer drawn against.
    pub depth: DepthBuffer,
}

impl Framebuffer {
    /// A black framebuffer with a cleared depth buffer.
    #[must_use]
    pub fn new(viewport: Viewport) -> Self {
        Self {
            viewport,
            color: vec![[0.0; 3]; viewport.pixels()],
            depth: DepthBuffer::new(viewport),
        }
    }
    /// The viewport.
    #[must_use]
    pub fn viewport(&self) -> Viewport {
        self.viewport
    }
    /// Row-major colours.
    #[must_use]
    pub fn color(&self) -> &[[f32; 3]] {
        &self.color
    }
    /// The colour at `(x, y)`, `None` outside.
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> Option<[f32; 3]> {
        self.depth
            .index(x, y)
            .and_then(|i| self.color.get(i).copied())
    }
    /// Draw with this framebuffer's depth buffer, writing colours from the attributes.
    pub fn draw(
        &mut self,
        mesh: &ClipMesh<'_>,
        options: &RasterOptions,
    ) -> Result<RasterStats, RasterError> {
        let mut sink = ColorSink {
            width: self.viewport.width,
            color: &mut self.color,
        };
        draw(
            self.viewport,
            mesh,
            options,
            Some(&mut self.depth),
            &mut sink,
        )
    }
}

struct ColorSink<'a> {
    width: u32,
    color: &'a mut [[f32; 3]],
}

impl FragmentSink for ColorSink<'_> {
    fn fragment(&mut self, x: u32, y: u32, _depth: f32, a: &[f32]) {
        let i = y as usize * self.width as usize + x as usize;
        if let Some(c) = self.color.get_mut(i) {
            let g = |k: usize| a.get(k).copied().unwrap_or(0.0);
            *c = [g(0), g(1), g(2)];
        }
    }
}

/// Geometry ready to rasterize: clip-space vertex positions, `attributes_per_vertex` `f32`
/// attributes per vertex (`attributes[v·n .. v·n + n]`), and index triples.
#[derive(Clone, Copy, Debug)]
pub struct ClipMesh<'a> {
    /// Clip-space positions `(x, y, z, w)` (e.g. [`Mat4::transform_point`] of view-projection ·
    /// model).
    pub positions: &'a [[f32; 4]],
    /// Interleaved vertex attributes.
    pub attributes: &'a [f32],
    /// Attributes per vertex, at most [`MAX_ATTRIBUTES`].
    pub attributes_per_vertex: usize,
    /// Triangles as vertex indices.
    pub triangles: &'a [[u32; 3]],
}

/// Rasterize `mesh` into `sink`. With `options.depth_test`, `depth` (required then, else
/// [`RasterError::BufferSize`]) is tested and written; it must match the viewport.
///
/// Errors only for a bad setup (attribute counts, buffer size); bad triangles are skipped and
/// counted in the returned [`RasterStats`]. Only positions are checked: a NaN attribute is
/// interpolated as NaN into its triangle's fragments. Depth is `z/w` interpolated linearly in
/// screen space and clamped to `[0, 1]`; the test is strict (`<`), so of two fragments at equal
/// depth the first one drawn stays. Attributes are `Σ b_k a_k` with the perspective-correct
/// barycentrics `b` of the input triangle, in `f32` (relative error a few `1e-7` of the
/// largest `|a_k|`). Never panics.
pub fn draw<S: FragmentSink + ?Sized>(
    viewport: Viewport,
    mesh: &ClipMesh<'_>,
    options: &RasterOptions,
    mut depth: Option<&mut DepthBuffer>,
    sink: &mut S,
) -> Result<RasterStats, RasterError> {
    let n = mesh.attributes_per_vertex;
    if n > MAX_ATTRIBUTES || Some(mesh.attributes.len()) != mesh.positions.len().checked_mul(n) {
        return Err(RasterError::Attributes);
    }
    if options.depth_test {
        match &depth {
            Some(d) if d.viewport == viewport => {}
            _ => return Err(RasterError::BufferSize),
        }
    } else {
        depth = None;
    }
    let mut verts = Vec::new();
    pipeline::prepare(viewport, mesh.positions, &mut verts);
    let pipe = Pipe {
        vp: viewport,
        cull: options.cull,
        positions: mesh.positions,
        verts: &verts,
        triangles: mesh.triangles,
    };
    let mut band = Band {
        rect: clamp_rect(viewport, options.scissor),
        x0: 0,
        y0: 0,
        stride: viewport.width as usize,
        depth: depth.map(|d| d.data.as_mut_slice()),
    };
    let mut emit = AttrEmit {
        n,
        attributes: mesh.attributes,
        triangles: mesh.triangles,
        sink,
        buf: [0.0; MAX_ATTRIBUTES],
    };
    Ok(pipe.run(&mut band, &mut emit))
}

/// The scissor clamped to the viewport (the whole viewport when `None`).
pub(crate) fn clamp_rect(vp: Viewport, scissor: Option<Rect>) -> Rect {
    let sc = scissor.unwrap_or(Rect {
        x0: 0,
        y0: 0,
        x1: vp.width,
        y1: vp.height,
    });
    Rect {
        x0: sc.x0.min(vp.width),
        y0: sc.y0.min(vp.height),
        x1: sc.x1.min(vp.width),
        y1: sc.y1.min(vp.height),
    }
}

/// Interpolates a [`ClipMesh`]'s attributes for a [`FragmentSink`].
struct AttrEmit<'a, S: ?Sized> {
    n: usize,
    attributes: &'a [f32],
    triangles: &'a [[u32; 3]],
    sink: &'a mut S,
    buf: [f32; MAX_ATTRIBUTES],
}

impl<S: FragmentSink + ?Sized> Emit for AttrEmit<'_, S> {
    #[inline]
    fn emit(&mut self, _i: usize, x: u32, y: u32, tri: u32, z: f32, b: [f32; 3]) {
        let n = self.n;
        let Some(t) = self.triangles.get(tri as usize) else {
            return;
        };
        let a = |k: usize| {
            let s = t[k] as usize * n;
            self.attributes.get(s..s + n)
        };
        // Indices were checked against the positions, and attributes.len() = positions·n.
        if let (Some(a0), Some(a1), Some(a2)) = (a(0), a(1), a(2)) {
            for (((o, a0), a1), a2) in self.buf.iter_mut().zip(a0).zip(a1).zip(a2) {
                *o = b[0] * a0 + b[1] * a1 + b[2] * a2;
            }
        }
        self.sink
            .fragment(x, y, z, self.buf.get(..n).unwrap_or(&[]));
    }
}

/// Marks a sample no triangle covers in [`VisibilityBuffer::triangles`].
pub const NO_TRIANGLE: u32 = u32::MAX;

/// A visibility buffer: per pixel the depth, the index of the nearest triangle and its
/// perspective-correct barycentrics — so that shading happens once per visible pixel, after
/// rasterization, with any number of attributes.
///
/// A pixel is covered exactly when its depth is below `1.0` (fragments at depth `1.0` never
/// pass the strict test against the cleared value); [`VisibilityBuffer::triangles`] and
/// [`VisibilityBuffer::barycentrics`] are meaningful only there (elsewhere they keep whatever
/// an earlier frame left, and [`VisibilityBuffer::clear`] only resets the depth).
#[derive(Clone, Debug, PartialEq)]
pub struct VisibilityBuffer {
    viewport: Viewport,
    depth: Vec<f32>,
    tri: Vec<u32>,
    bary: Vec<[f32; 2]>,
}

impl VisibilityBuffer {
    /// A cleared buffer for `viewport`.
    #[must_use]
    pub fn new(viewport: Viewport) -> Self {
        let n = viewport.pixels();
        Self {
            viewport,
            depth: vec![1.0; n],
            tri: vec![NO_TRIANGLE; n],
            bary: vec![[0.0; 2]; n],
        }
    }
    /// The viewport.
    #[must_use]
    pub fn viewport(&self) -> Viewport {
        self.viewport
    }
    /// Reset every depth to `1.0` (uncovered).
    pub fn clear(&mut self) {
        self.depth.fill(1.0);
    }
    /// Row-major depth `z/w`; `1.0` where nothing is drawn.
    #[must_use]
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }
    /// Row-major triangle indices (valid where the depth is below `1.0`).
    #[must_use]
    pub fn triangles(&self) -> &[u32] {
        &self.tri
    }
    /// Row-major barycentrics `(b1, b2)` of the triangle's second and third vertex
    /// (`b0 = 1 − b1 − b2`), perspective-correct (valid where the depth is below `1.0`).
    #[must_use]
    pub fn barycentrics(&self) -> &[[f32; 2]] {
        &self.bary
    }
    /// What pixel `(x, y)` shows: `(triangle, [b0, b1, b2], depth)`, `None` outside or where
    /// nothing is drawn.
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> Option<(u32, [f32; 3], f32)> {
        if x >= self.viewport.width || y >= self.viewport.height {
            return None;
        }
        let i = y as usize * self.viewport.width as usize + x as usize;
        let d = *self.depth.get(i)?;
        if d >= 1.0 {
            return None;
        }
        let [b1, b2] = *self.bary.get(i)?;
        Some((*self.tri.get(i)?, [1.0 - b1 - b2, b1, b2], d))
    }

    /// Rasterize clip-space `positions` and `triangles` with a depth test into this buffer
    /// (`options.depth_test` is ignored: a visibility buffer always tests). Bad triangles are
    /// skipped and counted, as in [`draw`]; never panics.
    pub fn draw(
        &mut self,
        positions: &[[f32; 4]],
        triangles: &[[u32; 3]],
        options: &RasterOptions,
    ) -> RasterStats {
        let mut verts = Vec::new();
        pipeline::prepare(self.viewport, positions, &mut verts);
        let pipe = Pipe {
            vp: self.viewport,
            cull: options.cull,
            positions,
            verts: &verts,
            triangles,
        };
        let rect = clamp_rect(self.viewport, options.scissor);
        draw_visibility_band(
            &pipe,
            rect,
            0,
            &mut self.depth,
            &mut self.tri,
            &mut self.bary,
        )
    }

    /// The buffers as mutable slices, for drawing row bands in parallel.
    pub(crate) fn parts_mut(&mut self) -> (&mut [f32], &mut [u32], &mut [[f32; 2]]) {
        (&mut self.depth, &mut self.tri, &mut self.bary)
    }
}

/// Draw `pipe` into the rows `rect` of band buffers that start at row `y0`.
pub(crate) fn draw_visibility_band(
    pipe: &Pipe<'_>,
    rect: Rect,
    y0: u32,
    depth: &mut [f32],
    tri: &mut [u32],
    bary: &mut [[f32; 2]],
) -> RasterStats {
    let mut band = Band {
        rect,
        x0: 0,
        y0,
        stride: pipe.vp.width as usize,
        depth: Some(depth),
    };
    let mut emit = VisEmit { tri, bary };
    pipe.run(&mut band, &mut emit)
}

struct VisEmit<'a> {
    tri: &'a mut [u32],
    bary: &'a mut [[f32; 2]],
}

impl Emit for VisEmit<'_> {
    #[inline]
    fn emit(&mut self, i: usize, _x: u32, _y: u32, tri: u32, _z: f32, b: [f32; 3]) {
        if let (Some(t), Some(w)) = (self.tri.get_mut(i), self.bary.get_mut(i)) {
            *t = tri;
            *w = [b[1], b[2]];
        }
    }
}

/// Draw the triangles of each list of `lists` in turn (ascending triangle indices, as binned)
/// into the pixels `rect` of tile buffers whose index of pixel `(x, y)` is
/// `(y − rect.y0)·(rect.x1 − rect.x0) + (x − rect.x0)`: there, the same depth, triangle and
/// barycentrics as [`draw_visibility_band`] of every triangle gives.
pub(crate) fn draw_visibility_tile(
    pipe: &Pipe<'_>,
    lists: &[&[u32]],
    rect: Rect,
    depth: &mut [f32],
    tri: &mut [u32],
    bary: &mut [[f32; 2]],
) {
    draw_tile_with(pipe, lists, rect, depth, &mut VisEmit { tri, bary });
}

/// [`draw_visibility_tile`] with any [`Emit`]: the same fragments (the same depth test, in
/// the same order), handed to `emit` instead of stored as triangle and barycentrics.
pub(crate) fn draw_tile_with<E: Emit>(
    pipe: &Pipe<'_>,
    lists: &[&[u32]],
    rect: Rect,
    depth: &mut [f32],
    emit: &mut E,
) {
    let mut band = Band {
        rect,
        x0: rect.x0,
        y0: rect.y0,
        stride: rect.x1.saturating_sub(rect.x0) as usize,
        depth: Some(depth),
    };
    for ids in lists {
        pipe.draw_ids(ids, &mut band, emit);
    }
}

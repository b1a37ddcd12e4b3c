//! PRT shading, tone mapping and image output (`no_std` + `alloc`).
//!
//! A frame is rendered in three phases, each reusable on its own (a relight under a new light
//! needs [`Renderer::relight`] and [`Renderer::resolve`] only if the camera did not move; a new
//! camera needs a new [`Renderer`]):
//!
//! 1. [`Renderer::relight`] — per-vertex work: for [`Shading::Vertex`], the exit radiance of
//!    every vertex from its transfer and the light ([`Transfer::exit_radiance_into`]); for
//!    [`Shading::Irradiance`] and the normal view, world-space vertex normals. Validates the
//!    scene (light, albedo, that the transfer belongs to the mesh).
//! 2. [`Renderer::rasterize`] — the mesh, transformed by `model` and the camera, into a
//!    [`VisibilityBuffer`] of `ssaa × ssaa` samples per
//!    pixel: per sample the nearest triangle and its perspective-correct barycentrics.
//! 3. [`Renderer::resolve`] — each covered sample is shaded once (no overdraw shading), the
//!    samples of a pixel are averaged (box filter) **in linear light**, then exposure
//!    (`× 2^EV`), the tone map ([`ToneMap`]), and the exact sRGB encoding into an opaque
//!    [`tiny_skia::Pixmap`] (alpha 255, so premultiplied equals straight).
//!
//! ## Shading ([`Shading`])
//! - `Vertex`: exit radiance per vertex, interpolated perspective-correctly.
//! - `Pixel`: the transfer vector (9 or 16 coefficients, 1 or 3 channels; order-3 IR is 48
//!   floats, which is why shading reads the visibility buffer rather than interpolated raster
//!   attributes) interpolated per sample and dotted with the light there. The result equals
//!   `Vertex` up to rounding when the mesh has no per-vertex albedo (both are linear in the
//!   transfer); with per-vertex albedo the product is taken per pixel.
//! - `Irradiance`: Ramamoorthi–Hanrahan irradiance `E(n) = nᵀ M n` of the light's order-2 part
//!   at the interpolated, renormalised world normal, times `albedo/π`. No transfer needed; no
//!   shadows.
//! - `Normals`, `Depth`: debug views producing display values in `[0, 1]` (`0.5 + 0.5 n` of the
//!   world normal; grey by view distance, 1 at the near plane, 0 at the far plane), encoded
//!   with the sRGB curve but without exposure or tone map.
//!
//! **Albedo**: the mesh's per-vertex albedo (white without one) times [`Scene::albedo`]. For
//! DU and DS transfer that is the `ρ` of `ρ/π ⟨L, T⟩`. An IR transfer has the mesh's albedo
//! baked into its bounces; [`Scene::albedo`] then multiplies its result as a tint (exact for the
//! direct part, an approximation for the bounced light, which would need a new precompute).
//! Internally the scene albedo is folded into the light (`ρ L` per channel), which is exact.
//!
//! ## Frames and light
//! The world frame is right-handed, `+Y` up (the meshes' frame); the camera looks down its
//! `−Z`. [`Scene::light`] is linear RGB radiance in **world space**, order 3 (16 coefficients,
//! truncated to 9 for an order-2 transfer), in the SH convention of `CONVENTIONS.md`. The
//! transfer is in the mesh's model space, so `model` should be a rigid motion (plus uniform
//! scale) for PRT shading to be right; irradiance and the debug normals use the world normal
//! (the inverse transpose of `model`'s linear part).
//!
//! ## Output
//! Radiance → `× 2^exposure` → tone map → `[0, 1]` → sRGB code by the IEC 61966-2-1 curve,
//! **correctly rounded for every `f32`** ([`SrgbEncoder`], equal to the `f64` reference
//! [`srgb_u8_reference`]; NaN → 0). Backgrounds ([`Background`]): a constant colour (radiance,
//! through the same exposure and tone map, averaged with the covered samples in linear light);
//! a vertical gradient drawn with tiny-skia's `LinearGradient` between the display values of
//! its two colours — so it is interpolated in display (sRGB-coded) space, and a partly covered
//! pixel mixes the tone-mapped object with the decoded gradient by coverage; or the
//! environment, the light's SH reconstruction along a world view ray: each uncovered
//! sample's ray in a partly covered pixel, and the pixel centre's ray in a pixel no sample
//! covers (evaluated once there, not `ssaa²` times: with supersampling such a pixel shows the
//! environment at its centre rather than the box average over its samples, which differ by a
//! second-order term in the pixel's angular size; without supersampling the two are the
//! same).
//!
//! [`Renderer::render`] runs phase 1, then phases 2 and 3 fused, tile by tile (see there): the
//! same pixmap and counts, without the full-size visibility buffer; [`Renderer::draw`] is the
//! fused part alone (after a [`Renderer::relight`]).
//!
//! ## Threads
//! With the `parallel` feature, `threads` row bands are rasterized and resolved in parallel
//! (`0`: one band per thread of rayon's current pool; `n > 1`: a pool of `n` threads owned by
//! the renderer); [`Renderer::render`] bins chunks of triangles and draws strips of tiles in
//! parallel. Rasterization and shading depend only on the triangle and the sample, never
//! on the band or tile, and every tile receives its triangles in index order, so the pixmap
//! is **bit-identical** for every thread count. Without `parallel` `threads` is ignored (one
//! band).
//!
//! ## Bad input
//! Every problem is a [`RenderError`] naming it, never a panic: zero or too large size
//! (including after supersampling: [`RasterError::TooLarge`] when `width·ssaa` or
//! `height·ssaa` exceeds [`MAX_DIMENSION`](crate::raster::MAX_DIMENSION) or their product
//! [`MAX_PIXELS`](crate::raster::MAX_PIXELS)), an unusable camera (`eye == target`, field of
//! view `0` or `≥ 180°`, NaN), a non-finite or singular model matrix, a non-finite exposure or
//! background, `ssaa ∉ {1, 2, 4}`, a non-finite light or a negative/non-finite albedo, a missing
//! transfer for `Vertex`/`Pixel` shading, a transfer for another mesh (vertex count or
//! [`Mesh::content_hash`]), phases called out of order. Bad triangles are skipped and counted
//! ([`RasterStats`]).
//!
//! ## Example
//! ```
//! use shlight_core::light::Light;
//! use shlight_core::{ShRgb, Vec3};
//! use shlight_raster::Mesh;
//! use shlight_raster::render::{RenderOptions, Renderer, Scene, SceneTransfer, Shading};
//!
//! let mesh = Mesh::bunny();
//! let light: ShRgb<16> = Light::directional(Vec3::new(0.3, 1.0, 0.5), [1.0; 3], 3.0)?.sh();
//! let mut options = RenderOptions::framing(&mesh, 64, 48)?;
//! options.shading = Shading::Irradiance;
//! let scene = Scene { mesh: &mesh, transfer: SceneTransfer::None, light: &light, albedo: [0.8; 3] };
//! let mut renderer = Renderer::new(options)?;
//! let image = renderer.render(&scene)?;
//! assert_eq!((image.width(), image.height()), (64, 48));
//! assert!(image.pixels().iter().all(|p| p.alpha() == 255));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The rasterizer over renderer `$r`'s projected vertices, for viewport `$vp` and triangles
/// `$tris` (a macro rather than a method, so that it borrows only those fields).
macro_rules! pipe {
    ($r:expr, $vp:expr, $tris:expr) => {
        crate::raster::pipeline::Pipe {
            vp: $vp,
            cull: $r.options.cull,
            positions: &$r.clip,
            verts: &$r.verts,
            triangles: $tris,
        }
    };
}

mod output;
mod par;
mod relight;
mod renderer;
mod resolve;
mod shade;
mod tiled;

pub use output::{SrgbEncoder, srgb_decode_f64, srgb_encode_f64, srgb_u8_reference};

use crate::Mesh;
use crate::Vec3;
use crate::raster::pipeline::PVert;
use crate::raster::{
    Camera, CameraError, Cull, Mat4, RasterError, RasterStats, Rect, VisibilityBuffer,
};
use crate::transfer::Transfer;
use alloc::vec::Vec;
use output::Display;
use shlight_core::ShRgb;
use shlight_core::irradiance::IrradianceMatrix;
use tiny_skia::{Pixmap, PremultipliedColorU8};

/// How linear radiance becomes display values (after exposure). See [`ToneMap::apply`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToneMap {
    /// Clamp to `[0, 1]`.
    None,
    /// Reinhard, `x / (1 + x)` per channel.
    Reinhard,
    /// Narkowicz's (2015) ACES filmic fit, `x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)`.
    #[default]
    Aces,
}

/// What a pixel shows (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// Exit radiance per vertex (transfer · light), interpolated.
    #[default]
    Vertex,
    /// Transfer interpolated, dot with the light per pixel.
    Pixel,
    /// Ramamoorthi–Hanrahan irradiance from the interpolated normal, no PRT.
    Irradiance,
    /// Debug: the world normal as colour, `0.5 + 0.5 n`.
    Normals,
    /// Debug: view distance as grey (white at the near plane).
    Depth,
}

/// What uncovered pixels show.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Background {
    /// A constant linear RGB radiance (through exposure and tone map like the object).
    Color([f32; 3]),
    /// A vertical gradient from `top` to `bottom` (linear RGB radiance, each through exposure
    /// and tone map), drawn with tiny-skia between their display values.
    Gradient {
        /// Colour at the top edge.
        top: [f32; 3],
        /// Colour at the bottom edge.
        bottom: [f32; 3],
    },
    /// The light itself, seen through each uncovered sample (through the pixel centre when
    /// nothing covers the pixel; see the [module docs](self#output)).
    #[default]
    Environment,
}

/// Everything about a frame except the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The camera.
    pub camera: Camera,
    /// Model → world transform.
    pub model: Mat4,
    /// Supersampling per axis: 1, 2 or 4.
    pub ssaa: u32,
    /// Backface culling.
    pub cull: Cull,
    /// Shading mode.
    pub shading: Shading,
    /// Exposure in EV: radiance is scaled by `2^exposure` before tone mapping.
    pub exposure: f32,
    /// Tone map.
    pub tonemap: ToneMap,
    /// Background.
    pub background: Background,
    /// Row bands rendered in parallel: `0` all of rayon's threads, `1` single-threaded.
    pub threads: usize,
}

impl RenderOptions {
    /// The default field of view of [`RenderOptions::framing`], degrees.
    pub const DEFAULT_FOV_DEG: f32 = 40.0;

    /// `width × height` with the camera of
    /// [`Camera::frame_mesh`]`(mesh, 40°, width / height)`, identity model, no supersampling,
    /// back-face culling, per-vertex shading, exposure 0, ACES, the environment as background,
    /// one thread.
    ///
    /// # Errors
    /// [`RenderError::Raster`] for a zero size; [`RenderError::Camera`] as `frame_mesh`.
    pub fn framing(mesh: &Mesh, width: u32, height: u32) -> Result<Self, RenderError> {
        if width == 0 || height == 0 {
            return Err(RenderError::Raster(RasterError::ZeroSize));
        }
        let aspect = width as f32 / height as f32;
        let camera = Camera::frame_mesh(mesh, Self::DEFAULT_FOV_DEG, aspect)?;
        Ok(Self {
            width,
            height,
            camera,
            model: Mat4::IDENTITY,
            ssaa: 1,
            cull: Cull::Back,
            shading: Shading::Vertex,
            exposure: 0.0,
            tonemap: ToneMap::Aces,
            background: Background::Environment,
            threads: 1,
        })
    }
}

/// A per-vertex transfer of either order, as the scene uses it.
#[derive(Clone, Copy, Debug, Default)]
pub enum SceneTransfer<'a> {
    /// No transfer (irradiance and debug shading only).
    #[default]
    None,
    /// Order 2.
    Order2(&'a Transfer<9>),
    /// Order 3.
    Order3(&'a Transfer<16>),
}

impl SceneTransfer<'_> {
    /// `(vertex count, mesh hash, address)` of the transfer, `None` without one.
    fn identity(&self) -> Option<(usize, u64, usize)> {
        match self {
            Self::None => None,
            Self::Order2(t) => Some((
                t.vertex_count(),
                t.info().mesh_hash,
                core::ptr::from_ref(*t) as usize,
            )),
            Self::Order3(t) => Some((
                t.vertex_count(),
                t.info().mesh_hash,
                core::ptr::from_ref(*t) as usize,
            )),
        }
    }
}

/// What is drawn and how it is lit.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a> {
    /// The mesh.
    pub mesh: &'a Mesh,
    /// Its transfer (needed for [`Shading::Vertex`] and [`Shading::Pixel`]).
    pub transfer: SceneTransfer<'a>,
    /// Linear RGB radiance in world space, order 3 (truncated for an order-2 transfer).
    pub light: &'a ShRgb<16>,
    /// Albedo multiplying the mesh's per-vertex albedo (white if it has none); finite, `≥ 0`.
    pub albedo: [f32; 3],
}

/// Why a frame could not be rendered.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum RenderError {
    /// The camera is unusable (e.g. `eye == target`, field of view `0` or `≥ 180°`, NaN).
    Camera(CameraError),
    /// The image size is zero ([`RasterError::ZeroSize`]) or too large, also after
    /// supersampling ([`RasterError::TooLarge`]).
    Raster(RasterError),
    /// `ssaa` is not 1, 2 or 4.
    Ssaa(u32),
    /// The model matrix has a non-finite entry or a singular linear part.
    Model,
    /// The exposure is not finite.
    Exposure,
    /// A background colour is not finite.
    Background,
    /// The thread pool could not be created.
    Threads,
    /// A light coefficient is not finite.
    Light,
    /// A scene albedo component is negative or not finite.
    Albedo,
    /// The shading mode needs a transfer and the scene has none.
    MissingTransfer(Shading),
    /// The transfer has another vertex count than the mesh.
    TransferVertices {
        /// The mesh's vertex count.
        mesh: usize,
        /// The transfer's.
        transfer: usize,
    },
    /// The transfer was computed for another mesh (its recorded content hash differs).
    TransferMesh {
        /// [`Mesh::content_hash`] of the mesh.
        mesh: u64,
        /// The hash the transfer records.
        transfer: u64,
    },
    /// [`Renderer::rasterize`] or [`Renderer::resolve`] was called before the earlier phases
    /// for this mesh and shading.
    OutOfOrder,
}

impl From<CameraError> for RenderError {
    fn from(e: CameraError) -> Self {
        Self::Camera(e)
    }
}

impl From<RasterError> for RenderError {
    fn from(e: RasterError) -> Self {
        Self::Raster(e)
    }
}

impl core::fmt::Display for RenderError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Camera(e) => write!(f, "camera: {e}"),
            Self::Raster(e) => write!(f, "image size: {e}"),
            Self::Ssaa(s) => write!(f, "supersampling must be 1, 2 or 4, not {s}"),
            Self::Model => f.write_str("model matrix is not finite or not invertible"),
            Self::Exposure => f.write_str("exposure is not finite"),
            Self::Background => f.write_str("background colour is not finite"),
            Self::Threads => f.write_str("could not create the thread pool"),
            Self::Light => f.write_str("light has a non-finite coefficient"),
            Self::Albedo => f.write_str("albedo must be finite and non-negative"),
            Self::MissingTransfer(s) => write!(f, "{s:?} shading needs a transfer"),
            Self::TransferVertices { mesh, transfer } => write!(
                f,
                "transfer has {transfer} vertices but the mesh has {mesh}"
            ),
            Self::TransferMesh { mesh, transfer } => write!(
                f,
                "transfer was computed for mesh {transfer:016x}, not this mesh {mesh:016x}"
            ),
            Self::OutOfOrder => {
                f.write_str("render phases out of order: relight, rasterize, then resolve")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RenderError {}

/// Identity of the mesh a phase ran for: address, vertex and triangle counts, shading.
type PhaseKey = (usize, usize, usize);

fn key(mesh: &Mesh) -> PhaseKey {
    (
        core::ptr::from_ref(mesh) as usize,
        mesh.vertex_count(),
        mesh.triangle_count(),
    )
}

/// The camera data a sample's world view ray needs.
#[derive(Clone, Copy, Debug)]
struct Rays {
    /// Camera right, up and forward in world space.
    s: Vec3,
    u: Vec3,
    f: Vec3,
    /// `1/P00`, `1/P11` of the projection.
    ix: f32,
    iy: f32,
}

/// Per-frame data the resolve reads.
#[derive(Debug)]
struct Frame {
    /// Output size and supersampling.
    width: u32,
    height: u32,
    ssaa: u32,
    display: Display,
    rays: Rays,
    /// `(a, b, near, far)` of the depth view.
    depth_view: (f64, f64, f64, f64),
    /// Per-vertex exit radiance (vertex shading).
    radiance: Vec<[f32; 3]>,
    /// World normals (irradiance, normals).
    normals: Vec<Vec3>,
    /// The light with the scene albedo folded in, order 3 and its order-2 truncation.
    light16: ShRgb<16>,
    light9: ShRgb<9>,
    /// The unscaled light (environment background).
    env: ShRgb<16>,
    irradiance: [IrradianceMatrix; 3],
    /// Background pixel (colour), or the gradient's pixel per row.
    bg_pixel: PremultipliedColorU8,
    bg_rows: Vec<PremultipliedColorU8>,
    /// Samples the last rasterization may have covered: outside, the depth is 1.
    covered: Rect,
}

/// Reusable buffers and settings for rendering frames of one size and camera.
#[derive(Debug)]
pub struct Renderer {
    options: RenderOptions,
    /// World → clip · model.
    mvp: Mat4,
    /// Linear part of the inverse transpose of the model (world normals), row-major.
    normal_matrix: [[f32; 3]; 3],
    vis: VisibilityBuffer,
    pixmap: Pixmap,
    frame: Frame,
    clip: Vec<[f32; 4]>,
    verts: Vec<PVert>,
    stats: RasterStats,
    relit: Option<PhaseKey>,
    rasterized: Option<PhaseKey>,
    /// The last rasterization was [`Renderer::render`]'s binning (the visibility buffer was
    /// not drawn): resolve tile by tile.
    binned: bool,
    /// The tiles of the binning.
    grid: Option<crate::raster::pipeline::TileGrid>,
    /// Per chunk of triangles and tile, the triangles that may cover the tile.
    bins: Vec<Vec<u32>>,
    /// Per tile: the pixmap holds exactly the plain background there (written by the tiled
    /// resolve; cleared by every other write).
    bg_tiles: Vec<bool>,
    /// Samples the last rasterization may have covered (the rest of the depth is 1).
    dirty: Rect,
    /// `(mesh address, transfer address)` whose hashes were checked equal.
    verified: Option<(usize, usize)>,
    #[cfg(feature = "parallel")]
    pool: Option<rayon::ThreadPool>,
}

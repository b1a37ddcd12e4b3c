//! The fused, tiled frame of [`Renderer::render`]: the triangles are binned to screen tiles
//! once, then each tile is rasterized into a small visibility buffer that stays in cache and
//! resolved straight into the pixmap. With per-vertex shading, one sample per pixel and a
//! colour background (the common relight frame) a tile binned few triangles for its size
//! (at most one per [`FORWARD_MIN_PIXELS`] samples) holds shaded samples instead: each
//! fragment's radiance is interpolated as it is drawn, four pixels at a time in SIMD lanes
//! ([`VertexEmit`]), into red, green and blue planes, and the resolve only tone maps and
//! encodes them (in place where 16 pixels in a row are all covered, taking the background
//! where not). Tiles of many small triangles keep the visibility buffer (spans of a pixel or
//! two fill few lanes, and overdrawn fragments would be shaded for nothing).
//!
//! Same pixels as the separate phases, bit for bit: a sample's coverage, depth and
//! barycentrics depend only on the triangle and the sample (never on the rectangle drawn or
//! on which pixels share its SIMD lanes), each tile receives its triangles in ascending index
//! order (so the strict depth test keeps the same fragment on ties), the shaded samples are
//! what the resolve computes from the visibility samples, and the resolve of a pixel reads
//! only that pixel's samples.

use super::resolve::{InRaster, Resolve, Target, VisView, shaded_in_raster};
use super::shade::{VertexEmit, make_shader};
use super::{RenderError, Renderer, Scene, key};
use crate::raster::pipeline::TileGrid;
use crate::raster::{RasterStats, Rect, draw_tile_with, draw_visibility_tile};
use alloc::vec;
use alloc::vec::Vec;
use tiny_skia::Pixmap;

/// `log2` of the tile width in samples (128: a multiple of every supersampling factor).
pub(super) const TILE_W_LOG2: u32 = 7;
/// `log2` of the tile height in samples (32).
pub(super) const TILE_H_LOG2: u32 = 5;
/// Tile width in samples.
pub(super) const TILE_W: u32 = 1 << TILE_W_LOG2;
/// Tile height in samples.
pub(super) const TILE_H: u32 = 1 << TILE_H_LOG2;

/// `a + b`, count by count.
#[cfg(feature = "parallel")]
pub(super) fn add_stats(a: RasterStats, b: RasterStats) -> RasterStats {
    RasterStats {
        drawn: a.drawn + b.drawn,
        culled: a.culled + b.culled,
        clipped: a.clipped + b.clipped,
        outside: a.outside + b.outside,
        skipped: a.skipped + b.skipped,
    }
}

/// Tiles binned at most one triangle per this many samples are shaded as their fragments
/// are drawn (when the frame allows it); denser ones go through the visibility buffer.
const FORWARD_MIN_PIXELS: usize = 32;

/// One tile's buffers, reused from tile to tile: depth, the visibility samples (triangle,
/// barycentrics) and, for per-vertex shading, the shaded red, green and blue planes.
struct TileBuffers {
    depth: Vec<f32>,
    tri: Vec<u32>,
    bary: Vec<[f32; 2]>,
    planes: [Vec<f32>; 3],
}

impl TileBuffers {
    fn new(shaded: bool) -> Self {
        let n = (TILE_W * TILE_H) as usize;
        let p = if shaded { n } else { 0 };
        Self {
            depth: vec![1.0; n],
            tri: vec![0; n],
            bary: vec![[0.0; 2]; n],
            planes: [vec![0.0; p], vec![0.0; p], vec![0.0; p]],
        }
    }
}

impl Renderer {
    /// The vertex stage and the binning of `render`: clip-space positions, projected
    /// vertices, and per tile the triangles that may cover it. Sets the counts.
    pub(super) fn bin(&mut self, scene: &Scene<'_>) -> Result<RasterStats, RenderError> {
        let mesh = scene.mesh;
        self.start_drawing(mesh)?;
        let vp = self.vis.viewport();
        let grid = TileGrid::new(vp, TILE_W_LOG2, TILE_H_LOG2);
        let tris = mesh.triangles();
        // One list per tile and chunk of triangles; chunk `c` holds triangles
        // `c·per..(c+1)·per`, so reading a tile's lists in chunk order is triangle order.
        let chunks = self.bands().clamp(1, MAX_CHUNKS);
        let per = tris.len().div_ceil(chunks).max(1);
        let nt = grid.len();
        self.bins.resize_with(chunks * nt, Vec::new);
        self.bins.truncate(chunks * nt);
        for b in &mut self.bins {
            b.clear();
        }
        let pipe = pipe!(self, vp, tris);
        let job = |c: usize, bins: &mut [Vec<u32>]| {
            let first = c.saturating_mul(per).min(tris.len());
            let last = first.saturating_add(per).min(tris.len());
            pipe.bin(first, tris.get(first..last).unwrap_or(&[]), &grid, bins)
        };
        let stats = {
            #[cfg(feature = "parallel")]
            {
                use rayon::prelude::*;
                if chunks > 1 {
                    let mut run = || {
                        self.bins
                            .par_chunks_mut(nt.max(1))
                            .enumerate()
                            .map(|(c, b)| job(c, b))
                            .collect::<Vec<_>>()
                    };
                    let all = match &self.pool {
                        Some(p) => p.install(run),
                        None => run(),
                    };
                    all.into_iter().fold(RasterStats::default(), add_stats)
                } else {
                    job(0, &mut self.bins)
                }
            }
            #[cfg(not(feature = "parallel"))]
            {
                job(0, &mut self.bins)
            }
        };
        self.grid = Some(grid);
        self.stats = stats;
        self.binned = true;
        self.rasterized = Some(key(mesh));
        Ok(stats)
    }

    /// Rasterize and resolve tile by tile (after [`Renderer::bin`]).
    pub(super) fn resolve_tiled(&mut self, scene: &Scene<'_>) -> Result<&Pixmap, RenderError> {
        let Some(grid) = self.grid else {
            return Err(RenderError::OutOfOrder);
        };
        let f = &self.frame;
        let shader = make_shader(f, self.options.shading, scene)?;
        let vp = self.vis.viewport();
        let pipe = pipe!(self, vp, scene.mesh.triangles());
        let s = f.ssaa.max(1);
        let nt = grid.len();
        let chunks = self.bins.len() / nt.max(1);
        let bins = &self.bins;
        let width = f.width as usize;
        let strip_rows = (grid.th / s).max(1) as usize;
        let background = self.options.background;
        let shaded = shaded_in_raster(f, &shader, background);
        let shader = &shader;
        let pipe = &pipe;
        // Strip `ty` of tiles: output rows `ty·th/s ..`.
        // Tiles whose pixels hold exactly the plain background (the colour or gradient, which
        // are fixed for the renderer) from an earlier frame need not be written again.
        self.bg_tiles.resize(nt, false);
        let strip = move |b: &mut TileBuffers,
                          ty: usize,
                          out: &mut [tiny_skia::PremultipliedColorU8],
                          plain: &mut [bool]| {
            let empty = Resolve {
                f,
                vis: VisView {
                    depth: &[],
                    tri: &[],
                    bary: &[],
                    stride: 0,
                    sx0: 0,
                    sy0: 0,
                    covered: Rect {
                        x0: 0,
                        y0: 0,
                        x1: 0,
                        y1: 0,
                    },
                },
                shader,
                background,
            };
            let mut target = Target {
                out,
                stride: width,
                y0: ty * strip_rows,
            };
            for tx in 0..grid.nx {
                let t = ty * grid.nx as usize + tx as usize;
                let sr = grid.rect(vp, tx, ty as u32);
                let pr = Rect {
                    x0: sr.x0 / s,
                    y0: sr.y0 / s,
                    x1: sr.x1 / s,
                    y1: sr.y1 / s,
                };
                let mut lists: [&[u32]; MAX_CHUNKS] = [&[]; MAX_CHUNKS];
                let mut count = 0usize;
                for (c, l) in lists.iter_mut().enumerate().take(chunks) {
                    *l = bins.get(c * nt + t).map_or(&[], Vec::as_slice);
                    count += l.len();
                }
                let any = count > 0;
                let stride = (sr.x1 - sr.x0) as usize;
                let n = stride * (sr.y1 - sr.y0) as usize;

                let was_plain = plain.get(tx as usize).copied().unwrap_or(false);
                if !any && (was_plain || empty.empty(pr, &mut target)) {
                    if let Some(p) = plain.get_mut(tx as usize) {
                        *p = true;
                    }
                    continue;
                }
                if let Some(p) = plain.get_mut(tx as usize) {
                    *p = false;
                }
                let Some(depth) = b.depth.get_mut(..n) else {
                    continue;
                };
                depth.fill(1.0);
                let lists = lists.get(..chunks).unwrap_or(&[]);
                let view = |depth, tri, bary| VisView {
                    depth,
                    tri,
                    bary,
                    stride,
                    sx0: sr.x0 as usize,
                    sy0: sr.y0 as usize,
                    covered: pr,
                };
                // Shading as the fragments are drawn pays off for triangles of many pixels
                // (a span's SIMD lanes full, little overdraw); a tile of many small ones
                // keeps the visibility buffer. The same pixels either way.
                let forward = count.saturating_mul(FORWARD_MIN_PIXELS) <= n;
                if let (Some(InRaster { bg, tris, radiance }), true) = (shaded, forward) {
                    // Per-vertex radiance interpolated as the fragments are drawn.
                    let [p0, p1, p2] = &mut b.planes;
                    let (Some(p0), Some(p1), Some(p2)) =
                        (p0.get_mut(..n), p1.get_mut(..n), p2.get_mut(..n))
                    else {
                        continue;
                    };
                    if any {
                        let mut emit =
                            VertexEmit::new(tris, radiance, [&mut *p0, &mut *p1, &mut *p2]);
                        draw_tile_with(pipe, lists, sr, depth, &mut emit);
                    }
                    let r = Resolve {
                        f,
                        vis: view(depth, &[], &[]),
                        shader,
                        background,
                    };
                    r.pixels_shaded(pr, &mut target, bg, [p0, p1, p2]);
                    continue;
                }
                let (Some(tri), Some(bary)) = (b.tri.get_mut(..n), b.bary.get_mut(..n)) else {
                    continue;
                };
                if any {
                    draw_visibility_tile(pipe, lists, sr, depth, tri, bary);
                }
                let r = Resolve {
                    f,
                    vis: view(depth, tri, bary),
                    shader,
                    background,
                };
                r.pixels(pr, &mut target);
            }
        };
        let bands = self.bands();
        let pixels = self.pixmap.pixels_mut();
        let plain = &mut self.bg_tiles;
        let n = strip_rows * width;
        let nx = (grid.nx as usize).max(1);
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            if bands > 1 {
                let mut run = move || {
                    pixels
                        .par_chunks_mut(n.max(1))
                        .zip(plain.par_chunks_mut(nx))
                        .enumerate()
                        .for_each_init(
                            || TileBuffers::new(shaded.is_some()),
                            |b, (ty, (out, p))| strip(b, ty, out, p),
                        );
                };
                match &self.pool {
                    Some(p) => p.install(run),
                    None => run(),
                }
            } else {
                let mut b = TileBuffers::new(shaded.is_some());
                for (ty, (out, p)) in pixels
                    .chunks_mut(n.max(1))
                    .zip(plain.chunks_mut(nx))
                    .enumerate()
                {
                    strip(&mut b, ty, out, p);
                }
            }
        }
        #[cfg(not(feature = "parallel"))]
        let _ = bands;
        #[cfg(not(feature = "parallel"))]
        let mut b = TileBuffers::new(shaded.is_some());
        #[cfg(not(feature = "parallel"))]
        for (ty, (out, p)) in pixels
            .chunks_mut(n.max(1))
            .zip(plain.chunks_mut(nx))
            .enumerate()
        {
            strip(&mut b, ty, out, p);
        }
        Ok(&self.pixmap)
    }
}

/// Most triangle chunks binned separately (threads of the binning).
pub(super) const MAX_CHUNKS: usize = 64;

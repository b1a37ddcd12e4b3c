//! The [`Renderer`]'s three phases (the thread splits are in `par`).

use super::output::Display;
#[cfg(not(feature = "parallel"))]
use super::par::NoPool;
use super::par::{band_rows, for_chunks, par_of, run_bands};
use super::relight::{RELIGHT_CHUNK, exit_radiance_chunk};
use super::resolve::{Resolve, VisView, background_pixels};
use super::shade::make_shader;
use super::{
    Background, Frame, Rays, RenderError, RenderOptions, Renderer, Scene, SceneTransfer, Shading,
    key,
};
use crate::Vec3;
use crate::raster::pipeline::{self, PVert};
use crate::raster::{Mat4, RasterError, RasterStats, Rect, Viewport, VisibilityBuffer};
use alloc::vec::Vec;
use shlight_core::ShRgb;
use shlight_core::irradiance::IrradianceMatrix;
use tiny_skia::Pixmap;

/// The renderer's pool argument of [`par_of`].
macro_rules! pool {
    ($r:expr) => {{
        #[cfg(feature = "parallel")]
        let p = $r.pool.as_ref();
        #[cfg(not(feature = "parallel"))]
        let p = NoPool;
        p
    }};
}

fn finite3(c: &[f32; 3]) -> bool {
    c.iter().all(|v| v.is_finite())
}

/// Cofactor matrix (`det · M⁻ᵀ`) of the model's linear part, sign-corrected so that it maps
/// normals to outward normals; `None` if singular or not finite.
fn normal_matrix(m: &Mat4) -> Option<[[f32; 3]; 3]> {
    let a = |r: usize, c: usize| f64::from(m.cols[c][r]);
    let cof = |r: usize, c: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
        a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1)
    };
    let det = a(0, 0) * cof(0, 0) + a(0, 1) * cof(0, 1) + a(0, 2) * cof(0, 2);
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let s = det.signum() / libm::cbrt(det.abs()).max(f64::MIN_POSITIVE);
    let mut n = [[0.0f32; 3]; 3];
    for (r, row) in n.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (cof(r, c) * s) as f32;
        }
    }
    n.iter().flatten().all(|v| v.is_finite()).then_some(n)
}

impl Renderer {
    /// Validate `options` and allocate the buffers (the sample grid, the pixmap, the sRGB
    /// tables, the background).
    ///
    /// # Errors
    /// [`RenderError::Raster`] (zero size, too large with supersampling),
    /// [`RenderError::Ssaa`], [`RenderError::Camera`], [`RenderError::Model`],
    /// [`RenderError::Exposure`], [`RenderError::Background`], [`RenderError::Threads`].
    pub fn new(options: RenderOptions) -> Result<Self, RenderError> {
        let o = options;
        Viewport::new(o.width, o.height)?;
        if !matches!(o.ssaa, 1 | 2 | 4) {
            return Err(RenderError::Ssaa(o.ssaa));
        }
        let vp = Viewport::new(
            o.width.saturating_mul(o.ssaa),
            o.height.saturating_mul(o.ssaa),
        )?;
        let aspect = o.width as f32 / o.height as f32;
        let view = o.camera.view()?;
        let proj = o.camera.projection(aspect)?;
        if !o.model.is_finite() {
            return Err(RenderError::Model);
        }
        let normal_matrix = normal_matrix(&o.model).ok_or(RenderError::Model)?;
        let mvp = proj.mul(&view).mul(&o.model);
        if !mvp.is_finite() {
            return Err(RenderError::Model);
        }
        if !o.exposure.is_finite() {
            return Err(RenderError::Exposure);
        }
        match o.background {
            Background::Color(c) if !finite3(&c) => return Err(RenderError::Background),
            Background::Gradient { top, bottom } if !(finite3(&top) && finite3(&bottom)) => {
                return Err(RenderError::Background);
            }
            _ => {}
        }
        let display = Display::new(o.exposure, o.tonemap);
        let row = |r: usize| Vec3::new(view.cols[0][r], view.cols[1][r], view.cols[2][r]);
        let rays = Rays {
            s: row(0),
            u: row(1),
            f: -row(2),
            ix: 1.0 / proj.cols[0][0],
            iy: 1.0 / proj.cols[1][1],
        };
        let (pa, pb) = (f64::from(proj.cols[2][2]), f64::from(proj.cols[3][2]));
        let depth_view = (pa, pb, f64::from(o.camera.near), f64::from(o.camera.far));
        let pixmap =
            Pixmap::new(o.width, o.height).ok_or(RenderError::Raster(RasterError::TooLarge))?;
        let (bg_pixel, bg_rows) = background_pixels(&o, &display);
        #[cfg(feature = "parallel")]
        let pool = if o.threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(o.threads)
                    .build()
                    .map_err(|_| RenderError::Threads)?,
            )
        } else {
            None
        };
        Ok(Self {
            options,
            mvp,
            normal_matrix,
            vis: VisibilityBuffer::new(vp),
            pixmap,
            frame: Frame {
                width: o.width,
                height: o.height,
                ssaa: o.ssaa,
                display,
                rays,
                depth_view,
                radiance: Vec::new(),
                normals: Vec::new(),
                light16: ShRgb::ZERO,
                light9: ShRgb::ZERO,
                env: ShRgb::ZERO,
                irradiance: [IrradianceMatrix::default(); 3],
                bg_pixel,
                bg_rows,
                covered: EMPTY_RECT,
            },
            clip: Vec::new(),
            verts: Vec::new(),
            stats: RasterStats::default(),
            relit: None,
            rasterized: None,
            binned: false,
            grid: None,
            bins: Vec::new(),
            bg_tiles: Vec::new(),
            dirty: EMPTY_RECT,
            verified: None,
            #[cfg(feature = "parallel")]
            pool,
        })
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Phase 1: per-vertex work (exit radiance, or the per-pixel inputs).
    ///
    /// Cost: for [`Shading::Vertex`] one 9- or 16-term dot product per vertex and channel
    /// (the transfer is cached; the light changes). The transfer's mesh hash is checked once
    /// per (mesh, transfer) pair by address (a [`Mesh`](crate::Mesh) is immutable); the vertex count every
    /// time.
    ///
    /// # Errors
    /// [`RenderError::Light`], [`RenderError::Albedo`], [`RenderError::MissingTransfer`],
    /// [`RenderError::TransferVertices`], [`RenderError::TransferMesh`].
    pub fn relight(&mut self, scene: &Scene<'_>) -> Result<(), RenderError> {
        self.relit = None;
        if !(scene.light.is_finite()) {
            return Err(RenderError::Light);
        }
        if !scene.albedo.iter().all(|a| a.is_finite() && *a >= 0.0) {
            return Err(RenderError::Albedo);
        }
        let mesh = scene.mesh;
        let shading = self.options.shading;
        if let Some((n, hash, addr)) = scene.transfer.identity() {
            if n != mesh.vertex_count() {
                return Err(RenderError::TransferVertices {
                    mesh: mesh.vertex_count(),
                    transfer: n,
                });
            }
            let pair = (key(mesh).0, addr);
            if self.verified != Some(pair) {
                let h = mesh.content_hash();
                if h != hash {
                    return Err(RenderError::TransferMesh {
                        mesh: h,
                        transfer: hash,
                    });
                }
                self.verified = Some(pair);
            }
        } else if matches!(shading, Shading::Vertex | Shading::Pixel) {
            return Err(RenderError::MissingTransfer(shading));
        }
        let par = par_of(pool!(self), self.options.threads);
        let f = &mut self.frame;
        f.env = *scene.light;
        f.light16 = scene.light.scale_rgb(scene.albedo);
        f.light9 = f.light16.truncate();
        f.irradiance = IrradianceMatrix::from_sh_rgb(&f.light16);
        match shading {
            Shading::Vertex => {
                let n = mesh.vertex_count();
                f.radiance.resize(n, [0.0; 3]);
                let albedo = mesh.albedo();
                // The transfer's length was checked above; the albedo comes from the mesh.
                if albedo.is_some_and(|a| a.len() != n) {
                    return Err(RenderError::TransferVertices {
                        mesh: n,
                        transfer: albedo.map_or(0, <[_]>::len),
                    });
                }
                let (l9, l16) = (&f.light9, &f.light16);
                match scene.transfer {
                    SceneTransfer::Order2(t) => {
                        for_chunks(par, &mut f.radiance, RELIGHT_CHUNK, |first, out| {
                            exit_radiance_chunk(t, l9, albedo, first, out);
                        });
                    }
                    SceneTransfer::Order3(t) => {
                        for_chunks(par, &mut f.radiance, RELIGHT_CHUNK, |first, out| {
                            exit_radiance_chunk(t, l16, albedo, first, out);
                        });
                    }
                    SceneTransfer::None => {}
                }
            }
            Shading::Irradiance | Shading::Normals => {
                let m = &self.normal_matrix;
                f.normals.clear();
                f.normals.extend(mesh.normals().iter().map(|n| {
                    let v = Vec3::new(
                        m[0][0] * n.x + m[0][1] * n.y + m[0][2] * n.z,
                        m[1][0] * n.x + m[1][1] * n.y + m[1][2] * n.z,
                        m[2][0] * n.x + m[2][1] * n.y + m[2][2] * n.z,
                    );
                    v.try_normalize().unwrap_or(Vec3::ZERO)
                }));
            }
            Shading::Pixel | Shading::Depth => {}
        }
        self.relit = Some(key(mesh));
        Ok(())
    }

    /// Per-vertex exit radiance of the last [`Renderer::relight`] with [`Shading::Vertex`]
    /// (linear RGB, one per vertex; empty otherwise).
    #[must_use]
    pub fn vertex_radiance(&self) -> &[[f32; 3]] {
        if self.options.shading == Shading::Vertex && self.relit.is_some() {
            &self.frame.radiance
        } else {
            &[]
        }
    }

    /// Phase 2: rasterize the mesh into the visibility buffer.
    ///
    /// # Errors
    /// [`RenderError::OutOfOrder`] if [`Renderer::relight`] did not succeed for this mesh.
    pub fn rasterize(&mut self, scene: &Scene<'_>) -> Result<RasterStats, RenderError> {
        let mesh = scene.mesh;
        self.start_drawing(mesh)?;
        let vp = self.vis.viewport();
        let pipe = pipe!(self, vp, mesh.triangles());
        let par = par_of(pool!(self), self.options.threads);
        let bands = par.threads;
        let width = vp.width() as usize;
        let h = vp.height();
        let (depth, tri, bary) = self.vis.parts_mut();
        // Only the samples the last frame or this one can cover need clearing.
        let cur = pipeline::screen_bounds(vp, &self.verts);
        let clear = union(self.dirty, cur);
        let clear_rows = |d: &mut [f32], base: u32, from: u32, to: u32| {
            let (cx0, cx1) = (clear.x0 as usize, clear.x1 as usize);
            for y in clear.y0.max(from)..clear.y1.min(to) {
                let r = (y - base) as usize * width;
                if let Some(s) = d.get_mut(r + cx0..r + cx1) {
                    s.fill(1.0);
                }
            }
        };
        // The bands split the rows fragments can reach (`cur`), not the whole height, so
        // that they get similar work; rows above and below only need clearing.
        let ssaa = self.frame.ssaa.max(1);
        let lo = cur.y0.min(h) / ssaa * ssaa;
        let rows = band_rows(cur.y1.saturating_sub(lo).max(1), bands, ssaa);
        let hi = lo
            .saturating_add(rows.saturating_mul(u32::try_from(bands).unwrap_or(u32::MAX)))
            .min(h);
        let (a, b) = (lo as usize * width, hi as usize * width);
        let (Some((d_head, d_rest)), Some((_, t_rest)), Some((_, w_rest))) = (
            depth.split_at_mut_checked(a),
            tri.split_at_mut_checked(a),
            bary.split_at_mut_checked(a),
        ) else {
            return Err(RenderError::OutOfOrder);
        };
        let (Some((d_body, d_tail)), Some((t_body, _)), Some((w_body, _))) = (
            d_rest.split_at_mut_checked(b - a),
            t_rest.split_at_mut_checked(b - a),
            w_rest.split_at_mut_checked(b - a),
        ) else {
            return Err(RenderError::OutOfOrder);
        };
        clear_rows(d_head, 0, 0, lo);
        clear_rows(d_tail, hi, hi, h);
        let n = rows as usize * width;
        let job = |b: usize, d: &mut [f32], t: &mut [u32], w: &mut [[f32; 2]]| {
            let y0 = lo.saturating_add((b as u32).saturating_mul(rows));
            let y1 = y0.saturating_add(rows).min(hi);
            clear_rows(d, y0, y0, y1);
            let rect = Rect {
                x0: 0,
                x1: vp.width(),
                y0,
                y1,
            };
            crate::raster::draw_visibility_band(&pipe, rect, y0, d, t, w)
        };
        let stats = run_bands(par, d_body, t_body, w_body, n, job);
        self.dirty = cur;
        self.frame.covered = cur;
        self.stats = stats;
        self.binned = false;
        self.rasterized = Some(key(mesh));
        Ok(stats)
    }

    /// Clip-space positions and projected vertices of `mesh` (in parallel chunks).
    /// The start of [`Renderer::rasterize`] and of the binning: forget the last
    /// rasterization, check that `mesh` was relit last, run the vertex stage.
    pub(super) fn start_drawing(&mut self, mesh: &crate::Mesh) -> Result<(), RenderError> {
        self.rasterized = None;
        if self.relit != Some(key(mesh)) {
            return Err(RenderError::OutOfOrder);
        }
        self.vertex_stage(mesh);
        Ok(())
    }

    pub(super) fn vertex_stage(&mut self, mesh: &crate::Mesh) {
        let m = self.mvp;
        let par = par_of(pool!(self), self.options.threads);
        let n = mesh.vertex_count();
        let positions = mesh.positions();
        self.clip.resize(n, [0.0; 4]);
        for_chunks(par, &mut self.clip, VERTEX_CHUNK, |first, out| {
            let src = positions.get(first..).unwrap_or(&[]);
            for (o, &p) in out.iter_mut().zip(src) {
                *o = m.transform_point(p);
            }
        });
        self.verts.resize(n, PVert::default());
        let vp = self.vis.viewport();
        let clip = &self.clip;
        for_chunks(par, &mut self.verts, VERTEX_CHUNK, |first, out| {
            pipeline::prepare_into(vp, clip.get(first..).unwrap_or(&[]), out);
        });
    }

    /// The counts of the last [`Renderer::rasterize`].
    #[must_use]
    pub fn stats(&self) -> RasterStats {
        self.stats
    }

    /// The visibility buffer of the last [`Renderer::rasterize`] (`ssaa·width × ssaa·height`;
    /// [`Renderer::render`] does not draw it).
    #[must_use]
    pub fn visibility(&self) -> &VisibilityBuffer {
        &self.vis
    }

    /// Phase 3: shade, resolve, tone map and encode into the pixmap.
    ///
    /// # Errors
    /// [`RenderError::OutOfOrder`] unless [`Renderer::relight`] and [`Renderer::rasterize`]
    /// succeeded for this mesh; [`RenderError::MissingTransfer`] /
    /// [`RenderError::TransferVertices`] if the scene's transfer changed since relighting.
    pub fn resolve(&mut self, scene: &Scene<'_>) -> Result<&Pixmap, RenderError> {
        let k = key(scene.mesh);
        if self.relit != Some(k) || self.rasterized != Some(k) {
            return Err(RenderError::OutOfOrder);
        }
        if self.binned {
            return self.resolve_tiled(scene);
        }
        let f = &self.frame;
        let shader = make_shader(f, self.options.shading, scene)?;
        let ctx = Resolve {
            f,
            vis: VisView::whole(&self.vis, f.covered),
            shader: &shader,
            background: self.options.background,
        };
        let bands = self.bands();
        // Resolving a row costs the same whatever the chunking, so the parallel resolve takes
        // chunks of rows a few times smaller than a thread's share: rayon balances them (the
        // object is rarely spread evenly over the bands).
        let chunks = if bands > 1 {
            bands.saturating_mul(RESOLVE_CHUNKS_PER_THREAD)
        } else {
            1
        };
        let rows = band_rows(f.height, chunks, 1);
        let width = f.width as usize;
        self.bg_tiles.fill(false);
        let pixels = self.pixmap.pixels_mut();
        let n = rows as usize * width;
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            if bands == 1 {
                ctx.rows(0, pixels);
            } else {
                let ctx = &ctx;
                let mut run = move || {
                    pixels
                        .par_chunks_mut(n.max(1))
                        .enumerate()
                        .for_each(|(b, out)| ctx.rows((b as u32).saturating_mul(rows), out));
                };
                match &self.pool {
                    Some(p) => p.install(run),
                    None => run(),
                }
            }
        }
        #[cfg(not(feature = "parallel"))]
        {
            let _ = n;
            ctx.rows(0, pixels);
        }
        Ok(&self.pixmap)
    }

    /// Phase 3 without display encoding: the box-filtered **linear** value of every output
    /// pixel into `out` (row-major, resized to `width · height`), before exposure and tone map
    /// — radiance for the lit modes (the debug views give their display values). Uncovered
    /// samples count with the background's radiance: the colour; the environment (along the
    /// pixel centre's ray for a pixel no sample covers, see the
    /// [module docs](super#output)); for a gradient, `top` and `bottom` interpolated linearly by the pixel centre's row. Useful for
    /// HDR output and tests: the pixmap of [`Renderer::resolve`] is exactly the tone map and
    /// encoding of these values for the colour and environment backgrounds.
    ///
    /// # Errors
    /// As [`Renderer::resolve`].
    pub fn resolve_linear(
        &self,
        scene: &Scene<'_>,
        out: &mut Vec<[f32; 3]>,
    ) -> Result<(), RenderError> {
        let k = key(scene.mesh);
        if self.relit != Some(k) || self.rasterized != Some(k) {
            return Err(RenderError::OutOfOrder);
        }
        let f = &self.frame;
        let shader = make_shader(f, self.options.shading, scene)?;
        // After `render`, which draws tile by tile, the whole buffer is drawn here.
        let full;
        let vis = if self.binned {
            let vp = self.vis.viewport();
            let pipe = pipe!(self, vp, scene.mesh.triangles());
            let mut v = VisibilityBuffer::new(vp);
            let rect = Rect {
                x0: 0,
                y0: 0,
                x1: vp.width(),
                y1: vp.height(),
            };
            let (d, t, b) = v.parts_mut();
            crate::raster::draw_visibility_band(&pipe, rect, 0, d, t, b);
            full = v;
            VisView::whole(&full, rect_of(f))
        } else {
            VisView::whole(&self.vis, f.covered)
        };
        let ctx = Resolve {
            f,
            vis,
            shader: &shader,
            background: self.options.background,
        };
        out.clear();
        let (w, h) = (f.width as usize, f.height as usize);
        out.reserve(w * h);
        for y in 0..h {
            for x in 0..w {
                out.push(ctx.linear(x, y));
            }
        }
        Ok(())
    }

    /// A whole frame: [`Renderer::relight`], then rasterization and resolve fused tile by
    /// tile — the same pixmap, bit for bit, and the same [`Renderer::stats`] as
    /// [`Renderer::rasterize`] followed by [`Renderer::resolve`], faster: the vertex stage
    /// and triangle setup run once, the triangles are binned to screen tiles of
    /// 128 × 32 samples, and each tile is rasterized into a small visibility buffer that stays
    /// in cache and resolved straight into the pixmap (tiles no triangle reaches get the
    /// background without rasterization; with per-vertex shading at one sample per pixel over
    /// a colour background, tiles of few triangles for their size interpolate the radiance as
    /// the fragments are drawn, four pixels at a time in SIMD lanes). The whole
    /// [`Renderer::visibility`] buffer is not drawn (it keeps what the last
    /// [`Renderer::rasterize`] drew). Afterwards
    /// [`Renderer::relight`] + [`Renderer::resolve`] re-resolve the binned tiles under a new
    /// light, and [`Renderer::resolve_linear`] draws the whole buffer it needs itself.
    ///
    /// # Errors
    /// As the three phases.
    pub fn render(&mut self, scene: &Scene<'_>) -> Result<&Pixmap, RenderError> {
        self.relight(scene)?;
        self.draw(scene)
    }

    /// [`Renderer::render`] without its [`Renderer::relight`]: the fused, tiled rasterization
    /// and resolve of `scene` under the light of the last relight (for timing the two apart,
    /// or for drawing again after moving nothing but the camera). The same pixmap and
    /// [`Renderer::stats`] as [`Renderer::rasterize`] followed by [`Renderer::resolve`].
    ///
    /// # Errors
    /// [`RenderError::OutOfOrder`] unless `scene`'s mesh was relit last; otherwise as
    /// [`Renderer::rasterize`] and [`Renderer::resolve`].
    pub fn draw(&mut self, scene: &Scene<'_>) -> Result<&Pixmap, RenderError> {
        self.bin(scene)?;
        self.resolve(scene)
    }

    /// The pixmap of the last [`Renderer::resolve`] (opaque black before the first).
    #[must_use]
    pub fn pixmap(&self) -> &Pixmap {
        &self.pixmap
    }

    /// Number of row bands.
    pub(super) fn bands(&self) -> usize {
        #[cfg(feature = "parallel")]
        {
            match (&self.pool, self.options.threads) {
                (Some(p), _) => p.current_num_threads().max(1),
                (None, 0) => rayon::current_num_threads().max(1),
                _ => 1,
            }
        }
        #[cfg(not(feature = "parallel"))]
        {
            1
        }
    }
}

/// Vertices per parallel job of the vertex stage.
const VERTEX_CHUNK: usize = 8192;

/// Row chunks per thread of a parallel resolve.
const RESOLVE_CHUNKS_PER_THREAD: usize = 8;

/// Every output pixel of the frame.
fn rect_of(f: &Frame) -> Rect {
    Rect {
        x0: 0,
        y0: 0,
        x1: f.width,
        y1: f.height,
    }
}

const EMPTY_RECT: Rect = Rect {
    x0: 0,
    y0: 0,
    x1: 0,
    y1: 0,
};

/// The smallest rectangle containing both (an empty one counts as nothing).
fn union(a: Rect, b: Rect) -> Rect {
    let empty = |r: &Rect| r.x0 >= r.x1 || r.y0 >= r.y1;
    match (empty(&a), empty(&b)) {
        (true, _) => b,
        (_, true) => a,
        _ => Rect {
            x0: a.x0.min(b.x0),
            y0: a.y0.min(b.y0),
            x1: a.x1.max(b.x1),
            y1: a.y1.max(b.y1),
        },
    }
}

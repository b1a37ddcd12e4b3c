//! The resolve: shade each covered sample, average a pixel's samples in linear light, tone
//! map and encode; backgrounds.

use super::output::{CHUNK, Display};
use super::shade::{self, Shader};
use super::{Background, Frame, RenderOptions};
use crate::Vec3;
use crate::raster::pipeline::blend;
use crate::raster::{Rect, VisibilityBuffer};
use alloc::vec;
use alloc::vec::Vec;
use shlight_dispatch::Isa;
use tiny_skia::{Pixmap, PremultipliedColorU8};
use wide::{CmpLt, f32x4};

/// An opaque pixel.
#[inline(always)]
pub(super) fn opaque(c: [u8; 3]) -> PremultipliedColorU8 {
    // Premultiplying by alpha 255 keeps every component (and, inlined, costs nothing).
    tiny_skia::ColorU8::from_rgba(c[0], c[1], c[2], 255).premultiply()
}

/// Tone map and encode [`CHUNK`] linear values per channel (in place: they become display
/// values) and write the first `px.len()` (at most [`CHUNK`]) as opaque pixels: per value
/// the same as `opaque(d.encode(d.tone(..)))`.
#[inline(always)]
pub(super) fn encode_chunk(
    d: &Display,
    lin: [&mut [f32; CHUNK]; 3],
    px: &mut [PremultipliedColorU8],
) {
    shlight_dispatch::run(
        #[inline(always)]
        |_| {
            let [r, g, b] = lin;
            d.tonemap.apply_chunks(d.scale, [&mut *r, &mut *g, &mut *b]);
            d.srgb.pixels([r, g, b], px);
        },
    );
}

/// Which of a chunk's samples are covered (depth below 1), four lanes at a time.
#[inline(always)]
fn coverage(d: &[f32; CHUNK]) -> [f32x4; CHUNK / 4] {
    let mut m = [f32x4::ZERO; CHUNK / 4];
    for (m, l) in m.iter_mut().zip(d.chunks_exact(4)) {
        let l = <[f32; 4]>::try_from(l).unwrap_or([1.0; 4]);
        *m = f32x4::from(l).cmp_lt(f32x4::ONE);
    }
    m
}

impl Frame {
    /// The pixels `px` of a chunk of shaded planes where only the samples of `cov` are
    /// covered: the background pixel where none is, else each plane or the background colour
    /// `bg` by the mask, tone mapped and encoded.
    #[inline(always)]
    fn mixed_chunk(
        &self,
        isa: Isa,
        bg: [f32; 3],
        cov: &[f32x4; CHUNK / 4],
        planes: [&[f32; CHUNK]; 3],
        px: &mut [PremultipliedColorU8],
    ) {
        if !cov.iter().fold(cov[0], |a, &c| a | c).any() {
            return px.fill(self.bg_pixel);
        }
        let mut lin = [[0.0f32; CHUNK]; 3];
        for ((l, p), bg) in lin.iter_mut().zip(planes).zip(bg) {
            let bg = f32x4::splat(bg);
            for ((l, p), c) in l.chunks_exact_mut(4).zip(p.chunks_exact(4)).zip(cov) {
                let v = f32x4::from(<[f32; 4]>::try_from(p).unwrap_or([0.0; 4]));
                l.copy_from_slice(&blend(isa, *c, v, bg).to_array());
            }
        }
        let [r, g, b] = &mut lin;
        encode_chunk(&self.display, [r, g, b], px);
    }
}

/// The background pixel (colour) and per-row gradient pixels.
pub(super) fn background_pixels(
    o: &RenderOptions,
    d: &Display,
) -> (PremultipliedColorU8, Vec<PremultipliedColorU8>) {
    let enc = |c: [f32; 3]| d.encode(d.tone(c));
    match o.background {
        Background::Color(c) => (opaque(enc(c)), Vec::new()),
        Background::Gradient { top, bottom } => {
            let (t, b) = (enc(top), enc(bottom));
            let rows = gradient_column(o.height, t, b)
                .unwrap_or_else(|| vec![opaque(t); o.height as usize]);
            (opaque(t), rows)
        }
        Background::Environment => (opaque([0; 3]), Vec::new()),
    }
}

/// A `1 × height` column drawn by tiny-skia's linear gradient from `top` (y = 0) to `bottom`
/// (y = height), interpolated in display space; `None` if tiny-skia rejects it.
fn gradient_column(
    height: u32,
    top: [u8; 3],
    bottom: [u8; 3],
) -> Option<Vec<PremultipliedColorU8>> {
    use tiny_skia::{Color, GradientStop, LinearGradient, Paint, Point, SpreadMode, Transform};
    let mut col = Pixmap::new(1, height)?;
    let c = |v: [u8; 3]| Color::from_rgba8(v[0], v[1], v[2], 255);
    let shader = LinearGradient::new(
        Point::from_xy(0.0, 0.0),
        Point::from_xy(0.0, height as f32),
        vec![
            GradientStop::new(0.0, c(top)),
            GradientStop::new(1.0, c(bottom)),
        ],
        SpreadMode::Pad,
        Transform::identity(),
    )?;
    let paint = Paint {
        shader,
        anti_alias: false,
        ..Paint::default()
    };
    let rect = tiny_skia::Rect::from_xywh(0.0, 0.0, 1.0, height as f32)?;
    col.fill_rect(rect, &paint, Transform::identity(), None);
    // The stops are opaque; rebuilding each pixel as opaque guards against alpha rounding.
    Some(
        col.pixels()
            .iter()
            .map(|p| opaque([p.red(), p.green(), p.blue()]))
            .collect(),
    )
}

/// A window of a visibility buffer in sample coordinates: sample `(sx, sy)` at index
/// `(sy − sy0)·stride + (sx − sx0)` of the slices (the whole buffer: origin 0, stride its
/// width; a tile: its own origin and width). Samples outside the slices read as uncovered.
#[derive(Clone, Copy)]
pub(super) struct VisView<'a> {
    pub(super) depth: &'a [f32],
    pub(super) tri: &'a [u32],
    pub(super) bary: &'a [[f32; 2]],
    pub(super) stride: usize,
    pub(super) sx0: usize,
    pub(super) sy0: usize,
    /// Output pixels outside which no sample is covered (every depth is 1).
    pub(super) covered: Rect,
}

impl<'a> VisView<'a> {
    /// The whole of `vis`, covered at most inside `covered`.
    pub(super) fn whole(vis: &'a VisibilityBuffer, covered: Rect) -> Self {
        Self {
            depth: vis.depth(),
            tri: vis.triangles(),
            bary: vis.barycentrics(),
            stride: vis.viewport().width() as usize,
            sx0: 0,
            sy0: 0,
            covered,
        }
    }

    /// Index of sample `(sx, sy)` (out of range, and so uncovered, outside the window).
    #[inline]
    fn index(&self, sx: usize, sy: usize) -> usize {
        sy.wrapping_sub(self.sy0)
            .wrapping_mul(self.stride)
            .wrapping_add(sx.wrapping_sub(self.sx0))
    }
}

/// The read-only inputs of the resolve.
pub(super) struct Resolve<'a> {
    pub(super) f: &'a Frame,
    pub(super) vis: VisView<'a>,
    pub(super) shader: &'a Shader<'a>,
    pub(super) background: Background,
}

/// The samples of one pixel: the sum of the covered samples' values, their count, and the
/// environment's share of the pixel (environment background only): the sum of its radiance
/// along the uncovered samples' rays when some sample is covered, `n` times its radiance
/// along the pixel centre's ray when none is (`n` samples per pixel).
struct Samples {
    sum: [f32; 3],
    k: u32,
    env: [f32; 3],
}

/// Output pixels `rect` of an image whose pixel `(x, y)` is `out[(y − y0)·stride + x]`.
pub(super) struct Target<'o> {
    pub(super) out: &'o mut [PremultipliedColorU8],
    pub(super) stride: usize,
    pub(super) y0: usize,
}

impl Target<'_> {
    /// Pixels `x0..x1` of row `y` (`None` outside `out`).
    #[inline]
    pub(super) fn row(
        &mut self,
        y: usize,
        x0: usize,
        x1: usize,
    ) -> Option<&mut [PremultipliedColorU8]> {
        let r = y.checked_sub(self.y0)?.checked_mul(self.stride)?;
        self.out.get_mut(r.checked_add(x0)?..r.checked_add(x1)?)
    }
}

impl Resolve<'_> {
    /// World view direction of sample `(sx, sy)` of the supersampled grid.
    #[inline]
    fn ray(&self, sx: usize, sy: usize) -> Vec3 {
        let f = self.f;
        let (ws, hs) = (f.width * f.ssaa, f.height * f.ssaa);
        let nx = (2.0 * (sx as f32 + 0.5) / ws as f32 - 1.0) * f.rays.ix;
        let ny = (1.0 - 2.0 * (sy as f32 + 0.5) / hs as f32) * f.rays.iy;
        let d = f.rays.s * nx + f.rays.u * ny + f.rays.f;
        d.try_normalize().unwrap_or(f.rays.f)
    }

    /// World view direction through the centre of output pixel `(x, y)` (with one sample
    /// per pixel the same as [`Resolve::ray`] of that sample).
    #[inline]
    fn centre_ray(&self, x: usize, y: usize) -> Vec3 {
        let f = self.f;
        let nx = (2.0 * (x as f32 + 0.5) / f.width as f32 - 1.0) * f.rays.ix;
        let ny = (1.0 - 2.0 * (y as f32 + 0.5) / f.height as f32) * f.rays.iy;
        let d = f.rays.s * nx + f.rays.u * ny + f.rays.f;
        d.try_normalize().unwrap_or(f.rays.f)
    }

    #[inline]
    fn samples(&self, x: usize, y: usize) -> Samples {
        let f = self.f;
        let s = f.ssaa as usize;
        let v = &self.vis;
        let mut out = Samples {
            sum: [0.0; 3],
            k: 0,
            env: [0.0; 3],
        };
        // Bit `sy·s + sx` set: sample uncovered (s ≤ 4: at most 16 bits).
        let mut uncovered = 0u32;
        for sy in 0..s {
            let base = v.index(x * s, y * s + sy);
            for sx in 0..s {
                let i = base.wrapping_add(sx);
                let d = v.depth.get(i).copied().unwrap_or(1.0);
                if d < 1.0 {
                    let t = v.tri.get(i).copied().unwrap_or(u32::MAX);
                    let [b1, b2] = v.bary.get(i).copied().unwrap_or([0.0; 2]);
                    let c = self.shader.shade(t, [1.0 - b1 - b2, b1, b2], d);
                    for (o, c) in out.sum.iter_mut().zip(c) {
                        *o += c;
                    }
                    out.k += 1;
                } else {
                    uncovered |= 1 << (sy * s + sx);
                }
            }
        }
        if matches!(self.background, Background::Environment) && uncovered != 0 {
            if out.k == 0 {
                // Nothing covered: the environment once, at the pixel centre (`n·e / n` is
                // exactly `e`: `n` is a power of two).
                let n = (s * s) as f32;
                out.env = f.env.eval(self.centre_ray(x, y)).map(|e| e * n);
            } else {
                for sy in 0..s {
                    for sx in 0..s {
                        if uncovered & (1 << (sy * s + sx)) != 0 {
                            let e = f.env.eval(self.ray(x * s + sx, y * s + sy));
                            for (o, e) in out.env.iter_mut().zip(e) {
                                *o += e;
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The box-filtered linear value of pixel `(x, y)`: covered samples' values (radiance, or
    /// display values for the debug views) and the background's radiance for the others
    /// (the colour; the environment along each uncovered sample's ray, or along the pixel
    /// centre's ray when no sample is covered; for a gradient its linear-radiance analogue,
    /// `top` and `bottom` interpolated by the pixel centre's row).
    pub(super) fn linear(&self, x: usize, y: usize) -> [f32; 3] {
        let f = self.f;
        let p = self.samples(x, y);
        let n = (f.ssaa * f.ssaa) as f32;
        let u = n - p.k as f32;
        let bg = match self.background {
            Background::Color(c) => c.map(|v| v * u),
            Background::Environment => p.env,
            Background::Gradient { top, bottom } => {
                let t = (y as f32 + 0.5) / f.height as f32;
                [0, 1, 2].map(|c| (top[c] + (bottom[c] - top[c]) * t) * u)
            }
        };
        [0, 1, 2].map(|c| (p.sum[c] + bg[c]) / n)
    }

    /// [`Resolve::pixels`] for one sample per pixel and a colour background: rows outside
    /// the covered rectangle and the columns left and right of it are filled with the
    /// background pixel; inside, `chunk(start, px)` writes the pixels `px` (at most
    /// [`CHUNK`]) of the samples from index `start` of the view's buffers.
    #[inline(always)]
    fn fast_rows<F>(&self, rect: Rect, out: &mut Target<'_>, mut chunk: F)
    where
        F: FnMut(usize, &mut [PremultipliedColorU8]),
    {
        let f = self.f;
        let v = &self.vis;
        let (x0, x1) = (rect.x0 as usize, rect.x1 as usize);
        let cov = v.covered;
        let cx0 = (cov.x0 as usize).clamp(x0, x1);
        let cx1 = (cov.x1 as usize).clamp(cx0, x1);
        for y in rect.y0 as usize..rect.y1 as usize {
            let Some(row) = out.row(y, x0, x1) else {
                continue;
            };
            if !((cov.y0 as usize..cov.y1 as usize).contains(&y) && cx0 < cx1) {
                // Outside the covered rectangle every depth is 1: background.
                row.fill(f.bg_pixel);
                continue;
            }
            if let Some(left) = row.get_mut(..cx0 - x0) {
                left.fill(f.bg_pixel);
            }
            if let Some(right) = row.get_mut(cx1 - x0..) {
                right.fill(f.bg_pixel);
            }
            let Some(mid) = row.get_mut(cx0 - x0..cx1 - x0) else {
                continue;
            };
            let mut start = v.index(cx0, y);
            for px in mid.chunks_mut(CHUNK) {
                let k = px.len();
                chunk(start, px);
                start = start.wrapping_add(k);
            }
        }
    }

    /// [`Resolve::fast_rows`] where `fill(start, k, lin)` writes the linear values of the
    /// `k ≤ CHUNK` samples from index `start` of the view's buffers to `lin[channel][..k]`
    /// (which holds `bg`) and says whether any is covered (`None` when the buffers do not
    /// hold those samples: drawn as background, as uncovered samples read); chunks with a
    /// covered sample are tone mapped and encoded — the same values as pixel by pixel.
    #[inline]
    fn fast_rows_lin<F>(&self, rect: Rect, out: &mut Target<'_>, bg: [f32; 3], mut fill: F)
    where
        F: FnMut(usize, usize, &mut [[f32; CHUNK]; 3]) -> Option<bool>,
    {
        let f = self.f;
        self.fast_rows(rect, out, |start, px| {
            let mut lin = [[bg[0]; CHUNK], [bg[1]; CHUNK], [bg[2]; CHUNK]];
            if fill(start, px.len(), &mut lin) == Some(true) {
                let [r, g, b] = &mut lin;
                encode_chunk(&f.display, [r, g, b], px);
            } else {
                px.fill(f.bg_pixel);
            }
        });
    }

    /// [`Resolve::fast_rows_lin`] shading the view's visibility samples with `shade`.
    #[inline]
    fn fast_rows_shaded<F: Fn(u32, [f32; 3], f32) -> [f32; 3]>(
        &self,
        rect: Rect,
        out: &mut Target<'_>,
        bg: [f32; 3],
        shade: F,
    ) {
        let v = self.vis;
        self.fast_rows_lin(rect, out, bg, |start, k, lin| {
            let span = start..start.wrapping_add(k);
            let (dr, tr, br) = (
                v.depth.get(span.clone())?,
                v.tri.get(span.clone())?,
                v.bary.get(span)?,
            );
            // Fixed-size views of the chunk (a short chunk is padded with uncovered
            // samples), so the loop below carries no bounds checks.
            let (mut dpad, mut tpad, mut bpad) =
                ([1.0f32; CHUNK], [0u32; CHUNK], [[0.0f32; 2]; CHUNK]);
            let (dc, tc, bc): (&[f32; CHUNK], &[u32; CHUNK], &[[f32; 2]; CHUNK]) =
                match (dr.try_into(), tr.try_into(), br.try_into()) {
                    (Ok(d), Ok(t), Ok(b)) => (d, t, b),
                    _ => {
                        for (o, i) in dpad.iter_mut().zip(dr) {
                            *o = *i;
                        }
                        for (o, i) in tpad.iter_mut().zip(tr) {
                            *o = *i;
                        }
                        for (o, i) in bpad.iter_mut().zip(br) {
                            *o = *i;
                        }
                        (&dpad, &tpad, &bpad)
                    }
                };
            let mut any = false;
            for i in 0..CHUNK {
                let dv = dc[i];
                if dv < 1.0 {
                    let [b1, b2] = bc[i];
                    let c = shade(tc[i], [1.0 - b1 - b2, b1, b2], dv);
                    lin[0][i] = c[0];
                    lin[1][i] = c[1];
                    lin[2][i] = c[2];
                    any = true;
                }
            }
            Some(any)
        });
    }

    /// [`Resolve::pixels`] for one sample per pixel, a colour background and per-vertex
    /// shading already done fragment by fragment ([`shade::VertexEmit`]): `planes` hold each
    /// covered sample's red, green and blue, indexed like the view's depth (its triangles and
    /// barycentrics are not read). Chunks of covered samples only are tone mapped in place
    /// (the planes are left holding display values), the others through a copy that takes
    /// the background `bg` where uncovered. [`shaded_in_raster`] says when this
    /// applies; the same pixels as [`Resolve::pixels`] of the visibility samples those planes
    /// were shaded from.
    #[inline]
    pub(super) fn pixels_shaded(
        &self,
        rect: Rect,
        out: &mut Target<'_>,
        bg: [f32; 3],
        planes: [&mut [f32]; 3],
    ) {
        shlight_dispatch::run(
            #[inline(always)]
            |isa| self.pixels_shaded_body(isa, rect, out, bg, planes),
        );
    }

    /// [`Resolve::pixels_shaded`]'s body, compiled once per [`shlight_dispatch`] path.
    #[inline(always)]
    fn pixels_shaded_body(
        &self,
        isa: Isa,
        rect: Rect,
        out: &mut Target<'_>,
        bg: [f32; 3],
        planes: [&mut [f32]; 3],
    ) {
        let f = self.f;
        let depth = self.vis.depth;
        let [pr, pg, pb] = planes;
        self.fast_rows(
            rect,
            out,
            #[inline(always)]
            |start, px| {
                let k = px.len();
                let span = start..start.wrapping_add(k);
                let Some(d) = depth.get(span.clone()) else {
                    px.fill(f.bg_pixel);
                    return;
                };
                let (Some(r), Some(g), Some(b)) = (
                    pr.get_mut(span.clone()),
                    pg.get_mut(span.clone()),
                    pb.get_mut(span),
                ) else {
                    px.fill(f.bg_pixel);
                    return;
                };
                if let (Ok(d), Ok(r), Ok(g), Ok(b)) = (
                    <&[f32; CHUNK]>::try_from(d),
                    <&mut [f32; CHUNK]>::try_from(&mut *r),
                    <&mut [f32; CHUNK]>::try_from(&mut *g),
                    <&mut [f32; CHUNK]>::try_from(&mut *b),
                ) {
                    let cov = coverage(d);
                    if cov.iter().fold(cov[0], |a, &c| a & c).all() {
                        // Every sample covered (the common case inside a mesh): in place.
                        return encode_chunk(&f.display, [r, g, b], px);
                    }
                    return f.mixed_chunk(isa, bg, &cov, [r, g, b], px);
                }
                // A short chunk: padded with uncovered samples.
                let mut dp = [1.0f32; CHUNK];
                let mut pp = [[0.0f32; CHUNK]; 3];
                for (o, &i) in dp.iter_mut().zip(d) {
                    *o = i;
                }
                for (o, p) in pp.iter_mut().zip([&*r, &*g, &*b]) {
                    for (o, &i) in o.iter_mut().zip(p) {
                        *o = i;
                    }
                }
                let [r, g, b] = &pp;
                f.mixed_chunk(isa, bg, &coverage(&dp), [r, g, b], px);
            },
        );
    }

    /// Resolve whole output rows starting at `y0` into `out`.
    pub(super) fn rows(&self, y0: u32, out: &mut [PremultipliedColorU8]) {
        let w = self.f.width;
        if w == 0 {
            return;
        }
        let n = u32::try_from(out.len() / w as usize).unwrap_or(u32::MAX);
        let rect = Rect {
            x0: 0,
            x1: w,
            y0,
            y1: y0.saturating_add(n).min(self.f.height),
        };
        let mut t = Target {
            out,
            stride: w as usize,
            y0: y0 as usize,
        };
        self.pixels(rect, &mut t);
    }

    /// Resolve the output pixels `rect` into `out`.
    pub(super) fn pixels(&self, rect: Rect, out: &mut Target<'_>) {
        let f = self.f;
        let debug = self.shader.is_debug();
        let n = (f.ssaa * f.ssaa) as f32;
        let d = &f.display;
        if let (1, false, Background::Color(bg)) = (f.ssaa, debug, self.background) {
            // The common case, one sample per pixel: the same values as the general path
            // below (`(v + 0·bg) / 1 = v`, and the background pixel is the encoded `bg`),
            // without its per-sample bookkeeping; per-vertex shading inlined.
            match self.shader {
                Shader::Vertex { tris, radiance } => {
                    self.fast_rows_shaded(rect, out, bg, |t, b, _| {
                        shade::vertex(tris, radiance, t, b)
                    });
                }
                s => self.fast_rows_shaded(rect, out, bg, |t, b, dv| s.shade(t, b, dv)),
            }
            return;
        }
        let x0 = rect.x0 as usize;
        for y in rect.y0 as usize..rect.y1 as usize {
            let Some(row) = out.row(y, x0, rect.x1 as usize) else {
                continue;
            };
            let row_bg = f.bg_rows.get(y).copied().unwrap_or(f.bg_pixel);
            for (i, px) in row.iter_mut().enumerate() {
                let p = self.samples(x0 + i, y);
                let kf = p.k as f32;
                *px = match self.background {
                    _ if p.k == 0 && !matches!(self.background, Background::Environment) => row_bg,
                    Background::Color(bg) if !debug => {
                        let u = n - kf;
                        let lin = [0, 1, 2].map(|c| (p.sum[c] + u * bg[c]) / n);
                        opaque(d.encode(d.tone(lin)))
                    }
                    Background::Environment if !debug => {
                        let lin = [0, 1, 2].map(|c| (p.sum[c] + p.env[c]) / n);
                        opaque(d.encode(d.tone(lin)))
                    }
                    _ => {
                        // Mix in display space: the object's display value with the
                        // background's, by coverage.
                        let obj = if p.k == 0 {
                            [0.0; 3]
                        } else {
                            let avg = p.sum.map(|v| v / kf);
                            if debug {
                                avg.map(|v| v.clamp(0.0, 1.0))
                            } else {
                                d.tone(avg)
                            }
                        };
                        if kf == n {
                            opaque(d.encode(obj))
                        } else {
                            let bgd = match self.background {
                                Background::Environment => d.tone(p.env.map(|v| v / (n - kf))),
                                _ => decode(d, row_bg),
                            };
                            let cov = kf / n;
                            opaque(d.encode([0, 1, 2].map(|c| obj[c] * cov + bgd[c] * (1.0 - cov))))
                        }
                    }
                };
            }
        }
    }

    /// The background of output pixels `rect` where no sample is covered, for the colour and
    /// gradient backgrounds (what [`Resolve::pixels`] writes there); `false` (nothing written)
    /// for the environment, which depends on the sample.
    pub(super) fn empty(&self, rect: Rect, out: &mut Target<'_>) -> bool {
        if matches!(self.background, Background::Environment) {
            return false;
        }
        let f = self.f;
        for y in rect.y0 as usize..rect.y1 as usize {
            let row_bg = f.bg_rows.get(y).copied().unwrap_or(f.bg_pixel);
            if let Some(row) = out.row(y, rect.x0 as usize, rect.x1 as usize) {
                row.fill(row_bg);
            }
        }
        true
    }
}

/// What per-vertex shading done in the rasterizer needs: the colour background and the
/// per-vertex shader's triangles and radiance.
#[derive(Clone, Copy)]
pub(super) struct InRaster<'s> {
    pub(super) bg: [f32; 3],
    pub(super) tris: &'s [[u32; 3]],
    pub(super) radiance: &'s [[f32; 3]],
}

/// When a frame's resolve can take per-vertex shading done in the rasterizer
/// ([`Resolve::pixels_shaded`]): one sample per pixel, per-vertex shading and a colour
/// background — the case [`Resolve::pixels`] takes its fast path for.
pub(super) fn shaded_in_raster<'s>(
    f: &Frame,
    shader: &Shader<'s>,
    bg: Background,
) -> Option<InRaster<'s>> {
    match (f.ssaa, shader, bg) {
        (1, &Shader::Vertex { tris, radiance }, Background::Color(bg)) => {
            Some(InRaster { bg, tris, radiance })
        }
        _ => None,
    }
}

/// Display-linear value of an opaque pixel.
fn decode(d: &Display, p: PremultipliedColorU8) -> [f32; 3] {
    [p.red(), p.green(), p.blue()].map(|c| d.decode.get(usize::from(c)).copied().unwrap_or(0.0))
}

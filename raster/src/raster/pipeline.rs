//! The rasterizer's inner pipeline: per-vertex projection, clipping, triangle setup and the
//! scanline loop. Everything a fragment gets (coverage, depth, barycentrics) depends only on
//! the triangle and the pixel, never on the scissor or the band being drawn.

use super::{CLAMP_PIXELS, Cull, GUARD_PIXELS, RasterStats, Rect, SUB, Viewport};
use alloc::vec::Vec;
use shlight_dispatch::Isa;
use wide::{CmpGe, CmpLt, f32x4};

mod tiles;
pub(crate) use tiles::TileGrid;

/// Outcode bit of a vertex with a NaN/∞ clip coordinate.
const BAD: u8 = 0x80;

/// A vertex projected once per draw: its outcode against the six clip planes (bit `k` set when
/// outside plane `k`, [`BAD`] when not finite) and, when the outcode is zero, its fixed-point
/// screen position, depth `z/w` and `1/w`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PVert {
    x: i32,
    y: i32,
    z: f32,
    iw: f64,
    code: u8,
}

/// Signed distance of a clip-space point to clip plane `k` (inside ≥ 0).
#[inline]
fn plane_dist(k: usize, p: &[f64; 4], g: f64) -> f64 {
    match k {
        0 => p[2],        // near: z ≥ 0
        1 => p[3] - p[2], // far: z ≤ w
        2 => g * p[3] - p[0],
        3 => g * p[3] + p[0],
        4 => g * p[3] - p[1],
        _ => g * p[3] + p[1],
    }
}

/// Guard-band factor of a viewport: `|x|, |y| ≤ G·w` keeps screen coordinates within
/// `GUARD_PIXELS` pixels.
#[inline]
pub(crate) fn guard(vp: Viewport) -> f64 {
    GUARD_PIXELS / f64::from(vp.width.max(vp.height))
}

/// Project every vertex: outcodes, and screen data for the ones inside every plane.
pub(crate) fn prepare(vp: Viewport, positions: &[[f32; 4]], out: &mut Vec<PVert>) {
    let g = guard(vp);
    out.clear();
    out.extend(positions.iter().map(|p| project(vp, g, p)));
}

/// [`prepare`] into a slice: `out[i]` from `positions[i]` (as far as both reach).
pub(crate) fn prepare_into(vp: Viewport, positions: &[[f32; 4]], out: &mut [PVert]) {
    let g = guard(vp);
    for (o, p) in out.iter_mut().zip(positions) {
        *o = project(vp, g, p);
    }
}

/// One vertex of [`prepare`] (`g` the guard-band factor of `vp`).
#[inline]
fn project(vp: Viewport, g: f64, p: &[f32; 4]) -> PVert {
    if !p.iter().all(|c| c.is_finite()) {
        return PVert {
            code: BAD,
            ..PVert::default()
        };
    }
    let p = [
        f64::from(p[0]),
        f64::from(p[1]),
        f64::from(p[2]),
        f64::from(p[3]),
    ];
    let mut code = 0u8;
    for k in 0..6 {
        // Branch-free (which planes a vertex is outside of is data-dependent).
        code |= u8::from(plane_dist(k, &p, g) < 0.0) << k;
    }
    if code != 0 {
        return PVert {
            code,
            ..PVert::default()
        };
    }
    let s = to_screen(vp, &p);
    PVert {
        // |x|, |y| ≤ 2^28 after the clamp of `to_screen`.
        x: s.x as i32,
        y: s.y as i32,
        z: s.z as f32,
        iw: s.iw,
        code: 0,
    }
}

/// A screen-space vertex: fixed-point position, depth and 1/w.
#[derive(Clone, Copy, Debug)]
struct SVert {
    x: i64,
    y: i64,
    z: f64,
    iw: f64,
}

/// Perspective divide and viewport transform to fixed point.
#[inline]
fn to_screen(vp: Viewport, p: &[f64; 4]) -> SVert {
    let (w, h) = (f64::from(vp.width), f64::from(vp.height));
    let iw = 1.0 / p[3].max(f64::MIN_POSITIVE);
    let px = (p[0] * iw * 0.5 + 0.5) * w;
    let py = (0.5 - p[1] * iw * 0.5) * h;
    let sf = SUB as f64;
    // The guard band keeps |px|, |py| ≤ 2^18 + 2^13; the clamp only acts on the rounding slop
    // of vertices interpolated at w ≈ 0 (a degenerate sliver) and keeps every fixed-point
    // product below 2^60.
    let lim = CLAMP_PIXELS * sf;
    SVert {
        x: round_half_away((px * sf).clamp(-lim, lim)),
        y: round_half_away((py * sf).clamp(-lim, lim)),
        z: (p[2] * iw).clamp(0.0, 1.0),
        iw,
    }
}

/// `libm::round(v) as i64` (halves away from zero) for `|v| ≤ 2^52`, inline: `v − trunc(v)`
/// is exact there. NaN gives 0, as the cast would.
#[inline]
fn round_half_away(v: f64) -> i64 {
    let t = v as i64;
    let f = v - t as f64;
    // Branch-free: the fraction is as good as random.
    t + i64::from(f >= 0.5) - i64::from(f <= -0.5)
}

/// Receives the fragments that pass the depth test.
pub(crate) trait Emit {
    /// Fragment of input triangle `tri` at pixel `(x, y)` (`i` its index in the band's
    /// buffers), depth `z`, perspective-correct barycentrics `b` of the input triangle.
    fn emit(&mut self, i: usize, x: u32, y: u32, tri: u32, z: f32, b: [f32; 3]);

    /// The fragments of row span `s`, depth-tested against `depth` (none: all pass):
    /// [`row_fragments`], one [`Emit::emit`] per passing fragment, unless the emitter
    /// stores the same values faster.
    #[inline(always)]
    fn row(&mut self, s: &RowSpan<'_>, depth: Option<&mut [f32]>) {
        row_fragments(self, s, depth);
    }
}

/// The pixels a draw writes: `rect` (already clamped to the viewport), with buffers whose
/// index of pixel `(x, y)` is `(y − y0)·stride + (x − x0)` (a row band of the viewport:
/// `x0 = 0`, `stride = width`; a tile: its own origin and width).
pub(crate) struct Band<'d> {
    pub(crate) rect: Rect,
    pub(crate) x0: u32,
    pub(crate) y0: u32,
    pub(crate) stride: usize,
    pub(crate) depth: Option<&'d mut [f32]>,
}

/// Setup shared by every triangle of a draw.
pub(crate) struct Pipe<'a> {
    pub(crate) vp: Viewport,
    pub(crate) cull: Cull,
    pub(crate) positions: &'a [[f32; 4]],
    pub(crate) verts: &'a [PVert],
    pub(crate) triangles: &'a [[u32; 3]],
}

const MAX_POLY: usize = 9;

/// Bounding boxes narrower than this many pixels find row spans by testing pixels.
const NARROW_PIXELS: i64 = 8;

/// A clip-space polygon vertex with its barycentrics in the input triangle.
#[derive(Clone, Copy)]
struct CVert {
    p: [f64; 4],
    b: [f64; 3],
}

/// A fan triangle: its screen vertices and, if clipped, the input-triangle barycentrics of
/// its corners (`None`: the corners are the input triangle's own).
struct Tri<'t> {
    v: [SVert; 3],
    corners: Option<&'t [[f64; 3]; 3]>,
}

/// What the cheap per-triangle tests decide, before any pixel is touched.
enum Class {
    /// A NaN/∞ clip coordinate or an out-of-range index.
    Skipped,
    /// Entirely outside one clip plane.
    Outside,
    /// Inside every plane and back-facing (per [`Cull`]) or of zero area after snapping.
    Culled,
    /// Inside every plane and kept: its screen vertices and the pixels of the rectangle asked
    /// for whose centre lies in its bounding box (`(row0, row1, col0, col1)`, empty when
    /// `row0 > row1` or `col0 > col1`).
    Inside([SVert; 3], i64, (i64, i64, i64, i64)),
    /// Crosses the clip planes of this mask.
    Clipped(u8),
}

impl Pipe<'_> {
    /// The cheap tests of triangle `tri` against the pixels of `rect`: the same decisions,
    /// in the same order, as a full draw takes.
    // Inlined into its three callers: binning uses only the outcome and the box, so the
    // rest folds away there.
    #[inline(always)]
    fn classify(&self, tri: &[u32; 3], rect: Rect) -> Class {
        let (Some(a), Some(b), Some(c)) = (
            self.verts.get(tri[0] as usize),
            self.verts.get(tri[1] as usize),
            self.verts.get(tri[2] as usize),
        ) else {
            return Class::Skipped;
        };
        let or = a.code | b.code | c.code;
        if or & BAD != 0 {
            return Class::Skipped;
        }
        if a.code & b.code & c.code != 0 {
            return Class::Outside;
        }
        if or != 0 {
            return Class::Clipped(or);
        }
        // The cheap part of `raster` first, on the integer positions, so that culled
        // triangles and ones covering no pixel centre of the rectangle (most of a dense
        // mesh's) skip the setup: the same outcome as `raster` would give.
        let xs = [i64::from(a.x), i64::from(b.x), i64::from(c.x)];
        let ys = [i64::from(a.y), i64::from(b.y), i64::from(c.y)];
        let area = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (ys[1] - ys[0]) * (xs[2] - xs[0]);
        let keep = area != 0
            && match self.cull {
                Cull::Back => area < 0,
                Cull::Front => area > 0,
                Cull::None => true,
            };
        if !keep {
            return Class::Culled;
        }
        let sv = |p: &PVert| SVert {
            x: i64::from(p.x),
            y: i64::from(p.y),
            z: f64::from(p.z),
            iw: p.iw,
        };
        Class::Inside([sv(a), sv(b), sv(c)], area, centre_box(rect, xs, ys))
    }

    /// Rasterize every triangle into `band`.
    pub(crate) fn run<E: Emit + ?Sized>(&self, band: &mut Band<'_>, emit: &mut E) -> RasterStats {
        let mut stats = RasterStats::default();
        for (t, tri) in self.triangles.iter().enumerate() {
            let id = t as u32;
            match self.classify(tri, band.rect) {
                Class::Skipped => stats.skipped += 1,
                Class::Outside => stats.outside += 1,
                Class::Culled => stats.culled += 1,
                Class::Inside(v, area, bx) => {
                    stats.drawn += 1;
                    if bx.0 <= bx.1 && bx.2 <= bx.3 {
                        // Area and culling were checked: what `raster` would do next.
                        self.scan(&Tri { v, corners: None }, area, bx, id, band, emit);
                    }
                }
                Class::Clipped(mask) => {
                    stats.clipped += 1;
                    match self.clip(tri, mask, id, band, emit) {
                        Some(true) => stats.drawn += 1,
                        Some(false) => stats.culled += 1,
                        None => stats.outside += 1,
                    }
                }
            }
        }
        stats
    }

    /// Clip against the planes in `mask` and draw the fan; `None` if nothing is left.
    fn clip<E: Emit + ?Sized>(
        &self,
        tri: &[u32; 3],
        mask: u8,
        id: u32,
        band: &mut Band<'_>,
        emit: &mut E,
    ) -> Option<bool> {
        let g = guard(self.vp);
        let mut poly = [CVert {
            p: [0.0; 4],
            b: [0.0; 3],
        }; MAX_POLY];
        for (k, &i) in tri.iter().enumerate() {
            let p = self.positions.get(i as usize)?;
            poly[k].p = p.map(f64::from);
            poly[k].b[k] = 1.0;
        }
        let mut len = 3usize;
        let mut tmp = poly;
        for k in 0..6 {
            if mask & (1 << k) == 0 {
                continue;
            }
            let mut out = 0usize;
            for i in 0..len {
                let a = poly[i];
                let b = poly[(i + 1) % len];
                let da = plane_dist(k, &a.p, g);
                let db = plane_dist(k, &b.p, g);
                if da >= 0.0 && out < MAX_POLY {
                    tmp[out] = a;
                    out += 1;
                }
                if ((da >= 0.0) != (db >= 0.0)) && out < MAX_POLY {
                    let t = da / (da - db);
                    let mut c = a;
                    for j in 0..4 {
                        c.p[j] = a.p[j] + (b.p[j] - a.p[j]) * t;
                    }
                    for j in 0..3 {
                        c.b[j] = a.b[j] + (b.b[j] - a.b[j]) * t;
                    }
                    tmp[out] = c;
                    out += 1;
                }
            }
            poly = tmp;
            len = out;
            if len < 3 {
                return None;
            }
        }
        let s0 = to_screen(self.vp, &poly[0].p);
        let mut any = false;
        for i in 1..len - 1 {
            let corners = [poly[0].b, poly[i].b, poly[i + 1].b];
            let t = Tri {
                v: [
                    s0,
                    to_screen(self.vp, &poly[i].p),
                    to_screen(self.vp, &poly[i + 1].p),
                ],
                corners: Some(&corners),
            };
            any |= self.raster(&t, id, band, emit);
        }
        Some(any)
    }

    /// Rasterize one screen triangle; `false` if culled or zero-area.
    fn raster<E: Emit + ?Sized>(
        &self,
        t: &Tri<'_>,
        id: u32,
        band: &mut Band<'_>,
        emit: &mut E,
    ) -> bool {
        let [v0, v1, v2] = &t.v;
        // Screen y is down, so CCW in NDC (front) has a negative screen-space cross product.
        let area = (v1.x - v0.x) * (v2.y - v0.y) - (v1.y - v0.y) * (v2.x - v0.x);
        if area == 0 {
            return false;
        }
        let front = area < 0;
        match self.cull {
            Cull::Back if !front => return false,
            Cull::Front if front => return false,
            _ => {}
        }
        let bx = centre_box(band.rect, [v0.x, v1.x, v2.x], [v0.y, v1.y, v2.y]);
        if bx.0 <= bx.1 && bx.2 <= bx.3 {
            self.scan(t, area, bx, id, band, emit);
        }
        true
    }

    /// The scanline loop of [`Pipe::raster`] for a kept triangle of signed `area` whose
    /// pixel-centre box in the band, `(row0, row1, col0, col1)`, is not empty.
    #[inline]
    fn scan<E: Emit + ?Sized>(
        &self,
        t: &Tri<'_>,
        area: i64,
        bx: (i64, i64, i64, i64),
        id: u32,
        band: &mut Band<'_>,
        emit: &mut E,
    ) {
        shlight_dispatch::run(
            #[inline(always)]
            |isa| self.scan_body(isa, t, area, bx, id, band, emit),
        );
    }

    /// [`Pipe::scan`]'s body, compiled once per [`shlight_dispatch`] path.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn scan_body<E: Emit + ?Sized>(
        &self,
        isa: Isa,
        t: &Tri<'_>,
        area: i64,
        (row0, row1, col0, col1): (i64, i64, i64, i64),
        id: u32,
        band: &mut Band<'_>,
        emit: &mut E,
    ) {
        let [v0, v1, v2] = &t.v;
        let half = SUB / 2;
        // Order so that the interior has positive edge functions; `perm[k]` is the fan corner
        // of ordered vertex k.
        let swap = area > 0;
        let (vs, perm) = if swap {
            ([v0, v2, v1], [0usize, 2, 1])
        } else {
            ([v0, v1, v2], [0usize, 1, 2])
        };
        let area = area.abs();
        // Edge k is opposite vertex k: from vs[k+1] to vs[k+2]; E(p) = A·(px−ax) + B·(py−ay).
        let mut ea = [0i64; 3];
        let mut eb = [0i64; 3];
        let mut eo = [(0i64, 0i64); 3];
        let mut bias = [0i64; 3];
        for k in 0..3 {
            let a = vs[(k + 1) % 3];
            let b = vs[(k + 2) % 3];
            ea[k] = b.y - a.y;
            eb[k] = a.x - b.x;
            eo[k] = (a.x, a.y);
            let top_left = (ea[k] > 0) | ((ea[k] == 0) & (eb[k] > 0));
            bias[k] = i64::from(!top_left);
        }
        // Per-triangle constants of the barycentric interpolation, in f32: screen weights
        // e_k = E_k / area; perspective weights e_k·(1/w_k), normalised by the largest 1/w.
        let inv_area = (1.0 / area as f64) as f32;
        let iw_max = vs[0].iw.max(vs[1].iw).max(vs[2].iw);
        let s = 1.0 / iw_max;
        let r = [
            (vs[0].iw * s) as f32,
            (vs[1].iw * s) as f32,
            (vs[2].iw * s) as f32,
        ];
        let z = [vs[0].z as f32, vs[1].z as f32, vs[2].z as f32];
        let k = TriConsts {
            step: [
                (ea[0] * SUB) as f32 * inv_area,
                (ea[1] * SUB) as f32 * inv_area,
            ],
            r,
            z,
            swap,
            perm,
            corners: t.corners,
            id,
            isa,
        };
        // Each row's span is first found whole, as if nothing were clipped (`lo_u..=hi_u`),
        // then clipped to the band: its first pixel is where the row's weights start from,
        // the same whatever the band or tile. Narrow triangles find it by testing the few
        // pixels of their bounding box (the same exact integer test); wide ones solve it with
        // three divisions.
        let (ucol0, ucol1) = centre_range([v0.x, v1.x, v2.x]);
        let narrow = ucol1 - ucol0 < NARROW_PIXELS;
        let stride = band.stride;
        let bx0 = band.x0 as usize;
        // Wide triangles: each edge's bound on a row's pixels, an exact quotient stepped
        // from row to row (no division per row).
        let mut bounds = [EdgeBound::default(); 3];
        if !narrow {
            let ys = row0 * SUB + half;
            for k in 0..3 {
                let k_at = eb[k] * (ys - eo[k].1) - ea[k] * eo[k].0;
                bounds[k] = EdgeBound::new(ea[k], eb[k], bias[k] - k_at - ea[k] * half);
            }
        }
        for py in row0..=row1 {
            if !narrow && py > row0 {
                for b in &mut bounds {
                    b.next_row();
                }
            }
            let ys = py * SUB + half;
            let mut lo = i64::MIN;
            let mut hi = i64::MAX;
            let mut k_at = [0i64; 3];
            for k in 0..3 {
                // E(x) = A·xs + K with xs = px·SUB + half; need E ≥ bias.
                k_at[k] = eb[k] * (ys - eo[k].1) - ea[k] * eo[k].0;
            }
            if narrow {
                lo = ucol1 + 1;
                hi = ucol0 - 1;
                // Branch-free: tiny triangles make these tests unpredictable. The edge
                // functions are stepped exactly (integers) from the first column.
                let xs = ucol0 * SUB + half;
                let mut e = [
                    ea[0] * xs + k_at[0],
                    ea[1] * xs + k_at[1],
                    ea[2] * xs + k_at[2],
                ];
                let st = [ea[0] * SUB, ea[1] * SUB, ea[2] * SUB];
                for px in ucol0..=ucol1 {
                    let inside = (e[0] >= bias[0]) & (e[1] >= bias[1]) & (e[2] >= bias[2]);
                    lo = if inside { lo.min(px) } else { lo };
                    hi = if inside { px } else { hi };
                    e[0] += st[0];
                    e[1] += st[1];
                    e[2] += st[2];
                }
            } else {
                for (k, b) in bounds.iter().enumerate() {
                    let a = ea[k];
                    if a > 0 {
                        lo = lo.max(-b.q);
                    } else if a < 0 {
                        hi = hi.min(b.q);
                    } else if b.q < 0 {
                        lo = 1;
                        hi = 0;
                    }
                    debug_assert_eq!(b.q, {
                        // The direct bound: A·(px·SUB + half) + K ≥ bias ⇔
                        // A·SUB·px ≥ rhs = bias − K − A·half.
                        let rhs = bias[k] - k_at[k] - a * half;
                        match a.signum() {
                            1 => -ceil_div_pos(rhs, a * SUB),
                            -1 => floor_div_pos(-rhs, -a * SUB),
                            _ => -rhs,
                        }
                    });
                }
            }
            // The whole span (bounded on both sides: some edge has `A > 0`, some `A < 0`, as
            // the three sum to 0 and the area is not), then clipped.
            let lo_u = lo;
            let (lo, hi) = (lo.max(col0), hi.min(col1));
            if lo > hi {
                continue;
            }
            let xs = lo_u * SUB + half;
            let y = py as u32;
            let row = (y - band.y0) as usize * stride;
            let span = RowSpan {
                y,
                lo,
                hi,
                i0: row.wrapping_add((lo as usize).wrapping_sub(bx0)),
                first: lo_u,
                e: [
                    (ea[0] * xs + k_at[0]) as f32 * inv_area,
                    (ea[1] * xs + k_at[1]) as f32 * inv_area,
                ],
                k: &k,
            };
            emit.row(&span, band.depth.as_deref_mut());
        }
    }
}

/// The per-triangle constants of a fan triangle's fragments (see [`Pipe::scan`]).
pub(crate) struct TriConsts<'t> {
    /// Screen weights 0 and 1 grow by these from one pixel to the next of a row (the exact
    /// integer steps of the edge functions, rounded, times `inv_area`).
    step: [f32; 2],
    /// Each ordered vertex's `1/w`, normalised by the largest.
    r: [f32; 3],
    /// Each ordered vertex's depth.
    z: [f32; 3],
    /// The vertices were reordered (1 ↔ 2) to make the edge functions positive inside.
    swap: bool,
    /// `perm[k]`: the fan corner of ordered vertex `k`.
    perm: [usize; 3],
    /// The input-triangle barycentrics of the fan triangle's corners (clipped triangles).
    corners: Option<&'t [[f64; 3]; 3]>,
    /// The input triangle.
    pub(crate) id: u32,
    /// The compiled copy this runs in.
    pub(crate) isa: Isa,
}

impl TriConsts<'_> {
    /// Screen-space weights and depth of the pixel `n` pixels after the first of a row whose
    /// weights 0 and 1 are `e` there (see [`RowSpan`]).
    #[inline(always)]
    fn weights(&self, e: [f32; 2], n: i64) -> ([f32; 3], f32) {
        let z = self.z;
        let n = n as f32;
        let e0 = e[0] + n * self.step[0];
        let e1 = e[1] + n * self.step[1];
        let e2 = 1.0 - e0 - e1;
        let zf = (e0 * z[0] + e1 * z[1] + e2 * z[2]).clamp(0.0, 1.0);
        ([e0, e1, e2], zf)
    }

    /// Perspective-correct barycentrics of the input triangle from screen weights `e`,
    /// without the clipped corners' mapping: `beta[k]` of ordered vertex `k`.
    #[inline(always)]
    fn beta(&self, e: [f32; 3]) -> [f32; 3] {
        let r = self.r;
        let p = [e[0] * r[0], e[1] * r[1], e[2] * r[2]];
        let q = 1.0 / (p[0] + p[1] + p[2]);
        [p[0] * q, p[1] * q, p[2] * q]
    }

    /// The input triangle's barycentrics from ordered `beta`.
    #[inline(always)]
    fn bary(&self, beta: [f32; 3]) -> [f32; 3] {
        match self.corners {
            // `b[perm[k]] = beta[k]`.
            None if self.swap => [beta[0], beta[2], beta[1]],
            None => beta,
            Some(c) => {
                let mut b = [0.0f32; 3];
                for k in 0..3 {
                    let ck = c[self.perm[k]];
                    for j in 0..3 {
                        b[j] += beta[k] * ck[j] as f32;
                    }
                }
                b
            }
        }
    }
}

/// One row's run of a fan triangle's pixels, `lo..=hi` of row `y`, all inside it (before the
/// depth test); pixel `lo` is at index `i0` of the band's buffers.
///
/// The screen weights of pixel `px` are `e + (px − first)·step` (weights 0 and 1; weight 2
/// is `1 −` their sum), where `first` is the first pixel of the triangle's whole row, before
/// any clipping to a band, tile or scissor, and `e` the exact edge values there rounded to
/// `f32` once and times `1/area`: each pixel's value is the same whichever band or tile
/// draws it, and, as the weights of a row's pixels all lie in `[0, 1]`, within a few `f32`
/// ulps of `1` of the exact ones.
pub(crate) struct RowSpan<'k> {
    pub(crate) y: u32,
    pub(crate) lo: i64,
    pub(crate) hi: i64,
    pub(crate) i0: usize,
    pub(crate) first: i64,
    pub(crate) e: [f32; 2],
    pub(crate) k: &'k TriConsts<'k>,
}

impl<'k> RowSpan<'k> {
    /// The span without its first `n` pixels.
    #[inline(always)]
    pub(crate) fn after(&self, n: usize) -> Self {
        Self {
            lo: self.lo + n as i64,
            i0: self.i0.wrapping_add(n),
            ..*self
        }
    }
}

/// The fragments of `s` one by one: the depth test against `depth` (none: every fragment
/// passes), then [`Emit::emit`] of those that pass. What [`Emit::row`] does unless an
/// emitter has a faster way to the same stores.
#[inline(always)]
pub(crate) fn row_fragments<E: Emit + ?Sized>(
    emit: &mut E,
    s: &RowSpan<'_>,
    mut depth: Option<&mut [f32]>,
) {
    let k = s.k;
    for (n, px) in (s.lo..=s.hi).enumerate() {
        let (e, zf) = k.weights(s.e, px - s.first);
        let i = s.i0.wrapping_add(n);
        if let Some(d) = depth.as_deref_mut() {
            let Some(slot) = d.get_mut(i) else { continue };
            if zf >= *slot {
                continue;
            }
            *slot = zf;
        }
        let b = k.bary(k.beta(e));
        emit.emit(i, px as u32, s.y, k.id, zf, b);
    }
}

/// The pixels [`row_quads`] handles at a time.
pub(crate) const QUAD: usize = 4;

/// A quad's results: which of its pixels passed the depth test (all-ones lanes) and their
/// input-triangle barycentrics 1 and 2, each lane bit for bit what [`row_fragments`] gives
/// that pixel.
pub(crate) struct Quad {
    pub(crate) pass: f32x4,
    pub(crate) b1: f32x4,
    pub(crate) b2: f32x4,
}

/// `mask.blend(t, f)` (lane by lane `mask ? t : f` for a comparison's mask), as one
/// `blendvps` in the AVX2 copy ([`Isa::blendv`]) and `wide`'s bit select otherwise: the same
/// lanes either way.
#[inline(always)]
pub(crate) fn blend(isa: Isa, mask: f32x4, t: f32x4, f: f32x4) -> f32x4 {
    match isa.blendv(mask.to_array(), t.to_array(), f.to_array()) {
        Some(v) => f32x4::from(v),
        None => mask.blend(t, f),
    }
}

/// The pixels of row span `s` of an unclipped triangle, [`QUAD`] at a time in SIMD lanes
/// (`wide::f32x4`): the depth test against and store into `depth` (indexed from `s.i0`),
/// then `store(offset, quad)` for the quad at `s.i0 + offset` when any of its pixels passed.
/// A last partial quad has its extra lanes masked off (they read and write back the values
/// there, so `store` must leave masked lanes as they are); it is left out when `depth` ends
/// before it. Returns how many of the span's pixels it did (0 for a clipped triangle or a
/// span outside `depth`); the caller does the rest with [`row_fragments`].
///
/// Each lane's values are those of [`row_fragments`] bit for bit (the same weights from the
/// row's first pixel, the same operations in the same order), except that the depth is clamped
/// to `[0, 1]` by `maxps`/`minps`, which give `+0` where the scalar `clamp` keeps `−0`: the
/// same comparisons.
#[inline(always)]
pub(crate) fn row_quads(
    s: &RowSpan<'_>,
    depth: &mut [f32],
    mut store: impl FnMut(usize, &Quad),
) -> usize {
    let k = s.k;
    let n = usize::try_from(s.hi - s.lo + 1).unwrap_or(0);
    // Whole quads, and a last partial one with its extra lanes masked off when the buffer
    // holds them (they read and write back what is there: other pixels of the band).
    let whole = n.div_ceil(QUAD) * QUAD;
    let cover = if s.i0.saturating_add(whole) <= depth.len() {
        whole
    } else {
        n / QUAD * QUAD
    };
    let (None, Some(d)) = (k.corners, depth.get_mut(s.i0..s.i0.wrapping_add(cover))) else {
        return 0;
    };
    let ([z0, z1, z2], [r0, r1, r2]) = (k.z, k.r);
    let (zero, one) = (f32x4::ZERO, f32x4::ONE);
    // Splats one by one: `[a, b].map(f32x4::splat)` was built in memory by scalar stores
    // and read back as vectors, which stalls on store forwarding.
    let (e0r, e1r) = (f32x4::splat(s.e[0]), f32x4::splat(s.e[1]));
    let (st0, st1) = (f32x4::splat(k.step[0]), f32x4::splat(k.step[1]));
    // Each lane's pixel, counted from the row's first (`px − first`, exact in `f32`: the
    // guard band keeps screen positions within `2¹⁹` pixels), and the end of the span.
    let n0 = (s.lo - s.first) as f32;
    // (A splat plus constant lanes: a vector built from four scalars went through memory.)
    let mut at = f32x4::splat(n0) + f32x4::from([0.0, 1.0, 2.0, 3.0]);
    let end = f32x4::splat((s.hi + 1 - s.first) as f32);
    let four = f32x4::splat(QUAD as f32);
    let two = f32x4::splat(2.0);
    for (q, d) in d.chunks_exact_mut(QUAD).enumerate() {
        let Ok(d) = <&mut [f32; QUAD]>::try_from(d) else {
            continue;
        };
        // Lanes past the span's end.
        let beyond = at.cmp_ge(end);
        let e0 = e0r + at * st0;
        let e1 = e1r + at * st1;
        at += four;
        let e2 = one - e0 - e1;
        // Plain `maxps`/`minps`: the depth is never NaN inside the span (finite vertices,
        // non-zero area), so their NaN rules do not matter.
        let zf = (e0 * z0 + e1 * z1 + e2 * z2).fast_max(zero).fast_min(one);
        // 2 past the span's end, beyond every depth: no test passes there and the minimum
        // below keeps the stored depth (no NaN, whose `min` rules differ between targets).
        let zf = zf.fast_max(beyond & two);
        let old = f32x4::from(*d);
        // The scalar test: a fragment passes unless `zf >= depth` (neither is ever NaN); the
        // stored depth is then `min(zf, depth)`, the same value either way on ties (both
        // `+0` or more: `zf` was clamped by `maxps` with `+0`, which gives `+0` for `−0`).
        let pass = zf.cmp_lt(old);
        *d = zf.fast_min(old).into();
        if pass.none() {
            continue;
        }
        let (p0, p1, p2) = (e0 * r0, e1 * r1, e2 * r2);
        let qq = one / (p0 + p1 + p2);
        let (beta1, beta2) = (p1 * qq, p2 * qq);
        let (b1, b2) = if k.swap {
            (beta2, beta1)
        } else {
            (beta1, beta2)
        };
        store(q * QUAD, &Quad { pass, b1, b2 });
    }
    cover.min(n)
}

/// `(first, last)`: the pixels whose centres (`p·SUB + SUB/2`) lie between the least and the
/// greatest of the fixed-point coordinates `v` (of one axis), with no clipping (empty when
/// `first > last`).
#[inline(always)]
fn centre_range(v: [i64; 3]) -> (i64, i64) {
    let lo = v[0].min(v[1]).min(v[2]);
    let hi = v[0].max(v[1]).max(v[2]);
    let half = SUB / 2;
    // SUB is a power of two: floor division is an arithmetic shift (and ceil its mirror).
    let b = super::SUBPIXEL_BITS;
    (-((half - lo) >> b), (hi - half) >> b)
}

/// `(row0, row1, col0, col1)`: the pixels of `sc` whose centre (`p·SUB + SUB/2`) lies in the
/// bounding box of the fixed-point vertices `xs`, `ys` (empty when `row0 > row1` or
/// `col0 > col1`).
#[inline(always)]
fn centre_box(sc: Rect, xs: [i64; 3], ys: [i64; 3]) -> (i64, i64, i64, i64) {
    let (row0, row1) = centre_range(ys);
    let (col0, col1) = centre_range(xs);
    (
        row0.max(i64::from(sc.y0)),
        row1.min(i64::from(sc.y1) - 1),
        col0.max(i64::from(sc.x0)),
        col1.min(i64::from(sc.x1) - 1),
    )
}

#[inline]
pub(crate) fn floor_div(a: i64, b: i64) -> i64 {
    let q = a / b;
    if (a % b != 0) && ((a < 0) != (b < 0)) {
        q - 1
    } else {
        q
    }
}

/// One edge's bound on the pixels of a row of a wide triangle, stepped row by row.
///
/// The pixel `px` of a row is inside the edge when `A·SUB·px ≥ rhs` (`rhs = bias − K − A·half`,
/// see [`Pipe::scan`]); from one row to the next `rhs` falls by `B·SUB`. Kept as
/// `q = ⌊−rhs / d⌋` with `d = |A|·SUB` (`d = 1` when `A = 0`) and the remainder, so that the
/// bound is `px ≥ −q` for `A > 0`, `px ≤ q` for `A < 0`, and, for `A = 0`, no pixel when
/// `q < 0`: exactly the quotients [`ceil_div_pos`] and [`floor_div_pos`] give, one division
/// per triangle instead of one per row.
#[derive(Clone, Copy, Default)]
struct EdgeBound {
    q: i64,
    /// `−rhs − q·d`, in `0..d`.
    rem: i64,
    d: i64,
    /// `B·SUB = cq·d + cr`, `cr` in `0..d`.
    cq: i64,
    cr: i64,
}

impl EdgeBound {
    #[inline]
    fn new(a: i64, b: i64, rhs: i64) -> Self {
        let d = if a == 0 { 1 } else { a.abs() * SUB };
        let v = -rhs;
        // One `f64` division for both quotients.
        let inv = 1.0 / d as f64;
        let q = floor_div_pos_by(v, d, inv);
        let c = b * SUB;
        let cq = floor_div_pos_by(c, d, inv);
        Self {
            q,
            rem: v - q * d,
            d,
            cq,
            cr: c - cq * d,
        }
    }

    /// The next row: `−rhs` grows by `B·SUB`.
    #[inline(always)]
    fn next_row(&mut self) {
        self.q += self.cq;
        self.rem += self.cr;
        let carry = i64::from(self.rem >= self.d);
        self.q += carry;
        self.rem -= carry * self.d;
    }
}

/// `⌈a / b⌉` for `b > 0` without an integer division (tens of cycles on common CPUs): the
/// `f64` quotient (three roundings of `2⁻⁵³`: within one of the exact one when it is below
/// `2⁵¹`), corrected by exact (saturating) products, one step each way branch-free and then
/// as many as needed. Equals the test reference `ceil_div` (tested).
#[inline]
fn ceil_div_pos(a: i64, b: i64) -> i64 {
    let q0 = (a as f64 / b as f64) as i64;
    // Off by one either way at most for the quotients real triangles give (branch-free:
    // which way is as good as random); the loops finish larger errors.
    let mut q = q0 + i64::from(q0.saturating_mul(b) < a)
        - i64::from(q0.saturating_sub(1).saturating_mul(b) >= a);
    while q.saturating_mul(b) < a {
        q += 1;
    }
    while q.saturating_sub(1).saturating_mul(b) >= a {
        q -= 1;
    }
    q
}

/// `⌊a / b⌋` for `b > 0`, as [`ceil_div_pos`]. Equals [`floor_div`] (tested).
#[inline]
fn floor_div_pos(a: i64, b: i64) -> i64 {
    floor_div_pos_by(a, b, 1.0 / b as f64)
}

/// [`floor_div_pos`] given `inv_b = 1 / b` in `f64` (one division for several quotients by
/// `b`): `a · inv_b` rounds four times instead of three, still within one of the exact
/// quotient below `2⁵⁰`, and the corrections make it exact at any size.
#[inline]
fn floor_div_pos_by(a: i64, b: i64, inv_b: f64) -> i64 {
    let q0 = (a as f64 * inv_b) as i64;
    // As in `ceil_div_pos`.
    let mut q = q0 - i64::from(q0.saturating_mul(b) > a)
        + i64::from(q0.saturating_add(1).saturating_mul(b) <= a);
    while q.saturating_mul(b) > a {
        q -= 1;
    }
    while q.saturating_add(1).saturating_mul(b) <= a {
        q += 1;
    }
    q
}

/// `⌈a / b⌉` by integer division (the reference of [`ceil_div_pos`]).
#[cfg(test)]
#[inline]
pub(crate) fn ceil_div(a: i64, b: i64) -> i64 {
    -floor_div(-a, b)
}

/// A pixel rectangle containing every fragment the triangles over `verts` can produce: the
/// bounding box of the projected vertices widened by a pixel, or the whole viewport when any
/// vertex is outside a clip plane (clipped triangles reach the guard band); empty without
/// vertices.
pub(crate) fn screen_bounds(vp: Viewport, verts: &[PVert]) -> Rect {
    let full = Rect {
        x0: 0,
        y0: 0,
        x1: vp.width,
        y1: vp.height,
    };
    let (mut x0, mut y0, mut x1, mut y1) = (i64::MAX, i64::MAX, i64::MIN, i64::MIN);
    for v in verts {
        if v.code != 0 {
            return full;
        }
        x0 = x0.min(i64::from(v.x));
        y0 = y0.min(i64::from(v.y));
        x1 = x1.max(i64::from(v.x));
        y1 = y1.max(i64::from(v.y));
    }
    if x0 > x1 {
        return Rect {
            x0: 0,
            y0: 0,
            x1: 0,
            y1: 0,
        };
    }
    let clampx = |p: i64| p.clamp(0, i64::from(vp.width)) as u32;
    let clampy = |p: i64| p.clamp(0, i64::from(vp.height)) as u32;
    Rect {
        x0: clampx(floor_div(x0, SUB) - 1),
        y0: clampy(floor_div(y0, SUB) - 1),
        x1: clampx(floor_div(x1, SUB) + 2),
        y1: clampy(floor_div(y1, SUB) + 2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The division-free span bounds against the integer divisions, on random operands of
    /// every magnitude the scanline loop meets (up to `2^61`) and on exact multiples ± 1.
    #[test]
    fn division_free_quotients_equal_integer_division() {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..400_000 {
            let r = next();
            let abits = (r % 62) as u32;
            let bbits = ((r >> 8) % 40) as u32;
            let a =
                (next() >> (64 - abits.max(1))) as i64 * if r & (1 << 20) != 0 { -1 } else { 1 };
            let b = ((next() >> (64 - bbits.max(1))) as i64).max(1);
            for a in [a, a / b * b, a / b * b + 1, a / b * b - 1] {
                assert_eq!(ceil_div_pos(a, b), ceil_div(a, b), "ceil({a} / {b})");
                assert_eq!(floor_div_pos(a, b), floor_div(a, b), "floor({a} / {b})");
            }
        }
    }

    /// The inline rounding against `libm::round` on halves, near-halves and a spread of
    /// values up to the clamp.
    #[test]
    fn round_half_away_equals_libm() {
        let mut vals = alloc::vec![0.0f64, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, f64::NAN];
        let lim = CLAMP_PIXELS * SUB as f64;
        vals.extend([
            lim,
            -lim,
            0.499_999_999_999_999_94,
            -0.499_999_999_999_999_94,
        ]);
        let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let v = (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * lim - lim;
            vals.extend([v, libm::floor(v) + 0.5, libm::floor(v) - 0.5]);
        }
        for v in vals {
            let want = libm::round(v) as i64;
            assert_eq!(round_half_away(v), want, "round({v})");
        }
    }
}

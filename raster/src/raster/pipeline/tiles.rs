//! Binning triangles to screen tiles, and drawing a tile's list: the tiled frame's half of
//! the pipeline. A tile receives exactly the fragments a full draw gives its pixels (the same
//! per-triangle decisions, [`Pipe::classify`], and the same scanline loop).

use super::{Band, Class, Emit, Pipe, Tri};
use crate::raster::{RasterStats, Rect, Viewport};
use alloc::vec::Vec;

/// A screen-tile grid over the viewport: tiles of `tw × th` pixels (powers of two, so that
/// binning shifts instead of dividing), `nx × ny` of them, tile `(tx, ty)` at index
/// `ty·nx + tx`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TileGrid {
    pub(crate) tw: u32,
    pub(crate) th: u32,
    /// `log2 tw`, `log2 th`.
    sw: u32,
    sh: u32,
    pub(crate) nx: u32,
    pub(crate) ny: u32,
}

impl TileGrid {
    /// Tiles of `2^sw × 2^sh` pixels (each shift at most 15) covering `vp`.
    pub(crate) fn new(vp: Viewport, sw: u32, sh: u32) -> Self {
        let (sw, sh) = (sw.min(15), sh.min(15));
        let (tw, th) = (1u32 << sw, 1u32 << sh);
        Self {
            tw,
            th,
            sw,
            sh,
            nx: vp.width.div_ceil(tw),
            ny: vp.height.div_ceil(th),
        }
    }

    /// Number of tiles.
    pub(crate) fn len(&self) -> usize {
        self.nx as usize * self.ny as usize
    }

    /// The pixels of tile `(tx, ty)`, clamped to `vp`.
    pub(crate) fn rect(&self, vp: Viewport, tx: u32, ty: u32) -> Rect {
        let x0 = tx.saturating_mul(self.tw).min(vp.width);
        let y0 = ty.saturating_mul(self.th).min(vp.height);
        Rect {
            x0,
            y0,
            x1: x0.saturating_add(self.tw).min(vp.width),
            y1: y0.saturating_add(self.th).min(vp.height),
        }
    }
}

/// An [`Emit`] that receives nothing (only the counts of a draw are wanted).
struct NoEmit;

impl Emit for NoEmit {
    #[inline]
    fn emit(&mut self, _i: usize, _x: u32, _y: u32, _tri: u32, _z: f32, _b: [f32; 3]) {}
}

impl Pipe<'_> {
    /// Bin the triangles `first..` (`first` plus their position in `tris`) to the tiles of
    /// `grid` whose pixels they may cover, in triangle order, appending their indices to
    /// `bins` (one list per tile). A triangle inside every clip plane goes to the tiles its
    /// pixel-centre bounding box meets; a clipped one that survives to every tile. Returns
    /// the counts a full draw of these triangles gives (they do not depend on the pixels).
    pub(crate) fn bin(
        &self,
        first: usize,
        tris: &[[u32; 3]],
        grid: &TileGrid,
        bins: &mut [Vec<u32>],
    ) -> RasterStats {
        let mut stats = RasterStats::default();
        let full = Rect {
            x0: 0,
            y0: 0,
            x1: self.vp.width,
            y1: self.vp.height,
        };
        let nx = grid.nx as usize;
        let (sw, sh) = (grid.sw, grid.sh);
        let mut none = Band {
            rect: Rect {
                x0: 0,
                y0: 0,
                x1: 0,
                y1: 0,
            },
            x0: 0,
            y0: 0,
            stride: 0,
            depth: None,
        };
        for (k, tri) in tris.iter().enumerate() {
            let id = (first + k) as u32;
            match self.classify(tri, full) {
                Class::Skipped => stats.skipped += 1,
                Class::Outside => stats.outside += 1,
                Class::Culled => stats.culled += 1,
                Class::Inside(_, _, (row0, row1, col0, col1)) => {
                    stats.drawn += 1;
                    if row0 > row1 || col0 > col1 {
                        continue;
                    }
                    // Inside the viewport, so non-negative and below its size.
                    let (tx0, tx1) = ((col0 >> sw) as usize, (col1 >> sw) as usize);
                    let (ty0, ty1) = ((row0 >> sh) as usize, (row1 >> sh) as usize);
                    for ty in ty0..=ty1 {
                        for tx in tx0..=tx1 {
                            if let Some(b) = bins.get_mut(ty * nx + tx) {
                                b.push(id);
                            }
                        }
                    }
                }
                Class::Clipped(mask) => {
                    stats.clipped += 1;
                    match self.clip(tri, mask, id, &mut none, &mut NoEmit) {
                        Some(true) => {
                            stats.drawn += 1;
                            for b in bins.iter_mut() {
                                b.push(id);
                            }
                        }
                        Some(false) => stats.culled += 1,
                        None => stats.outside += 1,
                    }
                }
            }
        }
        stats
    }

    /// Rasterize the triangles `ids` (in this order) into `band`: for the pixels of
    /// `band.rect`, exactly what [`Pipe::run`] draws there.
    pub(crate) fn draw_ids<E: Emit + ?Sized>(
        &self,
        ids: &[u32],
        band: &mut Band<'_>,
        emit: &mut E,
    ) {
        for &id in ids {
            let Some(tri) = self.triangles.get(id as usize) else {
                continue;
            };
            match self.classify(tri, band.rect) {
                Class::Inside(v, area, bx) if bx.0 <= bx.1 && bx.2 <= bx.3 => {
                    self.scan(&Tri { v, corners: None }, area, bx, id, band, emit);
                }
                Class::Clipped(mask) => {
                    self.clip(tri, mask, id, band, emit);
                }
                _ => {}
            }
        }
    }
}

//! The one place that calls the renderer (`shlight_raster::render`): relight, then the fused
//! tiled rasterize + resolve ([`Renderer::draw`]), then PNG-encode, each timed.

use shlight_raster::raster::RasterStats;
use shlight_raster::render::{RenderError, Renderer, Scene};
use std::time::Instant;

/// A rendered, encoded frame.
pub(crate) struct Frame {
    /// The PNG file contents.
    pub png: Vec<u8>,
    /// What the rasterizer did with the triangles.
    pub stats: RasterStats,
    /// Seconds in [`Renderer::relight`].
    pub relight: f64,
    /// Seconds in [`Renderer::draw`]: binning, rasterization and resolve (shading, tone map
    /// into the pixmap), fused tile by tile.
    pub draw: f64,
    /// Seconds encoding the PNG.
    pub png_encode: f64,
}

/// Why a frame failed.
pub(crate) enum FrameError {
    /// A phase of the frame failed.
    Render(RenderError),
    /// PNG encoding failed.
    Encode(String),
}

/// Renders `scene` with `renderer` and encodes the pixmap as PNG.
pub(crate) fn render(renderer: &mut Renderer, scene: &Scene<'_>) -> Result<Frame, FrameError> {
    let t = Instant::now();
    renderer.relight(scene).map_err(FrameError::Render)?;
    let relight = t.elapsed().as_secs_f64();
    let t = Instant::now();
    renderer.draw(scene).map_err(FrameError::Render)?;
    let draw = t.elapsed().as_secs_f64();
    let stats = renderer.stats();
    let pixmap = renderer.pixmap();
    let t = Instant::now();
    let png = pixmap
        .encode_png()
        .map_err(|e| FrameError::Encode(e.to_string()))?;
    let png_encode = t.elapsed().as_secs_f64();
    Ok(Frame {
        png,
        stats,
        relight,
        draw,
        png_encode,
    })
}

//! 3D views of spherical functions: a latitude–longitude sphere mesh (poles shared, the
//! `φ = 0` seam welded, so normals are smooth everywhere), displaced along each direction by a
//! radius, coloured per vertex, lit by a fixed key light and rasterized by
//! `shlight_raster::raster` (depth test, 2 × 2 supersampling resolved in linear light), then
//! composited over the figure with the exact sRGB transfer function.
//!
//! Frames: a function is given in the SH frame (`θ` from `+z`); it is shown with SH `+z` up,
//! i.e. world `(X, Y, Z) = (x, z, −y)` (a rotation, right-handed, +Y up), seen from
//! a direction given per view ([`VIEW_FROM`] by default).

use super::FigureError;
use shlight_core::Vec3;
use shlight_raster::raster::{Camera, ClipMesh, Cull, Framebuffer, RasterOptions, Viewport};
use tiny_skia::{Pixmap, PremultipliedColorU8};

/// Where the camera sits, as a world direction from the origin: in front, to the right and
/// a little above, so the SH `x`, `y` and `z` axes are all seen at an angle.
pub const VIEW_FROM: Vec3 = Vec3::new(1.0, 0.75, 1.6);

/// The key light (world direction toward it).
const LIGHT_FROM: Vec3 = Vec3::new(-0.4, 0.8, 0.9);

/// Supersampling per axis.
const SSAA: u32 = 2;

/// The SH-frame direction `d` in the world frame: `(x, z, −y)`.
#[must_use]
pub fn sh_to_world(d: Vec3) -> Vec3 {
    Vec3::new(d.x, d.z, -d.y)
}

/// Positive values: green (linear RGB).
pub const POSITIVE: [f32; 3] = [0.05, 0.45, 0.08];
/// Negative values: red (linear RGB).
pub const NEGATIVE: [f32; 3] = [0.62, 0.04, 0.03];

/// A unit-sphere grid: `n_theta` latitude steps (rings at `θ = kπ/n_theta`, the poles single
/// vertices) times `n_phi` longitudes. Directions in the SH frame.
#[derive(Clone, Debug)]
pub struct SphereGrid {
    /// Unit directions (SH frame).
    pub dirs: Vec<Vec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl SphereGrid {
    /// The grid; `n_theta ≥ 2` and `n_phi ≥ 3` are enforced by clamping.
    #[must_use]
    pub fn new(n_theta: u32, n_phi: u32) -> Self {
        let (nt, np) = (n_theta.max(2), n_phi.max(3));
        let mut dirs = vec![Vec3::new(0.0, 0.0, 1.0)];
        for k in 1..nt {
            let th = std::f64::consts::PI * f64::from(k) / f64::from(nt);
            for j in 0..np {
                let ph = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(np);
                dirs.push(Vec3::new(
                    (th.sin() * ph.cos()) as f32,
                    (th.sin() * ph.sin()) as f32,
                    th.cos() as f32,
                ));
            }
        }
        dirs.push(Vec3::new(0.0, 0.0, -1.0));
        let south = (dirs.len() - 1) as u32;
        let ring = |k: u32, j: u32| 1 + (k - 1) * np + (j % np);
        let mut triangles = Vec::new();
        for j in 0..np {
            // Outward counter-clockwise: φ increases counter-clockwise seen from +z.
            triangles.push([0, ring(1, j), ring(1, j + 1)]);
            triangles.push([south, ring(nt - 1, j + 1), ring(nt - 1, j)]);
        }
        for k in 1..nt - 1 {
            for j in 0..np {
                let (a, b) = (ring(k, j), ring(k, j + 1));
                let (c, d) = (ring(k + 1, j), ring(k + 1, j + 1));
                triangles.push([a, c, d]);
                triangles.push([a, d, b]);
            }
        }
        Self { dirs, triangles }
    }
}

/// A coloured surface in the world frame.
#[derive(Clone, Debug)]
pub struct Surface {
    /// World positions.
    pub positions: Vec<Vec3>,
    /// Linear RGB base colour per vertex.
    pub colours: Vec<[f32; 3]>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Shaded by the key light (`true`, the default of [`Surface::displaced`]) or drawn in
    /// its exact base colours (`false`, for colour maps read against a colour bar).
    pub lit: bool,
}

impl Surface {
    /// `grid` with each direction `d` moved to `radius(d) · d` and coloured `colour(d)`;
    /// non-finite radii become 0.
    #[must_use]
    pub fn displaced(
        grid: &SphereGrid,
        radius: impl Fn(Vec3) -> f32,
        colour: impl Fn(Vec3) -> [f32; 3],
    ) -> Self {
        let positions = grid
            .dirs
            .iter()
            .map(|&d| {
                let r = radius(d);
                sh_to_world(d) * if r.is_finite() { r } else { 0.0 }
            })
            .collect();
        let colours = grid.dirs.iter().map(|&d| colour(d)).collect();
        Self {
            positions,
            colours,
            triangles: grid.triangles.clone(),
            lit: true,
        }
    }

    /// The largest distance of a vertex from the origin (0 for an empty surface).
    #[must_use]
    pub fn extent(&self) -> f32 {
        self.positions
            .iter()
            .map(|p| p.length())
            .fold(0.0, f32::max)
    }
}

/// What a view frames: a sphere (`center`, `radius`) in the world frame, seen from the world
/// direction `from`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// Centre of the framed sphere.
    pub center: Vec3,
    /// Radius of the framed sphere (non-positive or non-finite: 1).
    pub radius: f32,
    /// Direction from the centre toward the camera.
    pub from: Vec3,
}

impl Framing {
    /// A sphere of `radius` about the origin, seen from [`VIEW_FROM`].
    #[must_use]
    pub fn origin(radius: f32) -> Self {
        Self {
            center: Vec3::ZERO,
            radius,
            from: VIEW_FROM,
        }
    }
}

/// A rendered view: linear premultiplied RGB and coverage per pixel, `width × height`.
#[derive(Clone, Debug)]
pub struct View {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB premultiplied by coverage, then coverage.
    pub pixels: Vec<[f32; 4]>,
}

/// Renders `surface` into a `width × height` view of `framing` (30° field of view).
///
/// A lit surface is shaded base colour × (0.3 + 0.7 · max(0, n·l)), with the normal turned
/// toward the camera (both sides of a lobe look lit from the front); an unlit one keeps its
/// base colours exactly.
///
/// # Errors
/// [`FigureError::Raster`] for a zero or huge size or an unusable camera.
pub fn render(
    surface: &Surface,
    width: u32,
    height: u32,
    framing: Framing,
) -> Result<View, FigureError> {
    let raster = |e: &dyn std::fmt::Display| FigureError::Raster(e.to_string());
    let vp = Viewport::new(width.saturating_mul(SSAA), height.saturating_mul(SSAA))
        .map_err(|e| raster(&e))?;
    let r = if framing.radius.is_finite() && framing.radius > 0.0 {
        framing.radius
    } else {
        1.0
    };
    let cam = Camera::framing(
        framing.center,
        r * 1.04,
        framing.from,
        Vec3::Y,
        30.0,
        vp.aspect(),
    )
    .map_err(|e| raster(&e))?;
    let m = cam.view_projection(vp.aspect()).map_err(|e| raster(&e))?;
    // Area-weighted vertex normals.
    let mut normals = vec![Vec3::ZERO; surface.positions.len()];
    for t in &surface.triangles {
        let p = |i: u32| {
            surface
                .positions
                .get(i as usize)
                .copied()
                .unwrap_or(Vec3::ZERO)
        };
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let n = (b - a).cross(c - a);
        for &i in t {
            if let Some(v) = normals.get_mut(i as usize) {
                *v += n;
            }
        }
    }
    let light = LIGHT_FROM.try_normalize().unwrap_or(Vec3::Y);
    let mut attrs = Vec::with_capacity(surface.positions.len() * 3);
    for ((p, n), c) in surface.positions.iter().zip(&normals).zip(&surface.colours) {
        let mut n = n
            .try_normalize()
            .unwrap_or_else(|| p.try_normalize().unwrap_or(Vec3::Y));
        if n.dot(cam.eye - *p) < 0.0 {
            n = -n;
        }
        let shade = if surface.lit {
            0.3 + 0.7 * n.dot(light).max(0.0)
        } else {
            1.0
        };
        attrs.extend_from_slice(&[c[0] * shade, c[1] * shade, c[2] * shade]);
    }
    let clip: Vec<[f32; 4]> = surface
        .positions
        .iter()
        .map(|&p| m.transform_point(p))
        .collect();
    let mut fb = Framebuffer::new(vp);
    fb.draw(
        &ClipMesh {
            positions: &clip,
            attributes: &attrs,
            attributes_per_vertex: 3,
            triangles: &surface.triangles,
        },
        &RasterOptions {
            cull: Cull::None,
            ..RasterOptions::default()
        },
    )
    .map_err(|e| raster(&e))?;
    let mut pixels = Vec::with_capacity(width as usize * height as usize);
    let k = (SSAA * SSAA) as f32;
    for y in 0..height {
        for x in 0..width {
            let mut acc = [0.0f32; 4];
            for sy in 0..SSAA {
                for sx in 0..SSAA {
                    let (px, py) = (x * SSAA + sx, y * SSAA + sy);
                    if fb.depth.get(px, py).is_some_and(|d| d < 1.0) {
                        let c = fb.get(px, py).unwrap_or([0.0; 3]);
                        acc = [acc[0] + c[0], acc[1] + c[1], acc[2] + c[2], acc[3] + 1.0];
                    }
                }
            }
            pixels.push(acc.map(|v| v / k));
        }
    }
    Ok(View {
        width,
        height,
        pixels,
    })
}

/// The sRGB encoding of a linear value in `[0, 1]` (IEC 61966-2-1, clamped), in `f64`.
#[must_use]
pub fn linear_to_srgb(c: f64) -> f64 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The linear value of an sRGB-encoded value in `[0, 1]` (IEC 61966-2-1, clamped).
#[must_use]
pub fn srgb_to_linear(c: f64) -> f64 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A linear colour as 8-bit sRGB (rounded).
#[must_use]
pub fn to_srgb8(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| (linear_to_srgb(f64::from(v)) * 255.0).round() as u8)
}

/// Composites `view` over `pm` with its top-left corner at `(x, y)`, blending in linear light.
pub fn composite(pm: &mut Pixmap, view: &View, x: i64, y: i64) {
    let (w, h) = (i64::from(pm.width()), i64::from(pm.height()));
    let pixels = pm.pixels_mut();
    for vy in 0..i64::from(view.height) {
        for vx in 0..i64::from(view.width) {
            let (px, py) = (x + vx, y + vy);
            if px < 0 || py < 0 || px >= w || py >= h {
                continue;
            }
            let Some(src) = view.pixels.get((vy * i64::from(view.width) + vx) as usize) else {
                continue;
            };
            if src.get(3).is_none_or(|a| *a <= 0.0) {
                continue;
            }
            let Some(dst) = pixels.get_mut((py * w + px) as usize) else {
                continue;
            };
            let [sr, sg, sb, sa] = *src;
            let over = |s: f32, bg: u8| -> u8 {
                let b = srgb_to_linear(f64::from(bg) / 255.0);
                let lin = f64::from(s) + b * f64::from(1.0 - sa);
                (linear_to_srgb(lin) * 255.0).round() as u8
            };
            let (r, g, b) = (
                over(sr, dst.red()),
                over(sg, dst.green()),
                over(sb, dst.blue()),
            );
            if let Some(c) = PremultipliedColorU8::from_rgba(r, g, b, 255) {
                *dst = c;
            }
        }
    }
}

/// The colour map of the colour-mapped spheres and bars: dark blue → teal → yellow, linear in
/// sRGB between five stops, for `t ∈ [0, 1]` (clamped).
#[must_use]
pub fn colour_map(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [40.0, 20.0, 90.0],
        [45.0, 90.0, 160.0],
        [30.0, 160.0, 140.0],
        [150.0, 205.0, 70.0],
        [250.0, 230.0, 40.0],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (
        STOPS.get(i).copied().unwrap_or([0.0; 3]),
        STOPS.get(i + 1).copied().unwrap_or([0.0; 3]),
    );
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * f).round().clamp(0.0, 255.0) as u8)
}

/// [`colour_map`] as a linear colour (for per-vertex colours).
#[must_use]
pub fn colour_map_linear(t: f64) -> [f32; 3] {
    colour_map(t).map(|c| srgb_to_linear(f64::from(c) / 255.0) as f32)
}

/// The legend of a sign-coloured figure at baseline `y` from `x`: a [`POSITIVE`] and a
/// [`NEGATIVE`] swatch labelled `labels`, then a grey `note`.
///
/// # Errors
/// [`FigureError::Font`] if the font fails.
pub fn sign_legend(
    pm: &mut Pixmap,
    s: &super::plot::Style,
    x: f32,
    y: f32,
    labels: [&str; 2],
    note: &str,
) -> Result<(), FigureError> {
    use super::plot;
    use super::text::{self, Anchor};
    let x = plot::swatch(pm, s, x, y, to_srgb8(POSITIVE), labels[0])?;
    let x = plot::swatch(pm, s, x + s.px(30.0), y, to_srgb8(NEGATIVE), labels[1])?;
    text::draw(
        pm,
        note,
        x + s.px(40.0),
        y,
        s.small(),
        Anchor::Left,
        plot::GREY,
    )
}

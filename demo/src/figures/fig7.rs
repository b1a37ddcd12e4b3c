//! Figure 7: band-limited expansions of a function with a sharp edge — the spherical cap
//! `f(ω) = 1` for `θ < 50°`, else `0` — at orders 0–3, and the same expansions windowed.
//!
//! The coefficients come from [`project_quadrature`] on a 256 × 8 Gauss–Legendre × uniform-φ
//! rule (the cap is zonal, so 8 azimuths are exact; the edge limits the `θ` rule to about
//! `1e-3`, checked against the closed form [`shlight_core::Zh::cap`] in the tests). Order `n`
//! keeps bands `0..=n`; the windowed version multiplies band `l` by the Hanning factor of
//! width `n + 1` ([`Window::hanning`]), which keeps every band of the order but damps the top
//! ones and so the ringing (the negative lobes).
//!
//! Top row: the great-circle slice through the cap's axis (the `xz` plane, signed angle from
//! `+z`); below: the truncated and the windowed expansions as displaced spheres, radius
//! `|f̃(ω)|`, green positive and red negative, all at one scale.

use super::FigureError;
use super::plot::{self, Axes, GREY, INK, PALETTE};
use super::text::{self, Anchor};
use super::view3d::{self, NEGATIVE, POSITIVE, SphereGrid, Surface};
use shlight_core::project::project_quadrature;
use shlight_core::quadrature::SphereQuadrature;
use shlight_core::{Sh3, Vec3, Window};
use tiny_skia::Pixmap;

/// Height over width.
pub const ASPECT: f32 = 0.86;

/// The cap's angular radius, degrees.
pub const CAP_DEG: f64 = 50.0;

/// The step function (SH frame, cap about `+z`).
#[must_use]
pub fn step(d: Vec3) -> f32 {
    if f64::from(d.z) > CAP_DEG.to_radians().cos() {
        1.0
    } else {
        0.0
    }
}

/// The order-3 projection of [`step`] (256 × 8 quadrature).
#[must_use]
pub fn projection() -> Sh3 {
    SphereQuadrature::new(256, 8).map_or(Sh3::ZERO, |q| project_quadrature::<16>(&q, step).sh)
}

/// The projection truncated to order `n` (bands `0..=n`; `n ≥ 3` keeps all 16).
#[must_use]
pub fn truncated(p: &Sh3, n: usize) -> Sh3 {
    let w: [f32; 4] = core::array::from_fn(|l| if l <= n { 1.0 } else { 0.0 });
    p.scale_bands(&w)
}

/// The Hanning window used at order `n`: width `n + 1`.
#[must_use]
pub fn window(n: usize) -> Window {
    Window::hanning((n + 1) as f32).unwrap_or(Window::IDENTITY)
}

/// The windowed order-`n` expansion.
#[must_use]
pub fn windowed(p: &Sh3, n: usize) -> Sh3 {
    window(n).apply(&truncated(p, n))
}

/// The slice direction at signed angle `t` (radians) from `+z` in the `xz` plane.
#[must_use]
pub fn slice_dir(t: f64) -> Vec3 {
    Vec3::new(t.sin() as f32, 0.0, t.cos() as f32)
}

/// The most negative value of `g` along the slice (0 if it never goes negative), sampled at
/// 0.25° steps.
#[must_use]
pub fn slice_min(g: &Sh3) -> f32 {
    (0..=1440)
        .map(|i| g.eval(slice_dir((f64::from(i) / 4.0 - 180.0).to_radians())))
        .fold(0.0, f32::min)
}

fn sign_surface(grid: &SphereGrid, g: &Sh3) -> Surface {
    Surface::displaced(
        grid,
        |d| g.eval(d).abs(),
        |d| if g.eval(d) >= 0.0 { POSITIVE } else { NEGATIVE },
    )
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size, a font or a rasterizer failure.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, height) = plot::figure(
        width,
        ASPECT,
        "Fig. 7  Band-limited expansions of a step (a 50° cap) at orders n = 0…3, and Hanning-windowed",
    )?;
    let p = projection();
    let (blue, orange) = (PALETTE[0], PALETTE[1]);
    plot::legend_row(
        &mut pm,
        &s,
        width as f32 / 2.0,
        s.px(84.0),
        &[
            ("step f (cap, θ < 50°)", GREY, false),
            ("truncated to order n", blue, false),
            ("Hanning-windowed, width n + 1", orange, true),
        ],
    )?;
    let grid = SphereGrid::new(64, 128);
    let col_w = s.px(300.0);
    let left = s.px(100.0);
    let (top, ph) = (s.px(150.0), s.px(240.0));
    let xt = [-180.0, -90.0, 0.0, 90.0, 180.0];
    let yt = [0.0, 0.5, 1.0];
    let mut surfaces = Vec::new();
    for n in 0..4usize {
        let (tr, wi) = (truncated(&p, n), windowed(&p, n));
        let ax = Axes {
            x0: left + n as f32 * col_w,
            y0: top,
            w: col_w - s.px(85.0),
            h: ph,
            xr: (-180.0, 180.0),
            yr: (-0.35, 1.45),
        };
        let ylabel = if n == 0 { "f̃" } else { "" };
        ax.frame_ticks(
            &mut pm,
            &s,
            &xt,
            &yt,
            "θ along the slice (°)",
            ylabel,
            &format!(
                "order n = {n} ({} coeff{})",
                (n + 1) * (n + 1),
                if n == 0 { "" } else { "s" }
            ),
        )?;
        let at = |g: &Sh3, deg: f64| f64::from(g.eval(slice_dir(deg.to_radians())));
        ax.curve(
            &mut pm,
            &s,
            720,
            |deg| f64::from(step(slice_dir(deg.to_radians()))),
            GREY,
            false,
        );
        ax.curve(&mut pm, &s, 360, |deg| at(&tr, deg), blue, false);
        ax.curve(&mut pm, &s, 360, |deg| at(&wi, deg), orange, true);
        surfaces.push((
            n,
            sign_surface(&grid, &tr),
            sign_surface(&grid, &wi),
            slice_min(&tr),
            slice_min(&wi),
        ));
    }
    let scale = surfaces
        .iter()
        .map(|(_, a, b, _, _)| a.extent().max(b.extent()))
        .fold(0.0, f32::max);
    let side = s.px(250.0).round() as u32;
    // The lobes reach from about −0.3 to +1.4 along the axis: frame that span, not the origin.
    let framing = view3d::Framing {
        center: view3d::sh_to_world(Vec3::new(0.0, 0.0, 0.4 * scale)),
        radius: 0.62 * scale,
        from: view3d::VIEW_FROM,
    };
    let rows = [
        top + ph + s.px(90.0),
        top + ph + s.px(90.0) + side as f32 + s.px(40.0),
    ];
    for (n, tr, wi, tmin, wmin) in &surfaces {
        for (row, (surface, min)) in [(tr, tmin), (wi, wmin)].into_iter().enumerate() {
            let cx = left + *n as f32 * col_w + (col_w - s.px(85.0)) / 2.0;
            let y0 = rows[row];
            let view = view3d::render(surface, side, side, framing)?;
            view3d::composite(
                &mut pm,
                &view,
                (cx - side as f32 / 2.0).round() as i64,
                y0.round() as i64,
            );
            let txt = format!("min {}", plot::format_tick(f64::from(*min), 0.001));
            text::draw(
                &mut pm,
                &txt,
                cx,
                y0 + side as f32 + s.px(14.0),
                s.small(),
                Anchor::Center,
                INK,
            )?;
        }
    }
    for (row, label) in ["truncated", "windowed"].into_iter().enumerate() {
        text::draw_vertical(
            &mut pm,
            label,
            s.px(50.0),
            rows[row] + side as f32 / 2.0,
            s.label(),
            INK,
        )?;
    }
    let y = height as f32 - s.px(16.0);
    view3d::sign_legend(
        &mut pm,
        &s,
        s.px(60.0),
        y,
        ["f̃ > 0", "f̃ < 0 (ringing)"],
        "spheres: radius |f̃(ω)|, z up, one scale; min = lowest value on the slice",
    )?;
    Ok(pm)
}

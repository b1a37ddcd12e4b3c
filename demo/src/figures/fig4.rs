//! Figure 4: the seed's example spherical function
//! `f(θ, φ) = ¼ (cos³(6φ) + sin⁴θ + 1)` shown two ways: (a) the sphere displaced to radius
//! `|f(ω)|`, shaded, and (b) the unit sphere coloured by `f`, unlit so its colours are exactly
//! the colour bar's; both use the one colour map. Values lie
//! in `[0, ¾]`.

use super::FigureError;
use super::plot::{self, INK};
use super::text::{self, Anchor};
use super::view3d::{self, SphereGrid, Surface};
use shlight_core::Vec3;
use tiny_skia::Pixmap;

/// Height over width.
pub const ASPECT: f32 = 0.5;

/// The camera direction (world): from 40° above the equator, so the six-fold pattern shows.
pub const FROM: Vec3 = Vec3::new(1.0, 1.6, 1.6);

/// The range of [`f`] (the colour bar's range).
pub const RANGE: (f64, f64) = (0.0, 0.75);

/// The function at a unit direction in the SH frame (`θ` from `+z`, `φ = atan2(y, x)`).
#[must_use]
pub fn f(d: Vec3) -> f64 {
    let (x, y, z) = (f64::from(d.x), f64::from(d.y), f64::from(d.z));
    let phi = y.atan2(x);
    let sin2 = (1.0 - z * z).max(0.0);
    0.25 * ((6.0 * phi).cos().powi(3) + sin2 * sin2 + 1.0)
}

fn t(v: f64) -> f64 {
    (v - RANGE.0) / (RANGE.1 - RANGE.0)
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size, a font or a rasterizer failure.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, _) = plot::figure(
        width,
        ASPECT,
        "Fig. 4  A spherical function f(θ, φ) = ¼ (cos³(6φ) + sin⁴θ + 1)",
    )?;
    let grid = SphereGrid::new(120, 240);
    let colour = |d: Vec3| view3d::colour_map_linear(t(f(d)));
    let displaced = Surface::displaced(&grid, |d| f(d).abs() as f32, colour);
    // Unlit, so its colours read exactly against the colour bar.
    let mapped = Surface {
        lit: false,
        ..Surface::displaced(&grid, |_| 1.0, colour)
    };
    let side = s.px(440.0).round() as u32;
    let top = s.px(130.0);
    for (i, (surface, radius, label)) in [
        (
            &displaced,
            displaced.extent(),
            "(a) displaced: radius |f(ω)|",
        ),
        (&mapped, 1.0, "(b) colour-mapped on the unit sphere (unlit)"),
    ]
    .into_iter()
    .enumerate()
    {
        let x0 = s.px(60.0) + i as f32 * s.px(520.0);
        let view = view3d::render(
            surface,
            side,
            side,
            view3d::Framing {
                center: Vec3::ZERO,
                radius,
                from: FROM,
            },
        )?;
        view3d::composite(&mut pm, &view, x0.round() as i64, top.round() as i64);
        text::draw(
            &mut pm,
            label,
            x0 + side as f32 / 2.0,
            top + side as f32 + s.px(36.0),
            s.label(),
            Anchor::Center,
            INK,
        )?;
    }
    plot::colour_bar(
        &mut pm,
        &s,
        (
            s.px(1130.0),
            top + s.px(20.0),
            s.px(30.0),
            side as f32 - s.px(40.0),
        ),
        view3d::colour_map,
        RANGE.0,
        RANGE.1,
        "f",
    )?;
    text::draw(
        &mut pm,
        "z up, seen from (1, −1.6, 1.6) in SH coordinates; colour = f on both",
        width as f32 / 2.0,
        s.px(84.0),
        s.small(),
        Anchor::Center,
        plot::GREY,
    )?;
    Ok(pm)
}

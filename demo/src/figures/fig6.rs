//! Figure 6: the 16 real SH basis functions of order 3 (bands 0–3) as lobes — each direction
//! `ω` displaced to radius `|y_lm(ω)|` — green where `y_lm > 0`, red where it is negative,
//! laid out as the band pyramid (row `l` holds `m = −l..l`), all at one scale. Values from
//! [`shlight_core::eval::eval3`] (no Condon–Shortley phase, flat index `l(l+1) + m`).

use super::FigureError;
use super::plot::{self, INK};
use super::text::{self, Anchor};
use super::view3d::{self, NEGATIVE, POSITIVE, SphereGrid, Surface};
use shlight_core::Vec3;
use shlight_core::eval::eval3;
use tiny_skia::Pixmap;

/// Height over width.
pub const ASPECT: f32 = 0.8;

/// `y_lm(d)` through [`eval3`] (`0` outside `|m| ≤ l ≤ 3`).
#[must_use]
pub fn basis(l: u32, m: i32, d: Vec3) -> f32 {
    if l > 3 || m.unsigned_abs() > l {
        return 0.0;
    }
    let i = (l * (l + 1)) as i32 + m;
    eval3(d).get(i as usize).copied().unwrap_or(0.0)
}

/// The lobe of `y_lm` on `grid`.
#[must_use]
pub fn lobe(grid: &SphereGrid, l: u32, m: i32) -> Surface {
    Surface::displaced(
        grid,
        |d| basis(l, m, d).abs(),
        |d| {
            if basis(l, m, d) >= 0.0 {
                POSITIVE
            } else {
                NEGATIVE
            }
        },
    )
}

/// `(l, m)` with a real minus sign.
#[must_use]
pub fn label(l: u32, m: i32) -> String {
    format!("({l}, {m})").replace('-', "\u{2212}")
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size, a font or a rasterizer failure.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, height) = plot::figure(
        width,
        ASPECT,
        "Fig. 6  The 16 SH basis functions of order 3: lobes of radius |yₗᵐ(ω)|, (l, m) below each",
    )?;
    let grid = SphereGrid::new(64, 128);
    let lobes: Vec<(u32, i32, Surface)> = (0..4u32)
        .flat_map(|l| (-(l as i32)..=l as i32).map(move |m| (l, m)))
        .map(|(l, m)| (l, m, lobe(&grid, l, m)))
        .collect();
    let scale = lobes.iter().map(|(_, _, s)| s.extent()).fold(0.0, f32::max);
    let cell = s.px(176.0);
    let side = cell.round() as u32;
    let row_h = cell + s.px(44.0);
    let top = s.px(110.0);
    for (l, m, surface) in &lobes {
        let col = (*m + 3) as f32;
        let x0 = (width as f32 - 7.0 * cell) / 2.0 + col * cell;
        let y0 = top + *l as f32 * row_h;
        let view = view3d::render(surface, side, side, view3d::Framing::origin(scale))?;
        view3d::composite(&mut pm, &view, x0.round() as i64, y0.round() as i64);
        text::draw(
            &mut pm,
            &label(*l, *m),
            x0 + cell / 2.0,
            y0 + cell + s.px(20.0),
            s.small(),
            Anchor::Center,
            INK,
        )?;
    }
    let y = height as f32 - s.px(22.0);
    view3d::sign_legend(
        &mut pm,
        &s,
        s.px(30.0),
        y,
        ["yₗᵐ > 0", "yₗᵐ < 0"],
        "z up, seen from (1, −1.6, 0.75); one scale for all lobes (max |y| = 1 cell)",
    )?;
    Ok(pm)
}

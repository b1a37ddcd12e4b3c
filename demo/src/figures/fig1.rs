//! Figure 1: Legendre projection and reconstruction of the seed's cubic
//! `f(x) = 1.75x³ + 0.6x² + 0.21x − 0.06` on `[−1, 1]`.
//!
//! Coefficients `c_l = (2l+1)/2 ∫ f P_l dx` for `l = 0..=3` by the 4-point Gauss–Legendre rule
//! of [`shlight_core::quadrature::gauss_legendre`] (exact for degree ≤ 7; `f · P_l` has degree
//! ≤ 6), `P_l` from [`shlight_core::legendre::legendre_p`]. A cubic lies in the span of
//! `P_0..P_3`, so the reconstruction equals `f` up to rounding.

use super::FigureError;
use super::plot::{self, Axes, GREY, PALETTE};
use shlight_core::legendre::legendre_p;
use shlight_core::quadrature::gauss_legendre;
use tiny_skia::Pixmap;

/// Height over width.
pub const ASPECT: f32 = 0.48;

/// The seed's example function.
#[must_use]
pub fn f(x: f64) -> f64 {
    1.75 * x * x * x + 0.6 * x * x + 0.21 * x - 0.06
}

/// `P_l(x)` (`legendre_p(l, 0, x)`; 0 for `l` beyond the reference path).
#[must_use]
pub fn p(l: u32, x: f64) -> f64 {
    legendre_p(l, 0, x).unwrap_or(0.0)
}

/// The Legendre coefficients `c_0..c_3` of [`f`] by 4-point Gauss–Legendre quadrature.
#[must_use]
pub fn coefficients() -> [f64; 4] {
    let mut c = [0.0; 4];
    for (l, cl) in c.iter_mut().enumerate() {
        let mut s = 0.0;
        for k in 0..4 {
            if let Some((x, w)) = gauss_legendre(4, k) {
                s += w * f(x) * p(l as u32, x);
            }
        }
        *cl = (2 * l + 1) as f64 / 2.0 * s;
    }
    c
}

/// The reconstruction `Σ c_l P_l(x)`.
#[must_use]
pub fn reconstruct(c: &[f64; 4], x: f64) -> f64 {
    c.iter()
        .enumerate()
        .map(|(l, cl)| cl * p(l as u32, x))
        .sum()
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size or a font failure.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, height) = plot::figure(
        width,
        ASPECT,
        "Fig. 1  Legendre projection and reconstruction of f(x) = 1.75x³ + 0.6x² + 0.21x − 0.06",
    )?;
    let c = coefficients();
    let (top, bottom) = (s.px(120.0), height as f32 - s.px(95.0));
    let pw = s.px(500.0);
    let yr = (-1.6, 2.6);
    let a = Axes {
        x0: s.px(100.0),
        y0: top,
        w: pw,
        h: bottom - top,
        xr: (-1.0, 1.0),
        yr,
    };
    let b = Axes {
        x0: s.px(725.0),
        ..a
    };
    a.frame(
        &mut pm,
        &s,
        4,
        6,
        "x",
        "value",
        "(a) projection: f and its scaled Legendre polynomials",
    )?;
    b.frame(
        &mut pm,
        &s,
        4,
        6,
        "x",
        "value",
        "(b) reconstruction: Σ cₗ Pₗ(x) = f(x)",
    )?;
    let red = PALETTE[3];
    a.curve(&mut pm, &s, 200, f, red, false);
    let colours = [PALETTE[0], PALETTE[1], PALETTE[2], PALETTE[4]];
    let mut labels = Vec::new();
    for (l, (cl, col)) in c.iter().zip(colours).enumerate() {
        a.curve(&mut pm, &s, 200, |x| cl * p(l as u32, x), col, false);
        let sub = ['₀', '₁', '₂', '₃'][l];
        labels.push((
            format!(
                "c{sub} P{sub}(x),  c{sub} = {}",
                plot::format_tick(*cl, 0.001)
            ),
            col,
        ));
    }
    let mut entries: Vec<plot::Entry<'_>> = vec![("f(x)", red, false)];
    entries.extend(labels.iter().map(|(t, c)| (t.as_str(), *c, false)));
    plot::legend(&mut pm, &s, a.x0 + s.px(12.0), a.y0 + s.px(12.0), &entries)?;
    b.curve(&mut pm, &s, 200, f, red, false);
    b.curve(&mut pm, &s, 200, |x| reconstruct(&c, x), GREY, true);
    let recon = "Σ cₗ Pₗ(x), l = 0..3";
    plot::legend(
        &mut pm,
        &s,
        b.x0 + s.px(12.0),
        b.y0 + s.px(12.0),
        &[("f(x)", red, false), (recon, GREY, true)],
    )?;
    Ok(pm)
}

//! Figure 2: the associated Legendre polynomials `P_l^m(x)` of bands `l = 0..=3`, all
//! `0 ≤ m ≤ l`, one panel per band, from [`shlight_core::legendre::legendre_p`] (no
//! Condon–Shortley phase, as everywhere in shlight: `P_1^1 = +√(1 − x²)`).

use super::FigureError;
use super::plot::{self, Axes, PALETTE};
use shlight_core::legendre::legendre_p;
use tiny_skia::Pixmap;

/// Height over width.
pub const ASPECT: f32 = 0.75;

/// The bands shown.
pub const BANDS: u32 = 4;

/// `P_l^m(x)` as plotted (`legendre_p`; 0 outside `0 ≤ m ≤ l ≤ 8`).
#[must_use]
pub fn curve(l: u32, m: u32, x: f64) -> f64 {
    legendre_p(l, m, x).unwrap_or(0.0)
}

/// The label of `P_l^m` with Unicode sub- and superscripts, e.g. `P₃²(x)`.
#[must_use]
pub fn label(l: u32, m: u32) -> String {
    const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let d = |t: &[char; 10], v: u32| t.get(v as usize).copied().unwrap_or('?');
    format!("P{}{}(x)", d(&SUB, l), d(&SUP, m))
}

/// The vertical range shown for band `l`: the band's extremes over `[−1, 1]` (and 0), padded.
#[must_use]
pub fn range(l: u32) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for m in 0..=l {
        for i in 0..=400 {
            let v = curve(l, m, -1.0 + f64::from(i) / 200.0);
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let pad = 0.08 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size or a font failure.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, height) = plot::figure(
        width,
        ASPECT,
        "Fig. 2  Associated Legendre polynomials Pₗᵐ(x), bands l = 0…3 (no Condon–Shortley phase)",
    )?;
    let (pw, ph) = (s.px(380.0), (height as f32 - s.px(370.0)) / 2.0);
    for l in 0..BANDS {
        let (col, row) = (l % 2, l / 2);
        let x0 = s.px(100.0) + col as f32 * s.px(620.0);
        let y0 = s.px(120.0) + row as f32 * (ph + s.px(150.0));
        let ax = Axes {
            x0,
            y0,
            w: pw,
            h: ph,
            xr: (-1.0, 1.0),
            yr: range(l),
        };
        ax.frame(&mut pm, &s, 4, 6, "x", "", &format!("band l = {l}"))?;
        let labels: Vec<String> = (0..=l).map(|m| label(l, m)).collect();
        for m in 0..=l {
            let c = PALETTE[m as usize % PALETTE.len()];
            ax.curve(&mut pm, &s, 240, |x| curve(l, m, x), c, false);
        }
        let entries: Vec<plot::Entry<'_>> = labels
            .iter()
            .enumerate()
            .map(|(m, t)| (t.as_str(), PALETTE[m % PALETTE.len()], false))
            .collect();
        plot::legend(&mut pm, &s, x0 + pw + s.px(14.0), y0, &entries)?;
    }
    Ok(pm)
}

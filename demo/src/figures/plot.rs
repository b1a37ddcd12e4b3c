//! 2D plotting with tiny-skia: a canvas with a title, axes with ticks and labels, polylines
//! (solid or dashed) clipped to the plot area, a legend box and a colour bar.
//!
//! Sizes scale with the figure width: [`Style::u`] is `width / 1280`, so a figure at
//! `--size 640` is the same drawing at half the scale (fonts never below 9 px).

use super::FigureError;
use super::text::{self, Anchor, Rgb8};
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Mask, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

/// The series colours (sRGB), in order.
pub const PALETTE: [Rgb8; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// Black, for text and axes.
pub const INK: Rgb8 = [20, 20, 20];
/// Grey, for grid lines and reference curves.
pub const GREY: Rgb8 = [150, 150, 150];
/// Light grey, for grid lines.
pub const GRID: Rgb8 = [228, 228, 228];

/// The scale of a figure: every length is a multiple of `u` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Pixels per layout unit: `width / 1280`.
    pub u: f32,
}

impl Style {
    /// The style of a figure `width` pixels wide.
    #[must_use]
    pub fn for_width(width: u32) -> Self {
        Self {
            u: width as f32 / 1280.0,
        }
    }
    /// `n` layout units in pixels.
    #[must_use]
    pub fn px(&self, n: f32) -> f32 {
        n * self.u
    }
    /// Font size of titles.
    #[must_use]
    pub fn title(&self) -> f32 {
        (30.0 * self.u).max(12.0)
    }
    /// Font size of panel titles and axis labels.
    #[must_use]
    pub fn label(&self) -> f32 {
        (23.0 * self.u).max(10.0)
    }
    /// Font size of tick labels and legends.
    #[must_use]
    pub fn small(&self) -> f32 {
        (19.0 * self.u).max(9.0)
    }
}

/// A white canvas of `width × height` with `title` centred at the top (scaled down to fit).
///
/// # Errors
/// [`FigureError::Canvas`] for a zero or huge size, [`FigureError::Font`] if the font fails.
pub fn canvas(width: u32, height: u32, title: &str, style: &Style) -> Result<Pixmap, FigureError> {
    let mut pm = Pixmap::new(width, height).ok_or(FigureError::Canvas { width, height })?;
    pm.fill(Color::WHITE);
    // Shrink a long title to fit 94% of the width.
    let mut size = style.title();
    let w = text::width(title, size)?;
    if w > 0.94 * width as f32 {
        size *= 0.94 * width as f32 / w;
    }
    text::draw(
        &mut pm,
        title,
        width as f32 / 2.0,
        style.px(12.0) + style.title(),
        size,
        Anchor::Center,
        INK,
    )?;
    Ok(pm)
}

/// A figure's canvas `width` pixels wide: the [`Style`] for that width, the height
/// `width · aspect` (rounded), and the [`canvas`] of that size with `title`.
///
/// # Errors
/// As [`canvas`].
pub fn figure(width: u32, aspect: f32, title: &str) -> Result<(Pixmap, Style, u32), FigureError> {
    let s = Style::for_width(width);
    let height = (width as f32 * aspect).round() as u32;
    let pm = canvas(width, height, title, &s)?;
    Ok((pm, s, height))
}

fn paint(c: Rgb8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c[0], c[1], c[2], 255);
    p.anti_alias = true;
    p
}

/// Fills the rectangle `(x, y, w, h)` with `c` (nothing for an empty or non-finite one).
pub fn fill_rect(pm: &mut Pixmap, x: f32, y: f32, w: f32, h: f32, c: Rgb8) {
    if let Some(r) = Rect::from_xywh(x, y, w, h) {
        pm.fill_rect(r, &paint(c), Transform::identity(), None);
    }
}

/// Strokes the polyline through `pts` (pixel coordinates) with width `w`, dashed when `dash`
/// is `Some((on, off))`; clipped to `clip` when given.
pub fn polyline(
    pm: &mut Pixmap,
    pts: &[(f32, f32)],
    c: Rgb8,
    w: f32,
    dash: Option<(f32, f32)>,
    clip: Option<&Mask>,
) {
    let mut pb = PathBuilder::new();
    let mut first = true;
    for &(x, y) in pts {
        if !(x.is_finite() && y.is_finite()) {
            first = true;
            continue;
        }
        if first {
            pb.move_to(x, y);
            first = false;
        } else {
            pb.line_to(x, y);
        }
    }
    let Some(path) = pb.finish() else { return };
    let stroke = Stroke {
        width: w,
        line_cap: if dash.is_some() {
            LineCap::Butt
        } else {
            LineCap::Round
        },
        line_join: LineJoin::Round,
        dash: dash.and_then(|(on, off)| StrokeDash::new(vec![on, off], 0.0)),
        ..Stroke::default()
    };
    pm.stroke_path(&path, &paint(c), &stroke, Transform::identity(), clip);
}

/// Tick positions: multiples of a "nice" step (1, 2, 2.5 or 5 × 10^k) inside `[lo, hi]`,
/// about `target` of them. Empty for a non-finite or empty range.
#[must_use]
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) || target == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|s| s * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// `v` with as many decimals as `step` needs, a real minus sign, and no `−0`.
#[must_use]
pub fn format_tick(v: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step.is_finite() {
        let mut d = 0usize;
        while d < 4
            && ((step * 10f64.powi(d as i32)).round() - step * 10f64.powi(d as i32)).abs() > 1e-6
        {
            d += 1;
        }
        d
    } else {
        2
    };
    let s = format!("{v:.decimals$}");
    let zero = s
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.');
    if zero {
        s.trim_start_matches('-').to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// A plot area: a pixel rectangle and the data ranges it shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axes {
    /// Left edge, pixels.
    pub x0: f32,
    /// Top edge, pixels.
    pub y0: f32,
    /// Width, pixels.
    pub w: f32,
    /// Height, pixels.
    pub h: f32,
    /// Data range on the horizontal axis.
    pub xr: (f64, f64),
    /// Data range on the vertical axis.
    pub yr: (f64, f64),
}

impl Axes {
    /// Pixel position of the data point `(x, y)`.
    #[must_use]
    pub fn map(&self, x: f64, y: f64) -> (f32, f32) {
        let tx = (x - self.xr.0) / (self.xr.1 - self.xr.0);
        let ty = (y - self.yr.0) / (self.yr.1 - self.yr.0);
        (
            self.x0 + (tx as f32) * self.w,
            self.y0 + self.h - (ty as f32) * self.h,
        )
    }

    /// A clip mask of the plot area for a pixmap of `pm`'s size.
    #[must_use]
    pub fn clip(&self, pm: &Pixmap) -> Option<Mask> {
        let mut m = Mask::new(pm.width(), pm.height())?;
        let r = Rect::from_xywh(self.x0, self.y0, self.w, self.h)?;
        let path = PathBuilder::from_rect(r);
        m.fill_path(&path, FillRule::Winding, false, Transform::identity());
        Some(m)
    }

    /// Grid, frame, the zero lines, ticks with labels (about `nx` and `ny` of them), the axis
    /// labels and the panel title above the frame.
    ///
    /// # Errors
    /// [`FigureError::Font`] if the font fails.
    #[allow(clippy::too_many_arguments)] // a plot frame has this many parts
    pub fn frame(
        &self,
        pm: &mut Pixmap,
        s: &Style,
        nx: usize,
        ny: usize,
        xlabel: &str,
        ylabel: &str,
        title: &str,
    ) -> Result<(), FigureError> {
        let xt = nice_ticks(self.xr.0, self.xr.1, nx);
        let yt = nice_ticks(self.yr.0, self.yr.1, ny);
        self.frame_ticks(pm, s, &xt, &yt, xlabel, ylabel, title)
    }

    /// [`Axes::frame`] with the tick positions given.
    ///
    /// # Errors
    /// [`FigureError::Font`] if the font fails.
    #[allow(clippy::too_many_arguments)] // a plot frame has this many parts
    pub fn frame_ticks(
        &self,
        pm: &mut Pixmap,
        s: &Style,
        xt: &[f64],
        yt: &[f64],
        xlabel: &str,
        ylabel: &str,
        title: &str,
    ) -> Result<(), FigureError> {
        let lw = s.px(1.5).max(1.0);
        for &x in xt {
            let (px, _) = self.map(x, 0.0);
            polyline(
                pm,
                &[(px, self.y0), (px, self.y0 + self.h)],
                GRID,
                lw,
                None,
                None,
            );
        }
        for &y in yt {
            let (_, py) = self.map(0.0, y);
            polyline(
                pm,
                &[(self.x0, py), (self.x0 + self.w, py)],
                GRID,
                lw,
                None,
                None,
            );
        }
        // Zero lines, when inside.
        if self.yr.0 < 0.0 && self.yr.1 > 0.0 {
            let (_, py) = self.map(0.0, 0.0);
            polyline(
                pm,
                &[(self.x0, py), (self.x0 + self.w, py)],
                GREY,
                lw,
                None,
                None,
            );
        }
        if self.xr.0 < 0.0 && self.xr.1 > 0.0 {
            let (px, _) = self.map(0.0, 0.0);
            polyline(
                pm,
                &[(px, self.y0), (px, self.y0 + self.h)],
                GREY,
                lw,
                None,
                None,
            );
        }
        let (l, t, r, b) = (self.x0, self.y0, self.x0 + self.w, self.y0 + self.h);
        polyline(
            pm,
            &[(l, t), (r, t), (r, b), (l, b), (l, t)],
            INK,
            lw,
            None,
            None,
        );
        let tick = s.px(7.0);
        let fs = s.small();
        let xstep = xt.get(1).zip(xt.first()).map_or(1.0, |(a, b)| a - b);
        for &x in xt {
            let (px, _) = self.map(x, 0.0);
            polyline(pm, &[(px, b), (px, b + tick)], INK, lw, None, None);
            let label = format_tick(x, xstep);
            text::draw(
                pm,
                &label,
                px,
                b + tick + fs * 1.05,
                fs,
                Anchor::Center,
                INK,
            )?;
        }
        let ystep = yt.get(1).zip(yt.first()).map_or(1.0, |(a, b)| a - b);
        let mut widest = 0.0f32;
        for &y in yt {
            let (_, py) = self.map(0.0, y);
            polyline(pm, &[(l - tick, py), (l, py)], INK, lw, None, None);
            let label = format_tick(y, ystep);
            widest = widest.max(text::width(&label, fs)?);
            text::draw(
                pm,
                &label,
                l - tick - s.px(4.0),
                py + fs * 0.36,
                fs,
                Anchor::Right,
                INK,
            )?;
        }
        let ls = s.label();
        if !xlabel.is_empty() {
            text::draw(
                pm,
                xlabel,
                (l + r) / 2.0,
                b + tick + fs * 1.2 + ls * 1.15,
                ls,
                Anchor::Center,
                INK,
            )?;
        }
        if !ylabel.is_empty() {
            text::draw_vertical(
                pm,
                ylabel,
                l - tick - s.px(10.0) - widest,
                (t + b) / 2.0,
                ls,
                INK,
            )?;
        }
        if !title.is_empty() {
            text::draw(
                pm,
                title,
                (l + r) / 2.0,
                t - s.px(12.0),
                ls,
                Anchor::Center,
                INK,
            )?;
        }
        Ok(())
    }

    /// Strokes `f` sampled at `n + 1` evenly spaced points of the horizontal range, clipped to
    /// the plot area. Non-finite values break the line.
    pub fn curve(
        &self,
        pm: &mut Pixmap,
        s: &Style,
        n: usize,
        f: impl Fn(f64) -> f64,
        c: Rgb8,
        dash: bool,
    ) {
        let n = n.max(1);
        let pts: Vec<(f32, f32)> = (0..=n)
            .map(|i| {
                let x = self.xr.0 + (self.xr.1 - self.xr.0) * i as f64 / n as f64;
                self.map(x, f(x))
            })
            .collect();
        let clip = self.clip(pm);
        let dash = dash.then(|| (s.px(12.0), s.px(8.0)));
        polyline(pm, &pts, c, s.px(3.0).max(1.2), dash, clip.as_ref());
    }
}

/// One legend entry: label, colour, dashed.
pub type Entry<'a> = (&'a str, Rgb8, bool);

/// A legend box with its top-left corner at `(x, y)`: a line sample and the label per entry.
///
/// # Errors
/// [`FigureError::Font`] if the font fails.
pub fn legend(
    pm: &mut Pixmap,
    s: &Style,
    x: f32,
    y: f32,
    entries: &[Entry<'_>],
) -> Result<(), FigureError> {
    let fs = s.small();
    let row = fs * 1.45;
    let sample = s.px(38.0);
    let mut widest = 0.0f32;
    for (label, _, _) in entries {
        widest = widest.max(text::width(label, fs)?);
    }
    let pad = s.px(9.0);
    let w = pad * 3.0 + sample + widest;
    let h = pad * 2.0 + row * entries.len() as f32;
    fill_rect(pm, x, y, w, h, [255, 255, 255]);
    let lw = s.px(1.2).max(1.0);
    polyline(
        pm,
        &[(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)],
        GREY,
        lw,
        None,
        None,
    );
    for (i, (label, c, dash)) in entries.iter().enumerate() {
        let cy = y + pad + row * (i as f32 + 0.5);
        let d = dash.then(|| (s.px(9.0), s.px(6.0)));
        polyline(
            pm,
            &[(x + pad, cy), (x + pad + sample, cy)],
            *c,
            s.px(3.0).max(1.2),
            d,
            None,
        );
        text::draw(
            pm,
            label,
            x + pad * 2.0 + sample,
            cy + fs * 0.36,
            fs,
            Anchor::Left,
            INK,
        )?;
    }
    Ok(())
}

/// A vertical colour bar in `(x, y, w, h)`: `colour(t)` (sRGB) for `t` from 0 at the bottom to
/// 1 at the top, labelled with ticks of the value range `lo..hi` and `label` above it.
///
/// # Errors
/// [`FigureError::Font`] if the font fails.
#[allow(clippy::too_many_arguments)] // position, size, map, range, label
pub fn colour_bar(
    pm: &mut Pixmap,
    s: &Style,
    (x, y, w, h): (f32, f32, f32, f32),
    colour: impl Fn(f64) -> Rgb8,
    lo: f64,
    hi: f64,
    label: &str,
) -> Result<(), FigureError> {
    let rows = h.round().max(1.0) as usize;
    for i in 0..rows {
        let t = 1.0 - (i as f64 + 0.5) / rows as f64;
        fill_rect(pm, x, y + i as f32, w, 1.0, colour(t));
    }
    let lw = s.px(1.2).max(1.0);
    polyline(
        pm,
        &[(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)],
        INK,
        lw,
        None,
        None,
    );
    let ticks = nice_ticks(lo, hi, 5);
    let step = ticks.get(1).zip(ticks.first()).map_or(1.0, |(a, b)| a - b);
    let fs = s.small();
    for v in ticks {
        let ty = y + h - ((v - lo) / (hi - lo)) as f32 * h;
        polyline(
            pm,
            &[(x + w, ty), (x + w + s.px(6.0), ty)],
            INK,
            lw,
            None,
            None,
        );
        text::draw(
            pm,
            &format_tick(v, step),
            x + w + s.px(10.0),
            ty + fs * 0.36,
            fs,
            Anchor::Left,
            INK,
        )?;
    }
    text::draw(
        pm,
        label,
        x + w / 2.0,
        y - s.px(12.0),
        s.label(),
        Anchor::Center,
        INK,
    )?;
    Ok(())
}

/// A one-row legend centred on `cx` with its text baseline at `y`.
///
/// # Errors
/// [`FigureError::Font`] if the font fails.
pub fn legend_row(
    pm: &mut Pixmap,
    s: &Style,
    cx: f32,
    y: f32,
    entries: &[Entry<'_>],
) -> Result<(), FigureError> {
    let fs = s.small();
    let sample = s.px(38.0);
    let gap = s.px(30.0);
    let mut widths = Vec::new();
    for (label, _, _) in entries {
        widths.push(text::width(label, fs)?);
    }
    let total: f32 = widths.iter().map(|w| w + sample + s.px(8.0)).sum::<f32>()
        + gap * entries.len().saturating_sub(1) as f32;
    let mut x = cx - total / 2.0;
    for ((label, c, dash), w) in entries.iter().zip(widths) {
        let d = dash.then(|| (s.px(9.0), s.px(6.0)));
        let ly = y - fs * 0.36;
        polyline(
            pm,
            &[(x, ly), (x + sample, ly)],
            *c,
            s.px(3.0).max(1.2),
            d,
            None,
        );
        text::draw(pm, label, x + sample + s.px(8.0), y, fs, Anchor::Left, INK)?;
        x += sample + s.px(8.0) + w + gap;
    }
    Ok(())
}

/// A filled square swatch of `c` followed by `label`, baseline at `y`, starting at `x`;
/// returns the x just after the label.
///
/// # Errors
/// [`FigureError::Font`] if the font fails.
pub fn swatch(
    pm: &mut Pixmap,
    s: &Style,
    x: f32,
    y: f32,
    c: Rgb8,
    label: &str,
) -> Result<f32, FigureError> {
    let fs = s.small();
    let side = fs * 0.9;
    fill_rect(pm, x, y - side * 0.9, side, side, c);
    text::draw(pm, label, x + side + s.px(8.0), y, fs, Anchor::Left, INK)?;
    Ok(x + side + s.px(8.0) + text::width(label, fs)?)
}

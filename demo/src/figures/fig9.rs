//! Figure 9: an environment map and its irradiance map, as in the seed (after Ramamoorthi and
//! Hanrahan): (a) the source, (b) its order-3 SH reconstruction `Σ L_i y_i(d)`, (c) the
//! irradiance map `E(n)/π` of its order-2 part — lat-long images in the mapping of
//! [`shlight_raster::env`] (+Y up, the centre looks along −Z, three quarters across is +X).
//!
//! **Which map.** The figure needs no downloads: by default the source is built in
//! ([`Source::BuiltIn`]), a [`BUILTIN_WIDTH`] × [`BUILTIN_WIDTH`]/2 lat-long of the Preetham sky
//! of [`shlight_core::sky`] ([`SkyModel::radiance`] at every texel centre, the ground below
//! the horizon) with the sun at [`SUN`] put into the one texel that contains it, as radiance
//! `E_sun / Ω_texel` (so the map carries the sun's irradiance exactly; the 0.27° disc itself is
//! far smaller than a texel). If `$SHLIGHT_DATA_DIR/sky.hdr` (else `../shared/data/sky.hdr`
//! relative to the working directory) exists, [`draw`] uses that file instead and says so in
//! the title ([`Source::File`]). Either way the map is projected at full resolution with
//! exact texel solid angles ([`LatLong::project`]).
//!
//! **Display.** Each panel is shown at its own exposure, chosen so that its mean luminance
//! maps to 0.18 (rounded to half an EV, printed under the panel), then the renderer's
//! [`ToneMap::Aces`] ([`ToneMap::apply`]) and the exact sRGB curve
//! ([`srgb_u8_reference`]). Negative values of the reconstruction (ringing near the sun) show
//! as black.

use super::FigureError;
use super::plot::{self, GREY, INK};
use super::text::{self, Anchor};
use shlight_core::sky::{SkyModel, SkyParams, SunPosition};
use shlight_raster::env::latlong::direction_to_uv;
use shlight_raster::env::{LatLong, irradiance_map, load_latlong, reconstruction_map};
use shlight_raster::render::{ToneMap, srgb_u8_reference};
use std::path::PathBuf;
use tiny_skia::{Pixmap, PremultipliedColorU8};

/// Height over width.
pub const ASPECT: f32 = 0.31;
/// Width of the built-in sky map (height half of it).
pub const BUILTIN_WIDTH: u32 = 512;
/// The built-in sky's sun (elevation, azimuth) in degrees: 25° up, azimuth 120° (from +Z
/// toward +X: east-north-east, right of the map's centre).
pub const SUN: (f32, f32) = (25.0, 120.0);
/// The display value a panel's mean luminance is exposed to.
pub const MID_GREY: f64 = 0.18;

fn fail(what: &str) -> impl Fn(String) -> FigureError + '_ {
    move |m| FigureError::Raster(format!("{what}: {m}"))
}

/// Where the environment comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The built-in Preetham sky (see the module docs).
    BuiltIn,
    /// A lat-long file (`.hdr`, `.exr`, PNG).
    File(PathBuf),
}

/// The data file [`draw`] uses when it exists: `$SHLIGHT_DATA_DIR/sky.hdr` if the variable is
/// set and non-empty, else `../shared/data/sky.hdr`.
#[must_use]
pub fn data_file() -> PathBuf {
    match std::env::var_os("SHLIGHT_DATA_DIR") {
        Some(d) if !d.is_empty() => PathBuf::from(d).join("sky.hdr"),
        _ => PathBuf::from("../shared/data/sky.hdr"),
    }
}

/// The source [`draw`] uses: [`Source::File`] of [`data_file`] when it is a file, else
/// [`Source::BuiltIn`].
#[must_use]
pub fn default_source() -> Source {
    let f = data_file();
    if f.is_file() {
        Source::File(f)
    } else {
        Source::BuiltIn
    }
}

/// The built-in sky map, `width × width/2` (see the module docs).
///
/// # Errors
/// [`FigureError::Raster`] for a size the map rejects or a sky-model failure (never for
/// [`BUILTIN_WIDTH`]).
pub fn builtin_sky(width: u32) -> Result<LatLong, FigureError> {
    let f = fail("built-in sky");
    let model = SkyModel::new(SkyParams::default()).map_err(|e| f(e.to_string()))?;
    let sun = SunPosition::new(SUN.0, SUN.1).map_err(|e| f(e.to_string()))?;
    let horizontal = model
        .project::<9>(sun.elevation_deg())
        .map_err(|e| f(e.to_string()))?
        .horizontal_irradiance;
    let mut env = LatLong::from_fn(width, width / 2, |d| {
        model.radiance(sun, d, horizontal).unwrap_or([0.0; 3])
    })
    .map_err(|e| f(e.to_string()))?;
    let e_sun = model
        .sun_irradiance(sun.elevation_deg())
        .map_err(|e| f(e.to_string()))?;
    if let Some((u, v)) = direction_to_uv(sun.direction()) {
        let (w, h) = (env.width(), env.height());
        let x = ((u * f64::from(w)) as u32).min(w.saturating_sub(1));
        let y = ((v * f64::from(h)) as u32).min(h.saturating_sub(1));
        let omega = env.texel_solid_angle(y);
        if omega > 0.0
            && let Some(t) = env.image_mut().get_mut(x, y)
        {
            for (c, e) in t.iter_mut().zip(e_sun) {
                *c += (f64::from(e) / omega) as f32;
            }
        }
    }
    Ok(env)
}

fn luminance(c: [f32; 3]) -> f64 {
    0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2])
}

/// The exposure (EV, a multiple of ½) that maps the solid-angle-weighted mean luminance of
/// `map` (negative values as 0) to [`MID_GREY`]; 0 for a black or non-finite map.
#[must_use]
pub fn auto_exposure(map: &LatLong) -> f32 {
    let (mut sum, mut weight) = (0.0f64, 0.0f64);
    for y in 0..map.height() {
        let w = map.texel_solid_angle(y);
        if let Some(row) = map.image().row(y) {
            for t in row {
                let l = luminance(*t);
                if l.is_finite() && l > 0.0 {
                    sum += w * l;
                }
                weight += w;
            }
        }
    }
    let mean = sum / weight;
    if !(mean.is_finite() && mean > 0.0) {
        return 0.0;
    }
    ((MID_GREY / mean).log2() * 2.0).round() as f32 / 2.0
}

/// `map` as an opaque pixmap of the same size: `× 2^ev`, ACES, exact sRGB.
fn display(map: &LatLong, ev: f32) -> Result<Pixmap, FigureError> {
    let (w, h) = (map.width(), map.height());
    let mut pm = Pixmap::new(w, h).ok_or(FigureError::Canvas {
        width: w,
        height: h,
    })?;
    let k = ev.exp2();
    for (p, t) in pm.pixels_mut().iter_mut().zip(map.image().texels()) {
        let c = t.map(|v| srgb_u8_reference(ToneMap::Aces.apply(v * k)));
        if let Some(q) = PremultipliedColorU8::from_rgba(c[0], c[1], c[2], 255) {
            *p = q;
        }
    }
    Ok(pm)
}

/// Draws the figure `width` pixels wide from [`default_source`].
///
/// # Errors
/// [`FigureError`] for a bad size, a font failure, or a data file that cannot be loaded.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    draw_from(width, &default_source())
}

/// Draws the figure `width` pixels wide from `source`.
///
/// # Errors
/// [`FigureError`] for a bad size, a font failure, or a file that cannot be loaded.
pub fn draw_from(width: u32, source: &Source) -> Result<Pixmap, FigureError> {
    let (env, what) = match source {
        Source::BuiltIn => (
            builtin_sky(BUILTIN_WIDTH)?,
            format!(
                "built-in Preetham sky (T = 3), sun {}° up at azimuth {}°, {}×{}",
                SUN.0,
                SUN.1,
                BUILTIN_WIDTH,
                BUILTIN_WIDTH / 2
            ),
        ),
        Source::File(p) => {
            let env = load_latlong(p).map_err(|e| fail("environment map")(e.to_string()))?;
            let what = format!("{}, {}×{}", p.display(), env.width(), env.height());
            (env, what)
        }
    };
    let title = match source {
        Source::BuiltIn => "Fig. 9  An environment map and its irradiance map".to_string(),
        Source::File(p) => format!(
            "Fig. 9  An environment map and its irradiance map (from {})",
            p.file_name().map_or_else(
                || p.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            )
        ),
    };
    let (mut pm, s, _) = plot::figure(width, ASPECT, &title)?;
    let p = env.project::<16>();
    let gap = s.px(20.0);
    let pw = (((width as f32 - s.px(40.0) - 2.0 * gap) / 3.0) as u32) & !1;
    let pw = pw.max(8);
    let ph = pw / 2;
    let f = fail("maps");
    let (src, _) = env.downsample(pw, ph).map_err(|e| f(e.to_string()))?;
    let recon = reconstruction_map(&p.sh, pw, ph).map_err(|e| f(e.to_string()))?;
    let irr = irradiance_map(&p.sh, pw, ph).map_err(|e| f(e.to_string()))?;
    let panels = [
        (&src, "(a) source".to_string()),
        (&recon, "(b) order-3 SH reconstruction".to_string()),
        (&irr, "(c) irradiance E(n)/π, order 2".to_string()),
    ];
    let x0 = (width as f32 - 3.0 * pw as f32 - 2.0 * gap) / 2.0;
    let top = s.px(80.0);
    for (i, (map, label)) in panels.iter().enumerate() {
        let ev = auto_exposure(map);
        let img = display(map, ev)?;
        let x = x0 + i as f32 * (pw as f32 + gap);
        super::fig11::paste(&mut pm, &img, x, top);
        let cx = x + pw as f32 / 2.0;
        text::draw(
            &mut pm,
            label,
            cx,
            top + ph as f32 + s.px(30.0),
            s.label(),
            Anchor::Center,
            INK,
        )?;
        let ev_text = format!(
            "exposure {} EV, ACES",
            plot::format_tick(f64::from(ev), 0.5)
        );
        text::draw(
            &mut pm,
            &ev_text,
            cx,
            top + ph as f32 + s.px(56.0),
            s.small(),
            Anchor::Center,
            GREY,
        )?;
    }
    let clamped = p.report.clamped();
    let note = format!(
        "{what}; lat-long, +Y up, centre −Z, ¾ across +X; projected with exact texel solid \
         angles{}",
        if clamped > 0 {
            format!(", {clamped} negative/NaN/∞ texels clamped to 0")
        } else {
            String::new()
        }
    );
    text::caption(
        &mut pm,
        &note,
        width as f32 / 2.0,
        top + ph as f32 + s.px(92.0),
        s.small(),
        width as f32,
        GREY,
    )?;
    Ok(pm)
}

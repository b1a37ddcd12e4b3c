//! Figure 13: a day/night strip — the embedded bunny under the sky of [`shlight_core::sky`]
//! at [`TIMES`] (local apparent solar time) on [`DAY`] (the March equinox) at [`LATITUDE`]°N,
//! from twilight before dawn to night, as the seed's demo renderer shows (§6.2.4).
//!
//! One DS transfer (order 3, [`super::fig11::SAMPLES`] rays per vertex) is computed once; per
//! panel only the light changes: [`SunPosition::from_solar_time`], then
//! [`SkyModel::light`](shlight_core::sky::SkyModel::light) (projected at the sun's elevation, windowed to be non-negative, turned
//! to its azimuth by the SH rotation). Every panel has the same exposure ([`EXPOSURE`] EV,
//! ACES), so the night is as dark as the model makes it (moonlight and a faint blue
//! ambient); the background is the light itself seen through each pixel.

use super::FigureError;
use super::fig11;
use super::plot::{self, GREY, INK};
use super::text::{self, Anchor};
use shlight_core::sky::{SolarTime, SunPosition};
use shlight_raster::Mesh;
use shlight_raster::render::{Background, Scene, SceneTransfer};
use shlight_raster::transfer::TransferOptions;
use tiny_skia::Pixmap;

/// Height over width.
pub const ASPECT: f32 = 0.30;
/// The times of the panels, local apparent solar time.
pub const TIMES: [&str; 6] = ["05:40", "06:30", "09:00", "12:00", "17:30", "22:00"];
/// Day of the year (20 March).
pub const DAY: u16 = 79;
/// Latitude, degrees north.
pub const LATITUDE: f32 = 45.0;
/// The exposure of every panel, EV.
pub const EXPOSURE: f32 = -1.0;

fn fail(what: &str) -> impl Fn(String) -> FigureError + '_ {
    move |m| FigureError::Raster(format!("{what}: {m}"))
}

/// The sun at `time` (`HH:MM`) on [`DAY`] at [`LATITUDE`].
///
/// # Errors
/// [`FigureError::Raster`] for a bad time (never for [`TIMES`]).
pub fn sun_at(time: &str) -> Result<SunPosition, FigureError> {
    let f = fail("sun");
    let t = SolarTime::parse(time).map_err(|e| f(e.to_string()))?;
    SunPosition::from_solar_time(t, DAY, LATITUDE).map_err(|e| f(e.to_string()))
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size, a font failure, or a failed precompute, sky or render.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, _) = plot::figure(
        width,
        ASPECT,
        "Fig. 13  A day/night strip: one transfer, the sky light per time of day",
    )?;
    let bunny = Mesh::bunny();
    let ds = fig11::transfer(&bunny, TransferOptions::shadowed())?;
    let n = TIMES.len() as f32;
    let gap = s.px(10.0);
    let side = ((width as f32 - s.px(40.0) - (n - 1.0) * gap) / n)
        .floor()
        .max(8.0) as u32;
    let x0 = (width as f32 - n * side as f32 - (n - 1.0) * gap) / 2.0;
    let top = s.px(70.0);
    for (i, time) in TIMES.iter().enumerate() {
        let sun = sun_at(time)?;
        let light = fig11::sky_light(sun, true)?;
        let scene = Scene {
            mesh: &bunny,
            transfer: SceneTransfer::Order3(&ds),
            light: &light,
            albedo: [fig11::ALBEDO; 3],
        };
        let panel = fig11::render(&scene, side, EXPOSURE, Background::Environment)?;
        let x = x0 + i as f32 * (side as f32 + gap);
        fig11::paste(&mut pm, &panel, x, top);
        let cx = x + side as f32 / 2.0;
        text::draw(
            &mut pm,
            time,
            cx,
            top + side as f32 + s.px(30.0),
            s.label(),
            Anchor::Center,
            INK,
        )?;
        let elev = format!(
            "sun {}°",
            plot::format_tick(f64::from(sun.elevation_deg()), 1.0)
        );
        text::draw(
            &mut pm,
            &elev,
            cx,
            top + side as f32 + s.px(56.0),
            s.small(),
            Anchor::Center,
            GREY,
        )?;
    }
    let note = format!(
        "20 March, {LATITUDE}°N, local solar time; Preetham sky (T = 3) + sun, moon and night \
         ambient, windowed; DS transfer ({} rays per vertex) computed once; ACES, {} EV",
        fig11::SAMPLES,
        plot::format_tick(f64::from(EXPOSURE), 0.1)
    );
    text::caption(
        &mut pm,
        &note,
        width as f32 / 2.0,
        top + side as f32 + s.px(88.0),
        s.small(),
        width as f32,
        GREY,
    )?;
    Ok(pm)
}

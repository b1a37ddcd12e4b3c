//! Figures 11–12: the embedded Stanford bunny under one light with the three diffuse
//! transfers of the seed side by side — (a) unshadowed (DU), (b) shadowed (DS), (c)
//! interreflected (IR, [`BOUNCES`] bounces) — plus (d) what the bounces add, `IR − DS`,
//! brightened ×[`GAIN`] so the faint interreflected light shows (the seed's Fig. 12 point:
//! light under the ears and between the legs that 11(d) lacks).
//!
//! The transfers are order 3, computed here (not read from the cache, so the figure does not
//! write files behind the user's back) with [`SAMPLES`] rays per vertex and the default
//! seed: about 0.25 s for all three in a release build (the whole figure 0.6 s at 1280 px;
//! measured on a loaded 2-core machine). The precompute gives the same bits for any thread
//! count, so the figure is deterministic. The light is the **unwindowed** order-3 projection of
//! the Preetham sky of [`shlight_core::sky`] with the sun at [`SUN`] (elevation, azimuth):
//! sharper shadows than the windowed sky; its small negative lobes are clamped to 0 by the
//! tone map (the test that `IR − DS` is the bounced light uses the windowed sky, under which
//! bounces can only add light). The albedo is [`ALBEDO`] everywhere (baked into the IR transfer), the renderer's per-vertex shading,
//! and the ACES tone map at exposure [`EXPOSURE`] EV, 2× supersampling, on a grey background.

use super::FigureError;
use super::plot::{self, GREY, INK};
use super::text::{self, Anchor};
use super::view3d;
use shlight_core::ShRgb;
use shlight_core::sky::{SkyModel, SkyParams, SunPosition, rotate_to_azimuth};
use shlight_raster::Mesh;
use shlight_raster::bvh::Bvh;
use shlight_raster::render::{Background, RenderOptions, Renderer, Scene, SceneTransfer, ToneMap};
use shlight_raster::transfer::{Control, Transfer, TransferOptions, precompute};
use tiny_skia::{Pixmap, PixmapPaint, PremultipliedColorU8, Transform};

/// Height over width.
pub const ASPECT: f32 = 0.40;
/// Rays per vertex of every transfer here (16², a modest count for speed).
pub const SAMPLES: u32 = 256;
/// Interreflection bounces of the IR transfer.
pub const BOUNCES: u32 = 3;
/// The surface albedo (linear, grey).
pub const ALBEDO: f32 = 0.8;
/// The sun (elevation, azimuth) in degrees: 35° up, 70° to the left of the camera (which
/// looks from `+Z`; azimuth from `+Z` toward `+X`).
pub const SUN: (f32, f32) = (35.0, -70.0);
/// The exposure of the panels, EV.
pub const EXPOSURE: f32 = -1.5;
/// The grey background radiance of panels (a)–(c) (before exposure).
pub const BACKGROUND: f32 = 0.5;
/// The gain of panel (d), `IR − DS`.
pub const GAIN: f32 = 4.0;

fn fail(what: &str) -> impl Fn(String) -> FigureError + '_ {
    move |m| FigureError::Raster(format!("{what}: {m}"))
}

/// The order-3 transfer of `mesh` of `options` (with [`SAMPLES`]) computed on the current
/// rayon pool.
///
/// # Errors
/// [`FigureError::Raster`] with the precompute's message.
pub fn transfer(mesh: &Mesh, options: TransferOptions) -> Result<Transfer<16>, FigureError> {
    let bvh = Bvh::new(mesh);
    let options = TransferOptions {
        samples: SAMPLES,
        ..options
    };
    precompute::<16, _>(mesh, &bvh, &options, Control::default())
        .map(|(t, _)| t)
        .map_err(|e| fail("transfer precompute")(e.to_string()))
}

/// The bunny with [`ALBEDO`] baked in per vertex (for the IR transfer, whose bounces need it).
///
/// # Errors
/// [`FigureError::Raster`] (never for the embedded mesh).
pub fn bunny_with_albedo() -> Result<Mesh, FigureError> {
    let mesh = Mesh::bunny();
    let n = mesh.vertex_count();
    mesh.with_albedo(vec![[ALBEDO; 3]; n])
        .map_err(|e| fail("albedo")(e.to_string()))
}

/// The sky light for the sun at `sun` (order 3, world space), windowed to be non-negative
/// ([`SkyModel::light`]) or, with `windowed = false`, the plain projection (sharper shadows,
/// small negative lobes that the tone map clamps).
///
/// # Errors
/// [`FigureError::Raster`] with the sky model's message.
pub fn sky_light(sun: SunPosition, windowed: bool) -> Result<ShRgb<16>, FigureError> {
    let f = fail("sky");
    let model = SkyModel::new(SkyParams::default()).map_err(|e| f(e.to_string()))?;
    if windowed {
        return model.light::<16>(sun).map_err(|e| f(e.to_string()));
    }
    let p = model
        .project::<16>(sun.elevation_deg())
        .map_err(|e| f(e.to_string()))?;
    Ok(rotate_to_azimuth(&p.unwindowed, sun.azimuth_deg()))
}

/// Renders `scene` `side × side` framed on its mesh (per-vertex PRT, ACES, 2× SSAA) over
/// `background` at `exposure` EV.
///
/// # Errors
/// [`FigureError::Raster`] with the renderer's message.
pub fn render(
    scene: &Scene<'_>,
    side: u32,
    exposure: f32,
    background: Background,
) -> Result<Pixmap, FigureError> {
    let f = fail("render");
    let mut options =
        RenderOptions::framing(scene.mesh, side, side).map_err(|e| f(e.to_string()))?;
    options.ssaa = 2;
    options.exposure = exposure;
    options.tonemap = ToneMap::Aces;
    options.background = background;
    let mut r = Renderer::new(options).map_err(|e| f(e.to_string()))?;
    r.render(scene).cloned().map_err(|e| f(e.to_string()))
}

/// Draws `panel` onto `pm` with its top-left corner at `(x, y)`.
pub fn paste(pm: &mut Pixmap, panel: &Pixmap, x: f32, y: f32) {
    pm.draw_pixmap(
        x.round() as i32,
        y.round() as i32,
        panel.as_ref(),
        &PixmapPaint::default(),
        Transform::identity(),
        None,
    );
}

/// Draws the figure `width` pixels wide.
///
/// # Errors
/// [`FigureError`] for a bad size, a font failure, or a failed precompute or render.
pub fn draw(width: u32) -> Result<Pixmap, FigureError> {
    let (mut pm, s, _) = plot::figure(
        width,
        ASPECT,
        "Figs. 11–12  Diffuse transfer: unshadowed, shadowed, interreflected",
    )?;
    let bunny = Mesh::bunny();
    let coloured = bunny_with_albedo()?;
    let du = transfer(&bunny, TransferOptions::unshadowed())?;
    let ds = transfer(&bunny, TransferOptions::shadowed())?;
    let ir = transfer(&coloured, TransferOptions::interreflected(BOUNCES))?;
    let sun = SunPosition::new(SUN.0, SUN.1).map_err(|e| fail("sun")(e.to_string()))?;
    let light = sky_light(sun, false)?;
    let side = s.px(290.0).round().max(8.0) as u32;
    let scenes = [
        Scene {
            mesh: &bunny,
            transfer: SceneTransfer::Order3(&du),
            light: &light,
            albedo: [ALBEDO; 3],
        },
        Scene {
            mesh: &bunny,
            transfer: SceneTransfer::Order3(&ds),
            light: &light,
            albedo: [ALBEDO; 3],
        },
        Scene {
            mesh: &coloured,
            transfer: SceneTransfer::Order3(&ir),
            light: &light,
            albedo: [1.0; 3],
        },
    ];
    let labels = [
        "(a) DU: unshadowed",
        "(b) DS: shadowed",
        "(c) IR: 3 bounces",
        "(d) (IR − DS) × 4: bounced",
    ];
    let gap = s.px(20.0);
    let x0 = (width as f32 - 4.0 * side as f32 - 3.0 * gap) / 2.0;
    let top = s.px(96.0);
    let mut panels = Vec::with_capacity(4);
    for scene in &scenes {
        panels.push(render(
            scene,
            side,
            EXPOSURE,
            Background::Color([BACKGROUND; 3]),
        )?);
    }
    let [_, ds_scene, ir_scene] = &scenes;
    panels.push(difference_panel(ds_scene, ir_scene, side)?);
    for (i, (panel, label)) in panels.iter().zip(labels).enumerate() {
        let x = x0 + i as f32 * (side as f32 + gap);
        paste(&mut pm, panel, x, top);
        text::draw(
            &mut pm,
            label,
            x + side as f32 / 2.0,
            top + side as f32 + s.px(30.0),
            s.small(),
            Anchor::Center,
            INK,
        )?;
    }
    let note = format!(
        "Stanford bunny ({} vertices), order-3 SH transfer, {SAMPLES} rays per vertex, albedo \
         {ALBEDO}; one light: the unwindowed Preetham sky (T = 3), sun {}° up, {}° left; per-vertex PRT, \
         ACES, {} EV",
        bunny.vertex_count(),
        SUN.0,
        -SUN.1,
        plot::format_tick(f64::from(EXPOSURE), 0.1)
    );
    text::caption(
        &mut pm,
        &note,
        width as f32 / 2.0,
        top + side as f32 + s.px(66.0),
        s.small(),
        width as f32,
        GREY,
    )?;
    Ok(pm)
}

/// The box-filtered linear radiance of `scene` (black background, 2× SSAA), row-major.
fn linear(scene: &Scene<'_>, side: u32) -> Result<Vec<[f32; 3]>, FigureError> {
    let f = fail("render");
    let mut options =
        RenderOptions::framing(scene.mesh, side, side).map_err(|e| f(e.to_string()))?;
    options.ssaa = 2;
    options.background = Background::Color([0.0; 3]);
    let mut r = Renderer::new(options).map_err(|e| f(e.to_string()))?;
    r.relight(scene).map_err(|e| f(e.to_string()))?;
    r.rasterize(scene).map_err(|e| f(e.to_string()))?;
    let mut out = Vec::new();
    r.resolve_linear(scene, &mut out)
        .map_err(|e| f(e.to_string()))?;
    Ok(out)
}

/// Panel (d): `GAIN · (IR − DS)` per pixel, in linear light (clamped at 0: where the
/// interreflection darkens, i.e. the IR albedo's extra bounce loss, shows black), at the
/// figure's exposure through the same ACES tone map and the exact sRGB curve, on black.
/// The two renders share the camera and the geometry (the meshes differ only in albedo), so
/// their samples align.
fn difference_panel(ds: &Scene<'_>, ir: &Scene<'_>, side: u32) -> Result<Pixmap, FigureError> {
    let a = linear(ds, side)?;
    let b = linear(ir, side)?;
    let mut pm = Pixmap::new(side, side).ok_or(FigureError::Canvas {
        width: side,
        height: side,
    })?;
    let k = GAIN * EXPOSURE.exp2();
    for ((p, da), db) in pm.pixels_mut().iter_mut().zip(&a).zip(&b) {
        let c = [0, 1, 2].map(|i| {
            let v = ToneMap::Aces.apply(k * (db[i] - da[i]).max(0.0));
            (view3d::linear_to_srgb(f64::from(v)) * 255.0).round() as u8
        });
        if let Some(q) = PremultipliedColorU8::from_rgba(c[0], c[1], c[2], 255) {
            *p = q;
        }
    }
    Ok(pm)
}

//! `shlight animate`: a day/night cycle of the PRT-lit mesh, as PNG frames and one animated
//! PNG (APNG).
//!
//! The transfer is obtained once (through the cache, [`crate::setup::transfer`]); the sky is
//! projected once per elevation into a [`SkyTable`] of [`TABLE_ELEVATIONS`] entries (1°
//! steps; about 1.3 s at order 3), and every frame's light is the table interpolated at the
//! sun's elevation and turned to its azimuth by SH rotation ([`SkyCycle::light`], under a
//! microsecond) — no projection per frame. Night frames get the sky model's moon (a full moon
//! opposite the sun) and faint bluish ambient light ([`shlight_core::sky`]).
//!
//! The sun follows local apparent solar time from `--start` to `--end` on day `--day` at
//! latitude `--lat` ([`frame_hours`], [`SunPosition::from_solar_time`]). The camera does not
//! move, so the mesh is rasterized once and each frame is a relight and a resolve.
//!
//! Output in `--out DIR`: `frame_0000.png`, `frame_0001.png`, … and [`APNG_NAME`], each
//! written atomically ([`crate::fsutil::write_atomic`]). Frames left over from an earlier run
//! with more frames are not removed.

use crate::CliError;
use crate::args::{self, Command, Topic, View};
use crate::cache::{AnyTransfer, Origin};
use crate::render_cmd::render_error;
use crate::setup::{self, Common, Order};
use shlight_core::ShRgb;
use shlight_core::sky::{
    MAX_TURBIDITY, MIN_TURBIDITY, SkyError, SkyModel, SkyParams, SkyTable, SolarTime, SunPosition,
};
use shlight_raster::render::{Scene, SceneTransfer, Shading};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Elevations in the sky table: every degree from −90° to 90°. The sky module documents the
/// interpolation error for this size: within 2% of the mean irradiance
/// (`shlight_core::sky::SkyTable`).
pub const TABLE_ELEVATIONS: usize = 181;
/// `--frames` default.
pub const DEFAULT_FRAMES: u32 = 48;
/// The most `--frames` accepted (the frame names have four digits).
pub const MAX_FRAMES: u32 = 10_000;
/// `--fps` default: frames per second of the APNG.
pub const DEFAULT_FPS: u16 = 12;
/// `--out` default.
pub const DEFAULT_OUT: &str = "out/animate";
/// `--size` default (smaller than `render`'s: there are many frames).
pub const DEFAULT_SIZE: (u32, u32) = (400, 300);
/// The animated PNG's file name in `--out`.
pub const APNG_NAME: &str = "animation.png";

/// `shlight animate`.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimateArgs {
    /// Mesh and transfer (`--light` is not accepted: the light is the sky).
    pub common: Common,
    /// Camera and image (default size [`DEFAULT_SIZE`]).
    pub view: View,
    /// `--out DIR` (default [`DEFAULT_OUT`]).
    pub out: PathBuf,
    /// `--frames N`, `1..=MAX_FRAMES` (default [`DEFAULT_FRAMES`]).
    pub frames: u32,
    /// `--fps N`, `1..=100` (default [`DEFAULT_FPS`]).
    pub fps: u16,
    /// `--day N`, day of the year `1..=366` (default 172, 21 June).
    pub day: u16,
    /// `--lat DEG`, `[−90, 90]`, north positive (default 45).
    pub latitude: f32,
    /// `--start HH:MM` (default 00:00).
    pub start: SolarTime,
    /// `--end HH:MM` (default 00:00: with `--start` equal, one whole day).
    pub end: SolarTime,
    /// `--turbidity T`, `[1.7, 20]` (default 3).
    pub turbidity: f32,
}

const ANIMATE_FLAGS: &[&str] = &[
    "mesh",
    "transfer",
    "order",
    "samples",
    "bounces",
    "albedo",
    "threads",
    "frames",
    "fps",
    "day",
    "lat",
    "start",
    "end",
    "turbidity",
];

fn time(flag: &str, v: &str) -> Result<SolarTime, CliError> {
    SolarTime::parse(v).map_err(|e| CliError::usage(format!("--{flag}: `{v}`: {e}")))
}

fn ranged(flag: &str, v: &str, lo: f32, hi: f32) -> Result<f32, CliError> {
    let x = args::number(flag, v)?;
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(args::bad(flag, v, &format!("a number in [{lo}, {hi}]")))
    }
}

/// Parses the arguments after `animate`.
///
/// ```
/// use shlight_demo::args::{parse, Command};
/// let a: Vec<String> = ["animate", "--frames", "4", "--start", "06:00", "--end", "18:00"]
///     .map(String::from).to_vec();
/// let Ok(Command::Animate(x)) = parse(&a) else { panic!() };
/// assert_eq!((x.frames, x.start.hours(), x.end.hours()), (4, 6.0, 18.0));
/// ```
///
/// # Errors
/// [`CliError::Usage`] naming the flag and the bad value (also for `--light`, which
/// `animate` does not take).
pub fn parse(rest: &[String]) -> Result<Command, CliError> {
    let Some(pairs) = args::flags("animate", rest, &[ANIMATE_FLAGS, args::VIEW_FLAGS])? else {
        return Ok(Command::Help(Topic::Animate));
    };
    let midnight = SolarTime::new(0, 0).map_err(CliError::failure)?;
    let mut a = AnimateArgs {
        common: args::common_defaults()?,
        view: View {
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
            ..View::default()
        },
        out: PathBuf::from(DEFAULT_OUT),
        frames: DEFAULT_FRAMES,
        fps: DEFAULT_FPS,
        day: crate::sky_spec::DEFAULT_DAY,
        latitude: crate::sky_spec::DEFAULT_LATITUDE_DEG,
        start: midnight,
        end: midnight,
        turbidity: crate::sky_spec::DEFAULT_TURBIDITY,
    };
    for (flag, v) in &pairs {
        if args::apply_common(&mut a.common, flag, v)? {
            continue;
        }
        match flag.as_str() {
            "frames" => a.frames = args::integer(flag, v, 1, u64::from(MAX_FRAMES))? as u32,
            "fps" => a.fps = args::integer(flag, v, 1, 100)? as u16,
            "day" => a.day = args::integer(flag, v, 1, 366)? as u16,
            "lat" => a.latitude = ranged(flag, v, -90.0, 90.0)?,
            "start" => a.start = time(flag, v)?,
            "end" => a.end = time(flag, v)?,
            "turbidity" => a.turbidity = ranged(flag, v, MIN_TURBIDITY, MAX_TURBIDITY)?,
            _ => args::apply_view(&mut a.view, &mut a.out, flag, v)?,
        }
    }
    Ok(Command::Animate(a))
}

/// The solar time (fractional hours in `[0, 24)`) of each of `frames` frames from `start` to
/// `end`, going forward through midnight if `end` is earlier than `start`. Both ends are
/// included (`frames = 1`: `start` only); when `start == end` the frames cover one whole day,
/// `24 h / frames` apart, so the animation loops without a repeated frame.
///
/// ```
/// use shlight_core::sky::SolarTime;
/// use shlight_demo::animate_cmd::frame_hours;
/// let t = |s| SolarTime::parse(s).unwrap();
/// assert_eq!(frame_hours(t("06:00"), t("18:00"), 3), vec![6.0, 12.0, 18.0]);
/// assert_eq!(frame_hours(t("22:00"), t("02:00"), 3), vec![22.0, 0.0, 2.0]);
/// assert_eq!(frame_hours(t("00:00"), t("00:00"), 4), vec![0.0, 6.0, 12.0, 18.0]);
/// ```
#[must_use]
pub fn frame_hours(start: SolarTime, end: SolarTime, frames: u32) -> Vec<f32> {
    let s = f64::from(start.hours());
    let span = (f64::from(end.hours()) - s).rem_euclid(24.0);
    let (span, steps) = if span == 0.0 {
        (24.0, f64::from(frames.max(1)))
    } else {
        (span, f64::from(frames.saturating_sub(1).max(1)))
    };
    (0..frames)
        .map(|i| {
            let h = (s + span * f64::from(i) / steps).rem_euclid(24.0) as f32;
            if h >= 24.0 { 0.0 } else { h }
        })
        .collect()
}

/// The sky table at the order of the transfer: per-frame light without projection.
#[derive(Clone, Debug, PartialEq)]
pub enum SkyCycle {
    /// Order 2: projected, windowed and interpolated at 9 coefficients.
    Two(Box<SkyTable<TABLE_ELEVATIONS, 9>>),
    /// Order 3: 16 coefficients.
    Three(Box<SkyTable<TABLE_ELEVATIONS, 16>>),
}

impl SkyCycle {
    /// Projects `model` at the [`TABLE_ELEVATIONS`] elevations at `order` (the window is
    /// chosen at that order, so the order-2 light is non-negative at order 2).
    ///
    /// # Errors
    /// As [`SkyTable::new`] (not expected for a valid model).
    pub fn new(model: &SkyModel, order: Order) -> Result<Self, SkyError> {
        Ok(match order {
            Order::Two => Self::Two(Box::new(SkyTable::new(model)?)),
            Order::Three => Self::Three(Box::new(SkyTable::new(model)?)),
        })
    }

    /// The light for `sun` ([`SkyTable::light`]: interpolated in elevation, rotated to the
    /// azimuth), order 3 (band 3 zero for order 2). Within the table tolerance of a direct
    /// [`SkyModel::light`] (see [`TABLE_ELEVATIONS`]); non-negative everywhere.
    #[must_use]
    pub fn light(&self, sun: SunPosition) -> ShRgb<16> {
        match self {
            Self::Two(t) => t.light(sun).pad(),
            Self::Three(t) => t.light(sun),
        }
    }
}

/// The sky model of the arguments: the default parameters with `--turbidity`.
///
/// # Errors
/// [`CliError::Usage`] for a turbidity outside `[1.7, 20]`.
pub fn sky_model(args: &AnimateArgs) -> Result<SkyModel, CliError> {
    SkyModel::new(SkyParams {
        turbidity: args.turbidity,
        ..SkyParams::default()
    })
    .map_err(|e| CliError::usage(format!("--turbidity: {e}")))
}

/// The sun of every frame, with its solar time.
///
/// # Errors
/// [`CliError::Usage`] for a day or latitude out of range.
pub fn frame_suns(args: &AnimateArgs) -> Result<Vec<(SolarTime, SunPosition)>, CliError> {
    frame_hours(args.start, args.end, args.frames)
        .into_iter()
        .map(|h| {
            let t = SolarTime::from_hours(h).map_err(CliError::failure)?;
            let sun = SunPosition::from_solar_time(t, args.day, args.latitude)
                .map_err(|e| CliError::usage(format!("--day/--lat: {e}")))?;
            Ok((t, sun))
        })
        .collect()
}

/// The path of frame `i` in `dir`: `dir/frame_0007.png`.
#[must_use]
pub fn frame_path(dir: &Path, i: usize) -> PathBuf {
    dir.join(format!("frame_{i:04}.png"))
}

/// Runs `shlight animate` inside a pool of `--threads` threads.
///
/// # Errors
/// [`CliError::Usage`] for a camera or image size that cannot be used; [`CliError::Failure`]
/// for a mesh that cannot be loaded, a failed precompute, a renderer error, or an output that
/// cannot be written.
pub fn run(args: &AnimateArgs) -> Result<(), CliError> {
    let pool = setup::thread_pool(args.common.threads)?;
    pool.install(|| animate(args))
}

/// "day", "twilight" or "night" for the sun at `elevation_deg`.
fn phase(elevation_deg: f32) -> &'static str {
    match SkyModel::day_weight(elevation_deg) {
        w if w >= 1.0 => "day",
        w if w > 0.0 => "twilight",
        _ => "night",
    }
}

/// An APNG being written frame by frame into memory.
struct Apng<'a> {
    writer: png::Writer<&'a mut Vec<u8>>,
    rgb: Vec<u8>,
}

fn apng_error(e: png::EncodingError) -> CliError {
    CliError::failure(format!("APNG encoding: {e}"))
}

impl<'a> Apng<'a> {
    fn new(
        out: &'a mut Vec<u8>,
        width: u32,
        height: u32,
        frames: u32,
        fps: u16,
    ) -> Result<Self, CliError> {
        let mut enc = png::Encoder::new(out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_animated(frames, 0).map_err(apng_error)?;
        enc.set_frame_delay(1, fps).map_err(apng_error)?;
        let writer = enc.write_header().map_err(apng_error)?;
        Ok(Self {
            writer,
            rgb: Vec::new(),
        })
    }

    fn push(&mut self, pixmap: &tiny_skia::Pixmap) -> Result<(), CliError> {
        // The renderer's pixmaps are opaque, so premultiplied equals straight RGB.
        self.rgb.clear();
        for p in pixmap.pixels() {
            self.rgb.extend_from_slice(&[p.red(), p.green(), p.blue()]);
        }
        self.writer.write_image_data(&self.rgb).map_err(apng_error)
    }

    /// Writes the end of the file (every announced frame must have been pushed).
    fn finish(self) -> Result<(), CliError> {
        self.writer.finish().map_err(apng_error)
    }
}

fn ms(s: f64) -> String {
    format!("{:.2} ms", s * 1e3)
}

fn animate(args: &AnimateArgs) -> Result<(), CliError> {
    let start = Instant::now();
    let prepared = setup::prepare_mesh(&args.common)?;
    setup::print_mesh(&args.common, &prepared);
    let mesh = &prepared.mesh;
    // The camera and the renderer are checked before the precompute, which may be long.
    let mut renderer = crate::render_cmd::renderer(mesh, &args.view)?;
    let needs_transfer = matches!(args.view.shading, Shading::Vertex | Shading::Pixel);
    let obtained = if needs_transfer {
        Some(setup::transfer(&args.common, &prepared)?)
    } else {
        None
    };
    let model = sky_model(args)?;
    let suns = frame_suns(args)?;
    let t = Instant::now();
    let cycle = SkyCycle::new(&model, args.common.order).map_err(CliError::failure)?;
    say!(
        "sky: turbidity {}, day {}, latitude {}°: {TABLE_ELEVATIONS} elevations projected at \
         order {} in {}",
        args.turbidity,
        args.day,
        args.latitude,
        args.common.order.number(),
        ms(t.elapsed().as_secs_f64())
    );
    let _ = std::io::stdout().flush();

    let transfer = match obtained.as_ref().map(|o| &o.transfer) {
        None => SceneTransfer::None,
        Some(AnyTransfer::Two(t)) => SceneTransfer::Order2(t),
        Some(AnyTransfer::Three(t)) => SceneTransfer::Order3(t),
    };
    let mut apng_bytes = Vec::new();
    let mut apng = Apng::new(
        &mut apng_bytes,
        args.view.width,
        args.view.height,
        args.frames,
        args.fps,
    )?;
    let (mut relight, mut raster, mut resolve, mut encode) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, (time, sun)) in suns.iter().enumerate() {
        let light = cycle.light(*sun);
        let scene = Scene {
            mesh,
            transfer,
            light: &light,
            albedo: prepared.shading_albedo,
        };
        let t = Instant::now();
        renderer.relight(&scene).map_err(render_error)?;
        relight += t.elapsed().as_secs_f64();
        if i == 0 {
            // The camera is fixed: one visibility buffer serves every frame.
            let t = Instant::now();
            renderer.rasterize(&scene).map_err(render_error)?;
            raster = t.elapsed().as_secs_f64();
        }
        let t = Instant::now();
        let pixmap = renderer.resolve(&scene).map_err(render_error)?;
        resolve += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let png = pixmap
            .encode_png()
            .map_err(|e| CliError::failure(format!("PNG encoding: {e}")))?;
        let path = frame_path(&args.out, i);
        crate::fsutil::write_atomic(&path, &png).map_err(CliError::failure)?;
        apng.push(pixmap)?;
        encode += t.elapsed().as_secs_f64();
        let h = time.hours();
        say!(
            "frame {i:04} {:02}:{:02} sun {:6.1}° up, azimuth {:6.1}° ({})",
            h as u32,
            ((h - h.floor()) * 60.0).round().min(59.0) as u32,
            sun.elevation_deg(),
            // `+ 0.0` prints a due-south noon as 0.0, not -0.0.
            sun.azimuth_deg() + 0.0,
            phase(sun.elevation_deg())
        );
    }
    let n = suns.len().max(1) as f64;
    let t = Instant::now();
    apng.finish()?;
    let apng_path = args.out.join(APNG_NAME);
    crate::fsutil::write_atomic(&apng_path, &apng_bytes).map_err(CliError::failure)?;
    encode += t.elapsed().as_secs_f64();
    let last = frame_path(&args.out, suns.len().saturating_sub(1));
    say!(
        "wrote {} frames {} … {} ({}x{}, ssaa {})",
        suns.len(),
        frame_path(&args.out, 0).display(),
        last.display(),
        args.view.width,
        args.view.height,
        args.view.ssaa
    );
    say!(
        "wrote {} (APNG, {} frames, {} fps, loops forever)",
        apng_path.display(),
        suns.len(),
        args.fps
    );
    let origin = match obtained.as_ref().map(|o| &o.origin) {
        Some(Origin::Cached) => "cached",
        Some(Origin::Computed { .. }) => "computed",
        None => "not needed",
    };
    say!(
        "per frame (mean of {}): relight {} + resolve {} = {}; raster {} once (fixed camera); \
         relight+raster+resolve {}",
        suns.len(),
        ms(relight / n),
        ms(resolve / n),
        ms((relight + resolve) / n),
        ms(raster),
        ms((relight + resolve) / n + raster)
    );
    say!(
        "timings: transfer {origin}, encode+write {} per frame, total {}",
        ms(encode / n),
        ms(start.elapsed().as_secs_f64())
    );
    Ok(())
}

//! `shlight render`: mesh → transfer (cached) → light → frame → PNG.
//!
//! The transfer is only needed (and only computed or read) for `--shading vertex|pixel`;
//! `irradiance`, `normals` and `depth` shade from the mesh alone.

use crate::CliError;
use crate::args::{RenderArgs, View};
use crate::cache::AnyTransfer;
use crate::frame::{self, FrameError};
use crate::setup;
use crate::timing::{Phase, Timings};
use shlight_core::Vec3;
use shlight_raster::Mesh;
use shlight_raster::raster::{Camera, Mat4, bounding_sphere};
use shlight_raster::render::{RenderError, RenderOptions, Renderer, Scene, SceneTransfer, Shading};
use std::io::Write;
use std::time::Instant;

/// Runs `shlight render` inside a pool of `--threads` threads.
///
/// # Errors
/// [`CliError::Usage`] for a camera that cannot be built from the flags (e.g. `--eye` equal
/// to `--target`) or an image size the rasterizer rejects; [`CliError::Failure`] for a mesh that cannot be loaded, a failed
/// precompute, a renderer error, or an output that cannot be written.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let pool = setup::thread_pool(args.common.threads)?;
    pool.install(|| render(args))
}

fn render(args: &RenderArgs) -> Result<(), CliError> {
    let start = Instant::now();
    let mut times = Timings::default();
    let prepared = setup::prepare_mesh(&args.common)?;
    times.push("load", Phase::Seconds(prepared.load_seconds));
    setup::print_mesh(&args.common, &prepared);
    let radiance = setup::light_radiance(&args.common)?;
    let mesh = &prepared.mesh;
    // The camera and the renderer are checked before the precompute, which may be long.
    let mut renderer = renderer(mesh, &args.view)?;
    let needs_transfer = matches!(args.view.shading, Shading::Vertex | Shading::Pixel);
    let obtained = if needs_transfer {
        let got = setup::transfer(&args.common, &prepared)?;
        times.push(
            "precompute",
            match got.origin {
                crate::cache::Origin::Cached => Phase::Cached,
                crate::cache::Origin::Computed { .. } => Phase::Seconds(got.seconds),
            },
        );
        Some(got)
    } else {
        None
    };
    // The lines so far are useful even if the frame fails.
    let _ = std::io::stdout().flush();
    let transfer = match obtained.as_ref().map(|o| &o.transfer) {
        None => SceneTransfer::None,
        Some(AnyTransfer::Two(t)) => SceneTransfer::Order2(t),
        Some(AnyTransfer::Three(t)) => SceneTransfer::Order3(t),
    };
    let scene = Scene {
        mesh,
        transfer,
        light: &radiance.sh,
        albedo: prepared.shading_albedo,
    };
    let frame = frame::render(&mut renderer, &scene).map_err(|e| match e {
        FrameError::Render(r) => CliError::failure(format!("render: {r}")),
        FrameError::Encode(m) => CliError::failure(format!("PNG encoding: {m}")),
    })?;
    times.push("relight", Phase::Seconds(frame.relight));
    times.push("raster+resolve", Phase::Seconds(frame.draw));
    let t = Instant::now();
    crate::fsutil::write_atomic(&args.out, &frame.png).map_err(CliError::failure)?;
    times.push(
        "encode",
        Phase::Seconds(frame.png_encode + t.elapsed().as_secs_f64()),
    );
    let s = frame.stats;
    say!(
        "triangles: {} drawn, {} culled, {} clipped, {} outside, {} skipped",
        s.drawn,
        s.culled,
        s.clipped,
        s.outside,
        s.skipped
    );
    say!(
        "wrote {} ({}x{}, ssaa {})",
        args.out.display(),
        args.view.width,
        args.view.height,
        args.view.ssaa
    );
    times.total = start.elapsed().as_secs_f64();
    say!("{times}");
    Ok(())
}

/// The renderer of `view` for `mesh` ([`camera`], identity model, all of the current pool's
/// threads: the pool is `--threads` big).
///
/// # Errors
/// As [`camera`], and [`render_error`] of what [`Renderer::new`] refuses.
pub(crate) fn renderer(mesh: &Mesh, view: &View) -> Result<Renderer, CliError> {
    let options = RenderOptions {
        width: view.width,
        height: view.height,
        camera: camera(mesh, view)?,
        model: Mat4::IDENTITY,
        ssaa: view.ssaa,
        cull: view.cull,
        shading: view.shading,
        exposure: view.exposure,
        tonemap: view.tonemap,
        background: view.background,
        threads: 0,
    };
    Renderer::new(options).map_err(render_error)
}

/// The command-line error of a renderer error: a camera or image size that cannot be used
/// is a usage error (exit 2), anything else a failure (exit 1).
pub(crate) fn render_error(e: RenderError) -> CliError {
    match e {
        RenderError::Camera(c) => {
            CliError::usage(format!("--eye/--target/--up/--fov: camera: {c}"))
        }
        RenderError::Raster(r) => CliError::usage(format!("--size/--ssaa: rasterizer: {r}")),
        other => CliError::failure(format!("render: {other}")),
    }
}

/// The camera of `view` for `mesh`: without `--eye`/`--target`, the bounding sphere framed
/// from `+Z` ([`Camera::framing`]); otherwise the given eye and target (the missing one from
/// that framing), with near/far bracketing the bounding sphere.
///
/// # Errors
/// [`CliError::Usage`] for an unusable camera (eye equal to target, up parallel to the view),
/// [`CliError::Failure`] for a mesh without vertices.
pub fn camera(mesh: &Mesh, view: &View) -> Result<Camera, CliError> {
    let usage = |e| CliError::usage(format!("--eye/--target/--up/--fov: camera: {e}"));
    let aspect = view.width as f32 / view.height as f32;
    let (center, radius) = bounding_sphere(mesh.positions())
        .ok_or_else(|| CliError::failure("the mesh has no vertices to frame"))?;
    let up = view.up.unwrap_or(Vec3::Y);
    if view.eye.is_none() && view.target.is_none() {
        return Camera::framing(center, radius, Vec3::Z, up, view.fov, aspect).map_err(usage);
    }
    let target = view.target.unwrap_or(center);
    let eye = match view.eye {
        Some(e) => e,
        None => {
            // Far enough back along +Z to see the whole sphere around the target.
            let reach = radius + (center - target).length();
            Camera::framing(target, reach, Vec3::Z, up, view.fov, aspect)
                .map_err(usage)?
                .eye
        }
    };
    let d = (center - eye).length();
    let far = (d + radius) * 1.01;
    let near = ((d - radius) * 0.99).max(far * 1e-4);
    let cam = Camera {
        eye,
        target,
        up,
        fov_y_deg: view.fov,
        near,
        far,
    };
    cam.view_projection(aspect).map_err(usage)?;
    Ok(cam)
}

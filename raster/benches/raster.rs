//! Rasterizer and frame benchmarks (issue 4), single-threaded unless the id says `_t2`.
//!
//! - group `raster`: the embedded bunny framed at 512² and 1920×1080, normals as three
//!   perspective-correct attributes, depth test on, into the `f32` framebuffer —
//!   rasterization only.
//! - group `frame`: a relight frame at 1920×1080 through [`Renderer::render`]: per-vertex exit
//!   radiance from a cached order-3 transfer (`relight`), then the fused tiled rasterization
//!   (vertex stage, binning, per-tile visibility buffer), shading, ACES tone map and exact
//!   sRGB encoding into the pixmap with a colour background. The camera is `Camera::frame_mesh(&mesh, 40.0, 1920.0 / 1080.0)`, identity
//!   model, back-face culling, no supersampling. The bunny uses a shadowed (DS) transfer of
//!   256 samples, precomputed once before timing. The dragons (`dragon_vrip_res2`, `res1`
//!   from `$SHLIGHT_DATA_DIR`, default `../../shared/data`; skipped with a message when
//!   absent) use the exact unshadowed (DU) transfer, built from the normals without tracing:
//!   a cached transfer costs the relight the same for DU and DS (one 16-term dot product per
//!   vertex and channel).
//!   Where the CPU has AVX2, `shlight_dispatch` runs the tile kernels' AVX2 copies; the
//!   single-threaded cases are measured again as `…_t1_baseline` with the baseline (SSE2)
//!   copies (the same pixels).
//!
//! ```sh
//! SHLIGHT_DATA_DIR=/path/to/shared/data \
//!   cargo bench -p shlight-raster --bench raster -- --warm-up-time 1 --measurement-time 3
//! ```

use criterion::{Criterion, criterion_group, criterion_main};
use shlight_core::light::Light;
use shlight_core::{Sh3, ShRgb, Vec3, Zh};
use shlight_raster::raster::{Camera, ClipMesh, Framebuffer, RasterOptions, Viewport};
use shlight_raster::render::{
    Background, RenderOptions, Renderer, Scene, SceneTransfer, Shading, ToneMap,
};
use shlight_raster::transfer::{
    Control, Transfer, TransferData, TransferInfo, TransferKind, TransferOptions, precompute,
};
use shlight_raster::{Bvh, Mesh};
use std::hint::black_box;
use std::path::PathBuf;

fn raster_only(c: &mut Criterion) {
    let mesh = Mesh::bunny();
    let mut g = c.benchmark_group("raster");
    for (w, h) in [(512u32, 512u32), (1920, 1080)] {
        let Ok(vp) = Viewport::new(w, h) else {
            eprintln!("viewport {w}x{h} rejected");
            continue;
        };
        let Ok(m) = Camera::frame_mesh(&mesh, 40.0, vp.aspect())
            .and_then(|cam| cam.view_projection(vp.aspect()))
        else {
            eprintln!("no camera for the bunny");
            continue;
        };
        let clip: Vec<[f32; 4]> = mesh
            .positions()
            .iter()
            .map(|&p| m.transform_point(p))
            .collect();
        let attrs: Vec<f32> = mesh
            .normals()
            .iter()
            .flat_map(|n| [n.x, n.y, n.z])
            .collect();
        let mut fb = Framebuffer::new(vp);
        g.bench_function(format!("bunny_{w}x{h}_normals"), |b| {
            b.iter(|| {
                fb.depth.clear();
                let clip_mesh = ClipMesh {
                    positions: black_box(&clip),
                    attributes: &attrs,
                    attributes_per_vertex: 3,
                    triangles: mesh.triangles(),
                };
                fb.draw(&clip_mesh, &RasterOptions::default())
            })
        });
    }
    g.finish();
}

fn data_dir() -> PathBuf {
    match std::env::var_os("SHLIGHT_DATA_DIR") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"),
    }
}

/// The exact unshadowed transfer (each vertex's clamped cosine about its normal).
fn du_transfer(mesh: &Mesh) -> Option<Transfer<16>> {
    let t: Option<Vec<Sh3>> = mesh
        .normals()
        .iter()
        .map(|&n| Zh::clamped_cosine().rotate_to(n))
        .collect();
    let info = TransferInfo {
        kind: TransferKind::Unshadowed,
        bounces: 0,
        samples: 0,
        seed: 0,
        ray_offset: 0.0,
        mesh_hash: mesh.content_hash(),
    };
    Transfer::from_parts(info, TransferData::Mono(t?)).ok()
}

fn light() -> ShRgb<16> {
    let mut l: ShRgb<16> = Light::sun(Vec3::new(0.85, 0.5, 0.15), [1.0, 0.95, 0.85], 2.0)
        .map(|s| s.sh())
        .unwrap_or_default();
    if let Ok(sky) = Light::hemisphere(Vec3::Y, [0.06, 0.08, 0.12], [0.02, 0.018, 0.015]) {
        l += sky.sh();
    }
    l
}

fn frame(c: &mut Criterion) {
    // `SHLIGHT_FRAME_ONLY=bunny` (or `dragon_res2`, `dragon_res1`) sets up that case only,
    // for profiling one of them (e.g. under callgrind) without loading the others.
    let only = std::env::var("SHLIGHT_FRAME_ONLY").ok();
    let wanted = |id: &str| only.as_deref().is_none_or(|o| o == id);
    let mut cases: Vec<(&str, Mesh, Transfer<16>)> = Vec::new();
    let bunny = Mesh::bunny();
    let bvh = Bvh::new(&bunny);
    if wanted("bunny") {
        match precompute::<16, _>(
            &bunny,
            &bvh,
            &TransferOptions::shadowed().with_samples(256),
            Control::default(),
        ) {
            Ok((t, _)) => cases.push(("bunny", bunny, t)),
            Err(e) => eprintln!("bunny transfer failed: {e}"),
        }
    }
    for (id, file) in [
        ("dragon_res2", "dragon_vrip_res2.ply.gz"),
        ("dragon_res1", "dragon_vrip_res1.ply.gz"),
    ] {
        if !wanted(id) {
            continue;
        }
        let path = data_dir().join(file);
        if !path.exists() {
            eprintln!(
                "skipping {id}: {} not found (set SHLIGHT_DATA_DIR)",
                path.display()
            );
            continue;
        }
        match shlight_raster::load::load(&path, &Default::default()) {
            Ok(l) => match du_transfer(&l.mesh) {
                Some(t) => cases.push((id, l.mesh, t)),
                None => eprintln!("skipping {id}: no transfer"),
            },
            Err(e) => eprintln!("skipping {id}: {e}"),
        }
    }
    let l = light();
    let mut g = c.benchmark_group("frame");
    for (id, mesh, t) in &cases {
        eprintln!(
            "{id}: {} vertices, {} triangles",
            mesh.vertex_count(),
            mesh.triangle_count()
        );
        let scene = Scene {
            mesh,
            transfer: SceneTransfer::Order3(t),
            light: &l,
            albedo: [0.8; 3],
        };
        for threads in [1usize, 2] {
            let Ok(mut o) = RenderOptions::framing(mesh, 1920, 1080) else {
                eprintln!("no framing for {id}");
                continue;
            };
            o.shading = Shading::Vertex;
            o.tonemap = ToneMap::Aces;
            o.background = Background::Color([0.05, 0.06, 0.08]);
            o.threads = threads;
            let Ok(mut r) = Renderer::new(o) else {
                eprintln!("no renderer for {id}");
                continue;
            };
            if threads == 1 {
                cpu_time_per_frame(id, &mut r, &scene);
            }
            g.bench_function(format!("{id}_1080p_t{threads}"), |b| {
                b.iter(|| r.render(black_box(&scene)).map(|p| p.width()).ok())
            });
            if threads == 1 && shlight_dispatch::avx2_available() {
                // The same frame with the kernels' baseline (SSE2) copies, side by side.
                shlight_dispatch::force_baseline(true);
                g.bench_function(format!("{id}_1080p_t1_baseline"), |b| {
                    b.iter(|| r.render(black_box(&scene)).map(|p| p.width()).ok())
                });
                shlight_dispatch::force_baseline(false);
            }
        }
    }
    g.finish();
}

/// On-CPU time of this thread in nanoseconds (Linux `/proc/thread-self/schedstat`), `None`
/// elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Prints the mean on-CPU time of 30 single-threaded frames: unlike criterion's wall clock it
/// does not count time the thread waits for a core on a loaded machine. (The kernel updates
/// the counter at scheduler ticks, so it is read around all 30 frames, not per frame.)
fn cpu_time_per_frame(id: &str, r: &mut Renderer, scene: &Scene<'_>) {
    const FRAMES: u32 = 30;
    r.render(scene).ok();
    let Some(a) = thread_cpu_ns() else {
        return;
    };
    for _ in 0..FRAMES {
        black_box(r.render(scene).map(|p| p.width()).ok());
    }
    if let Some(b) = thread_cpu_ns() {
        let ms = b.saturating_sub(a) as f64 / 1e6 / f64::from(FRAMES);
        eprintln!("{id}_1080p_t1: mean on-CPU time {ms:.3} ms per frame ({FRAMES} frames)");
    }
}

criterion_group!(benches, raster_only, frame);
criterion_main!(benches);

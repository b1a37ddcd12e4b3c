//! Any small mesh, camera and render options: a frame or a typed error, never a panic; and
//! the fused tiled frame (`Renderer::render`) equals the separate phases (`relight`,
//! `rasterize`, `resolve`) bit for bit, whatever the thread count.
#![no_main]

mod bytes;

use bytes::Bytes;
use libfuzzer_sys::fuzz_target;
use shlight_raster::raster::{Camera, Cull};
use shlight_raster::ray::BruteForce;
use shlight_raster::render::{Background, RenderOptions, Renderer, Scene, SceneTransfer, Shading};
use shlight_raster::transfer::{Control, TransferOptions, precompute};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let Some(mesh) = b.mesh(17, 12, 127) else {
        return;
    };
    let width = 1 + u32::from(b.u8() % 48);
    let height = 1 + u32::from(b.u8() % 48);
    let Ok(mut o) = RenderOptions::framing(&mesh, width, height) else {
        return;
    };
    if b.u8() % 2 == 0 {
        o.camera = Camera {
            eye: b.vec3(127),
            target: b.vec3(127),
            up: b.vec3(127),
            fov_y_deg: f32::from(b.u8()),
            near: b.coord(127).abs(),
            far: b.coord(127).abs() * 16.0,
        };
    }
    o.ssaa = [1, 2, 4][usize::from(b.u8() % 3)];
    o.cull = [Cull::None, Cull::Back, Cull::Front][usize::from(b.u8() % 3)];
    o.shading = [
        Shading::Vertex,
        Shading::Pixel,
        Shading::Irradiance,
        Shading::Normals,
        Shading::Depth,
    ][usize::from(b.u8() % 5)];
    o.background = match b.u8() % 3 {
        0 => Background::Color([0.1, 0.2, 0.3]),
        1 => Background::Gradient {
            top: [0.5, 0.6, 0.9],
            bottom: [0.05, 0.04, 0.03],
        },
        _ => Background::Environment,
    };
    o.exposure = f32::from(b.u8() as i8) / 16.0;
    let threads = 1 + usize::from(b.u8() % 3);
    let caster = BruteForce::new(&mesh);
    let Ok((transfer, _)) = precompute::<16, _>(
        &mesh,
        &caster,
        &TransferOptions::shadowed().with_samples(16),
        Control::default(),
    ) else {
        return;
    };
    let mut light = shlight_raster::core_sh::ShRgb::<16>::default();
    light.r.coeffs[0] = 1.0;
    light.g.coeffs[2] = 0.5;
    light.b.coeffs[3] = -0.25;
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&transfer),
        light: &light,
        albedo: [0.8, 0.7, 0.6],
    };
    if std::env::var_os("SHLIGHT_FUZZ_DEBUG").is_some() {
        eprintln!(
            "mesh {:?} {:?}\noptions {o:?}\nthreads {threads}",
            mesh.positions(),
            mesh.triangles()
        );
    }
    o.threads = 1;
    let Ok(mut fused) = Renderer::new(o) else {
        return;
    };
    let a = fused.render(&scene).map(|p| p.data().to_vec());
    let a_stats = fused.stats();
    o.threads = threads;
    let Ok(mut phased) = Renderer::new(o) else {
        panic!("the same options with {threads} threads were rejected");
    };
    let b = phased
        .relight(&scene)
        .and_then(|()| phased.rasterize(&scene))
        .and_then(|_| phased.resolve(&scene).map(|p| p.data().to_vec()));
    match (a, b) {
        (Ok(a), Ok(b)) => {
            assert!(a == b, "tiled and phased frames differ");
            assert_eq!(a_stats, phased.stats());
            let s = a_stats;
            let n = mesh.triangle_count() as u64;
            assert_eq!(s.drawn + s.culled + s.outside + s.skipped, n, "{s:?}");
        }
        (Err(e), Err(f)) => assert_eq!(e, f),
        (a, b) => panic!("one path failed: {:?} vs {:?}", a.err(), b.err()),
    }
});

//! Renderer tests: irradiance shading against analytic Lambert, per-pixel against per-vertex
//! shading, supersampling, thread identity, tone maps and the exact sRGB encoding,
//! backgrounds, and every bad input.

#[path = "common/scenes.rs"]
mod scenes;

use scenes::{du_transfer, info, light};

use shlight_core::light::Light;
use shlight_core::{ShRgb, Vec3};
use shlight_raster::Mesh;
use shlight_raster::raster::{CameraError, Mat4, RasterError};
use shlight_raster::render::{
    Background, RenderError, RenderOptions, Renderer, Scene, SceneTransfer, Shading, SrgbEncoder,
    ToneMap, srgb_encode_f64, srgb_u8_reference,
};
use shlight_raster::transfer::{Transfer, TransferData, TransferKind};

/// An interreflected-looking three-channel transfer: the DU one tinted per channel.
fn rgb_transfer(mesh: &Mesh) -> Transfer<16> {
    let du = du_transfer::<16>(mesh);
    let t = du
        .mono()
        .unwrap()
        .iter()
        .map(|t| ShRgb::from_mono(t, [0.9, 0.7, 0.5]))
        .collect();
    let mut i = info(mesh, TransferKind::Interreflected);
    i.bounces = 1;
    Transfer::from_parts(i, TransferData::Rgb(t)).unwrap()
}

fn linear(r: &mut Renderer, scene: &Scene<'_>) -> Vec<[f32; 3]> {
    r.relight(scene).unwrap();
    r.rasterize(scene).unwrap();
    let mut out = Vec::new();
    r.resolve_linear(scene, &mut out).unwrap();
    out
}

fn max_abs_diff(a: &[[f32; 3]], b: &[[f32; 3]]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// Tessellation slack of the sphere test (irradiance units of `I/π`): the interpolated
/// normal of a 96 × 192 UV sphere is within about 1e-3 rad of the analytic one at the pixels
/// tested, and `|∇E_9| ≤ 1.1 I`.
const SPHERE_GEOMETRY_TOL: f32 = 0.01;

#[test]
fn sphere_irradiance_matches_lambert_within_the_order2_bound() {
    let mesh = scenes::uv_sphere(96, 192);
    let (w, h) = (160u32, 120u32);
    let mut o = RenderOptions::framing(&mesh, w, h).unwrap();
    o.shading = Shading::Irradiance;
    o.background = Background::Color([0.0; 3]);
    let d = Vec3::new(1.0, 1.0, 0.5).try_normalize().unwrap();
    let intensity = 2.0f32;
    let l: ShRgb<16> = Light::directional(d, [1.0; 3], intensity).unwrap().sh();
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::None,
        light: &l,
        albedo: [1.0; 3],
    };
    let mut r = Renderer::new(o).unwrap();
    let img = linear(&mut r, &scene);
    // The analytic normal under each pixel: the view ray's hit on the unit sphere.
    let cam = o.camera;
    let view = cam.view().unwrap();
    let proj = cam.projection(w as f32 / h as f32).unwrap();
    let row = |k: usize| Vec3::new(view.cols[0][k], view.cols[1][k], view.cols[2][k]);
    let (s, u, f) = (row(0), row(1), -row(2));
    let k = intensity / std::f32::consts::PI;
    let bound = k * (3.0 / 32.0 + SPHERE_GEOMETRY_TOL);
    let (mut worst_lambert, mut worst_e9, mut tested) = (0.0f32, 0.0f32, 0);
    for y in 0..h {
        for x in 0..w {
            let nx = (2.0 * (x as f32 + 0.5) / w as f32 - 1.0) / proj.cols[0][0];
            let ny = (1.0 - 2.0 * (y as f32 + 0.5) / h as f32) / proj.cols[1][1];
            let dir = (s * nx + u * ny + f).try_normalize().unwrap();
            let (o, b) = (cam.eye, cam.eye.dot(dir));
            let disc = b * b - (o.dot(o) - 1.0);
            if disc <= 0.0 {
                continue;
            }
            let n = (o + dir * (-b - disc.sqrt())).try_normalize().unwrap();
            if n.dot(-dir) < 0.2 || r.visibility().get(x, y).is_none() {
                continue; // grazing: the facets' silhouette differs from the sphere's
            }
            tested += 1;
            let got = img[(y * w + x) as usize][0];
            let lambert = k * n.dot(d).max(0.0);
            let e9 = shlight_core::irradiance::irradiance_at(&l.r, n) / std::f32::consts::PI;
            worst_lambert = worst_lambert.max((got - lambert).abs());
            worst_e9 = worst_e9.max((got - e9).abs());
        }
    }
    assert!(tested > 8000, "only {tested} pixels tested");
    assert!(
        worst_lambert <= bound,
        "irradiance vs Lambert: worst {worst_lambert} > bound {bound} (3I/32π + slack)"
    );
    assert!(
        worst_e9 <= k * SPHERE_GEOMETRY_TOL,
        "irradiance vs the exact 9-term irradiance: worst {worst_e9} > {}",
        k * SPHERE_GEOMETRY_TOL
    );
}

/// Per-pixel and per-vertex shading differ by rounding only (both linear in the transfer),
/// relative to the brightest pixel.
const PIXEL_VS_VERTEX_TOL: f32 = 1e-5;

#[test]
fn pixel_shading_equals_vertex_shading_without_albedo() {
    let mesh = Mesh::bunny();
    let l = light();
    let t2 = du_transfer::<9>(&mesh);
    let t3 = du_transfer::<16>(&mesh);
    let ir = rgb_transfer(&mesh);
    let cases = [
        SceneTransfer::Order2(&t2),
        SceneTransfer::Order3(&t3),
        SceneTransfer::Order3(&ir),
    ];
    for transfer in cases {
        let scene = Scene {
            mesh: &mesh,
            transfer,
            light: &l,
            albedo: [0.8, 0.7, 0.6],
        };
        let mut o = RenderOptions::framing(&mesh, 96, 72).unwrap();
        o.background = Background::Color([0.1; 3]);
        let v = linear(&mut Renderer::new(o).unwrap(), &scene);
        o.shading = Shading::Pixel;
        let p = linear(&mut Renderer::new(o).unwrap(), &scene);
        let top = v.iter().flatten().fold(0.0f32, |a, &b| a.max(b));
        assert!(top > 0.1, "{transfer:?}: image is dark ({top})");
        let d = max_abs_diff(&v, &p);
        assert!(
            d <= PIXEL_VS_VERTEX_TOL * top,
            "{transfer:?}: pixel vs vertex shading differ by {d} (max {top})"
        );
    }
}

/// Supersampled linear output vs the box average of a full-size render, relative.
const SSAA_TOL: f32 = 1e-6;
/// Largest difference, relative to the brightest pixel, between a supersampled frame with the
/// environment background and the box average of the finer grid: a pixel no sample covers
/// shows the environment at its centre instead of the mean over its samples. For an order-3
/// reconstruction (second derivatives on the sphere at most `l(l+1) = 12` times its largest
/// value) over a pixel of half-width `h` the two differ by about `12·h²/6`; at 40 × 30 and a
/// 40° field of view `h ≈ 0.0087` rad, giving `1.5e-4`; the tolerance leaves a factor 6.
const ENV_CENTRE_TOL: f32 = 1e-3;

/// Supersampling is the box average of the finer grid (exactly but for rounding; with the
/// environment background up to the centre evaluation of uncovered pixels).
#[test]
fn supersampling_is_the_box_average_of_the_finer_grid() {
    let mesh = Mesh::bunny();
    let l = light();
    let t = du_transfer::<16>(&mesh);
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&t),
        light: &l,
        albedo: [0.8; 3],
    };
    let (w, h) = (40u32, 30u32);
    for s in [2u32, 4] {
        for bg in [Background::Color([0.2, 0.3, 0.4]), Background::Environment] {
            let mut o = RenderOptions::framing(&mesh, w, h).unwrap();
            o.background = bg;
            o.ssaa = s;
            let coarse = linear(&mut Renderer::new(o).unwrap(), &scene);
            let mut fo = RenderOptions::framing(&mesh, w * s, h * s).unwrap();
            fo.background = bg;
            assert_eq!(fo.camera, o.camera, "same framing");
            let fine = linear(&mut Renderer::new(fo).unwrap(), &scene);
            let mut worst = 0.0f32;
            let (mut worst_abs, mut brightest) = (0.0f32, 0.0f32);
            for y in 0..h {
                for x in 0..w {
                    let mut acc = [0.0f32; 3];
                    for sy in 0..s {
                        for sx in 0..s {
                            let v = fine[((y * s + sy) * w * s + x * s + sx) as usize];
                            for c in 0..3 {
                                acc[c] += v[c];
                            }
                        }
                    }
                    let got = coarse[(y * w + x) as usize];
                    for c in 0..3 {
                        let want = acc[c] / (s * s) as f32;
                        worst = worst.max((got[c] - want).abs() / want.abs().max(1e-3));
                        worst_abs = worst_abs.max((got[c] - want).abs());
                        brightest = brightest.max(want.abs());
                    }
                }
            }
            if bg == Background::Environment {
                let rel = worst_abs / brightest;
                assert!(
                    rel <= ENV_CENTRE_TOL,
                    "ssaa {s} {bg:?}: difference {worst_abs} = {rel} of the brightest pixel \
                     (tolerance {ENV_CENTRE_TOL})"
                );
            } else {
                assert!(
                    worst <= SSAA_TOL,
                    "ssaa {s} {bg:?}: relative difference {worst}"
                );
            }
        }
    }
}

#[test]
fn pixmap_is_the_tone_mapped_encoding_of_the_linear_image() {
    let mesh = Mesh::bunny();
    let l = light();
    let t = du_transfer::<16>(&mesh);
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&t),
        light: &l,
        albedo: [0.8; 3],
    };
    let enc = SrgbEncoder::new();
    for (tm, ev, bg) in [
        (ToneMap::Aces, 0.0, Background::Color([0.05, 0.1, 0.2])),
        (ToneMap::Reinhard, 1.0, Background::Environment),
        (ToneMap::None, -1.0, Background::Color([3.0, 0.5, 0.0])),
    ] {
        let mut o = RenderOptions::framing(&mesh, 64, 48).unwrap();
        o.tonemap = tm;
        o.exposure = ev;
        o.background = bg;
        o.ssaa = 2;
        let mut r = Renderer::new(o).unwrap();
        let lin = linear(&mut r, &scene);
        let pm = r.resolve(&scene).unwrap();
        for (p, v) in pm.pixels().iter().zip(&lin) {
            let want = v.map(|c| enc.encode(tm.apply(c * 2f32.powf(ev))));
            assert_eq!(
                [p.red(), p.green(), p.blue(), p.alpha()],
                [want[0], want[1], want[2], 255]
            );
        }
    }
}

fn bunny_pixels(threads: usize, ssaa: u32, shading: Shading, bg: Background) -> Vec<u8> {
    let mesh = Mesh::bunny();
    let l = light();
    let t = du_transfer::<16>(&mesh);
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&t),
        light: &l,
        albedo: [0.8; 3],
    };
    let mut o = RenderOptions::framing(&mesh, 97, 61).unwrap();
    o.threads = threads;
    o.ssaa = ssaa;
    o.shading = shading;
    o.background = bg;
    let mut r = Renderer::new(o).unwrap();
    r.render(&scene).unwrap().data().to_vec()
}

#[test]
fn every_thread_count_renders_the_same_bits() {
    let bgs = [Background::Environment, Background::Color([0.1, 0.2, 0.3])];
    for ssaa in [1, 2] {
        for shading in [Shading::Vertex, Shading::Pixel, Shading::Irradiance] {
            for bg in bgs {
                let one = bunny_pixels(1, ssaa, shading, bg);
                for threads in [2, 3, 0] {
                    assert!(
                        one == bunny_pixels(threads, ssaa, shading, bg),
                        "threads {threads} ssaa {ssaa} {shading:?} {bg:?} differ from one thread"
                    );
                }
            }
        }
    }
}

#[test]
fn a_reused_renderer_leaves_nothing_of_the_previous_frame() {
    // Draw the bunny, then a small sphere with the same renderer: the result must equal a
    // fresh renderer's (only the samples a frame can cover are cleared between frames).
    let bunny = Mesh::bunny();
    let sphere = scenes::uv_sphere(16, 32);
    let l = light();
    let mut o = RenderOptions::framing(&bunny, 64, 48).unwrap();
    o.shading = Shading::Irradiance;
    o.background = Background::Color([0.1; 3]);
    o.threads = 2;
    let scene = |mesh| Scene {
        mesh,
        transfer: SceneTransfer::None,
        light: &l,
        albedo: [0.8; 3],
    };
    let mut r = Renderer::new(o).unwrap();
    let first = r.render(&scene(&bunny)).unwrap().data().to_vec();
    let second = r.render(&scene(&sphere)).unwrap().data().to_vec();
    let fresh = Renderer::new(o)
        .unwrap()
        .render(&scene(&sphere))
        .unwrap()
        .data()
        .to_vec();
    assert!(first != second, "the frames should differ");
    assert!(second == fresh, "a reused renderer shows leftovers");
    // The same with the separate phases, whose visibility buffer is kept (`render` draws
    // tile by tile and leaves it alone).
    let phases = |r: &mut Renderer, mesh| {
        r.relight(&scene(mesh)).unwrap();
        r.rasterize(&scene(mesh)).unwrap();
        r.resolve(&scene(mesh)).unwrap().data().to_vec()
    };
    assert!(phases(&mut r, &bunny) == first, "phases differ from render");
    assert!(
        phases(&mut r, &sphere) == fresh,
        "a reused renderer shows leftovers"
    );
    let covered = r.visibility().depth().iter().filter(|&&d| d < 1.0).count();
    let mut f = Renderer::new(o).unwrap();
    phases(&mut f, &sphere);
    assert_eq!(
        covered,
        f.visibility().depth().iter().filter(|&&d| d < 1.0).count()
    );
}

fn next_up(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 1)
}
fn next_down(x: f32) -> f32 {
    f32::from_bits(x.to_bits() - 1)
}

/// How close to a rounding tie (in units of one code) a value may come before the `f64`
/// reference could not decide it: far above the reference's ~1e-13 error.
const TIE_MARGIN: f64 = 1e-9;

#[test]
fn srgb_encoder_is_exact_for_every_threshold_and_many_values() {
    let e = SrgbEncoder::new();
    let t = e.thresholds();
    assert_eq!(t.len(), 255);
    assert!(t.windows(2).all(|w| w[0] < w[1]), "thresholds increase");
    // The encoder's one-comparison step needs at most one threshold per 1/4096 bucket.
    for w in t.windows(2) {
        let (a, b) = ((w[0] * 4096.0) as u32, (w[1] * 4096.0) as u32);
        assert!(a < b, "thresholds {} and {} share bucket {a}", w[0], w[1]);
    }
    let check = |x: f32| {
        assert_eq!(
            e.encode(x),
            srgb_u8_reference(x),
            "x = {x:e} ({:#x})",
            x.to_bits()
        );
    };
    for (k, &tk) in t.iter().enumerate() {
        let code = k + 1;
        // The threshold is the first value of its code.
        assert_eq!(usize::from(srgb_u8_reference(tk)), code, "threshold {code}");
        assert_eq!(
            usize::from(srgb_u8_reference(next_down(tk))),
            code - 1,
            "below {code}"
        );
        // Neither neighbour of the boundary is within TIE_MARGIN of the tie.
        for x in [tk, next_down(tk)] {
            let v = srgb_encode_f64(f64::from(x)) * 255.0;
            let tie = code as f64 - 0.5;
            assert!(
                (v - tie).abs() > TIE_MARGIN,
                "code {code}: {v} too close to {tie}"
            );
        }
        let mut x = tk;
        for _ in 0..4 {
            check(x);
            x = next_up(x);
        }
        let mut x = tk;
        for _ in 0..4 {
            x = next_down(x);
            check(x);
        }
    }
    // The curve's own threshold, the bucket edges, specials.
    let lin_end = 0.003_130_8f32;
    for x in [lin_end, next_up(lin_end), next_down(lin_end)] {
        check(x);
    }
    for j in 0..=4096u32 {
        let x = j as f32 / 4096.0;
        check(x);
        if x > 0.0 {
            check(next_down(x));
        }
        check(next_up(x));
    }
    for x in [
        0.0,
        -0.0,
        f32::MIN_POSITIVE,
        1e-45,
        -1.0,
        1.0,
        next_down(1.0),
        1.5,
        f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ] {
        check(x);
    }
    assert_eq!(e.encode(f32::NAN), 0);
    assert_eq!(srgb_u8_reference(f32::NAN), 0);
    // A million pseudo-random values in [0, 1], and random bit patterns.
    let mut s = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..1_000_000 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        check((s >> 40) as f32 / (1u64 << 24) as f32);
        check(f32::from_bits((s >> 3) as u32));
    }
    // Known values of the curve (IEC 61966-2-1): 0.5 → 0.735357, code 188.
    assert!((srgb_encode_f64(0.5) - 0.735_356_983).abs() < 1e-8);
    assert_eq!(srgb_u8_reference(0.5), 188);
    assert_eq!(srgb_u8_reference(0.001), 3); // 12.92e-3 · 255 = 3.29
}

#[test]
fn tone_maps_clamp_and_saturate() {
    for tm in [ToneMap::None, ToneMap::Reinhard, ToneMap::Aces] {
        assert_eq!(tm.apply(f32::NAN), 0.0, "{tm:?}");
        assert_eq!(tm.apply(-1.0), 0.0, "{tm:?}");
        assert_eq!(tm.apply(0.0), 0.0, "{tm:?}");
        assert_eq!(tm.apply(f32::INFINITY), 1.0, "{tm:?}");
        let mut prev = 0.0;
        for i in 0..10_000 {
            let v = tm.apply(i as f32 * 1e-3);
            assert!((0.0..=1.0).contains(&v) && v >= prev, "{tm:?} at {i}");
            prev = v;
        }
    }
    assert_eq!(ToneMap::None.apply(0.25), 0.25);
    assert_eq!(ToneMap::None.apply(7.0), 1.0);
    assert_eq!(ToneMap::Reinhard.apply(1.0), 0.5);
    // Narkowicz's fit at 1: 2.54 / 3.16.
    assert!((ToneMap::Aces.apply(1.0) - 2.54 / 3.16).abs() < 1e-6);
    assert_eq!(ToneMap::Aces.apply(1e9), 1.0);
}

fn corner_pixel(bg: Background, light: &ShRgb<16>) -> [u8; 3] {
    let mesh = Mesh::bunny();
    let mut o = RenderOptions::framing(&mesh, 32, 24).unwrap();
    o.background = bg;
    o.shading = Shading::Irradiance;
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::None,
        light,
        albedo: [0.8; 3],
    };
    let mut r = Renderer::new(o).unwrap();
    let p = r.render(&scene).unwrap().pixel(0, 0).unwrap();
    assert_eq!(p.alpha(), 255);
    [p.red(), p.green(), p.blue()]
}

#[test]
fn backgrounds_colour_gradient_environment() {
    let enc = SrgbEncoder::new();
    let code = |c: [f32; 3]| c.map(|v| enc.encode(ToneMap::Aces.apply(v)));
    let l = light();
    let c = [0.2, 0.5, 1.5];
    assert_eq!(corner_pixel(Background::Color(c), &l), code(c));
    // Environment: under constant radiance the whole background is that radiance.
    let amb: ShRgb<16> = Light::ambient([0.3, 0.6, 0.9]).unwrap().sh();
    let env = corner_pixel(Background::Environment, &amb);
    let want = code([0.3, 0.6, 0.9]);
    for ch in 0..3 {
        assert!(env[ch].abs_diff(want[ch]) <= 1, "env {env:?} vs {want:?}");
    }
    // The gradient, a column of the top-left corner: from the top colour to the bottom one.
    let mesh = Mesh::bunny();
    let (top, bottom) = ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    let mut o = RenderOptions::framing(&mesh, 32, 100).unwrap();
    o.background = Background::Gradient { top, bottom };
    o.shading = Shading::Irradiance;
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::None,
        light: &l,
        albedo: [0.8; 3],
    };
    let mut r = Renderer::new(o).unwrap();
    let pm = r.render(&scene).unwrap();
    let (t, b) = (code(top), code(bottom));
    let first = pm.pixel(0, 0).unwrap();
    let last = pm.pixel(0, 99).unwrap();
    assert!(
        first.red().abs_diff(t[0]) <= 2 && first.blue().abs_diff(t[2]) <= 2,
        "{first:?}"
    );
    assert!(
        last.blue().abs_diff(b[2]) <= 2 && last.red().abs_diff(b[0]) <= 2,
        "{last:?}"
    );
    // Display-space interpolation: the middle row is halfway between the codes.
    let mid = pm.pixel(0, 50).unwrap();
    let half = (u16::from(t[0]) + u16::from(b[0])) / 2;
    assert!(
        u16::from(mid.red()).abs_diff(half) <= 2,
        "mid {mid:?}, want red ≈ {half}"
    );
}

#[test]
fn debug_views_render() {
    let mesh = Mesh::bunny();
    let l = light();
    for shading in [Shading::Normals, Shading::Depth] {
        let mut o = RenderOptions::framing(&mesh, 48, 36).unwrap();
        o.shading = shading;
        o.ssaa = 2;
        o.background = Background::Color([0.0; 3]);
        let scene = Scene {
            mesh: &mesh,
            transfer: SceneTransfer::None,
            light: &l,
            albedo: [1.0; 3],
        };
        let mut r = Renderer::new(o).unwrap();
        let pm = r.render(&scene).unwrap();
        let centre = pm.pixel(24, 18).unwrap();
        assert!(
            centre.red() > 0 || centre.green() > 0,
            "{shading:?}: {centre:?}"
        );
        let mut lin = Vec::new();
        r.resolve_linear(&scene, &mut lin).unwrap();
        assert!(
            lin.iter().flatten().all(|v| (0.0..=1.0).contains(v)),
            "{shading:?}"
        );
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let mesh = Mesh::bunny();
    let l = light();
    let good = RenderOptions::framing(&mesh, 32, 24).unwrap();
    let err = |f: &dyn Fn(&mut RenderOptions)| {
        let mut o = good;
        f(&mut o);
        Renderer::new(o).err()
    };
    assert!(err(&|_| {}).is_none());
    assert_eq!(
        err(&|o| o.width = 0),
        Some(RenderError::Raster(RasterError::ZeroSize))
    );
    assert_eq!(
        err(&|o| o.height = 0),
        Some(RenderError::Raster(RasterError::ZeroSize))
    );
    assert_eq!(
        err(&|o| o.width = 20_000),
        Some(RenderError::Raster(RasterError::TooLarge))
    );
    // Fine alone, too large after supersampling.
    assert_eq!(
        err(&|o| {
            o.width = 8_000;
            o.height = 4_000;
            o.ssaa = 2;
        }),
        Some(RenderError::Raster(RasterError::TooLarge))
    );
    assert_eq!(
        err(&|o| {
            o.width = 16_000;
            o.height = 16;
            o.ssaa = 4;
        }),
        Some(RenderError::Raster(RasterError::TooLarge))
    );
    assert_eq!(
        err(&|o| o.width = u32::MAX),
        Some(RenderError::Raster(RasterError::TooLarge))
    );
    for s in [0, 3, 8] {
        assert_eq!(err(&|o| o.ssaa = s), Some(RenderError::Ssaa(s)));
    }
    assert_eq!(
        err(&|o| o.camera.eye = o.camera.target),
        Some(RenderError::Camera(CameraError::EyeEqualsTarget))
    );
    for fov in [0.0, 180.0, 200.0, -5.0] {
        assert_eq!(
            err(&|o| o.camera.fov_y_deg = fov),
            Some(RenderError::Camera(CameraError::FieldOfView)),
            "fov {fov}"
        );
    }
    assert_eq!(
        err(&|o| o.camera.eye.x = f32::NAN),
        Some(RenderError::Camera(CameraError::NonFinite))
    );
    assert_eq!(
        err(&|o| o.camera.fov_y_deg = f32::NAN),
        Some(RenderError::Camera(CameraError::NonFinite))
    );
    assert_eq!(
        err(&|o| o.model.cols[1][2] = f32::NAN),
        Some(RenderError::Model)
    );
    assert_eq!(
        err(&|o| o.model = Mat4::scale(0.0)),
        Some(RenderError::Model)
    );
    assert_eq!(
        err(&|o| o.exposure = f32::INFINITY),
        Some(RenderError::Exposure)
    );
    assert_eq!(
        err(&|o| o.background = Background::Color([0.0, f32::NAN, 0.0])),
        Some(RenderError::Background)
    );
    assert_eq!(
        err(&|o| o.background = Background::Gradient {
            top: [0.0; 3],
            bottom: [f32::INFINITY; 3]
        }),
        Some(RenderError::Background)
    );
    // Scene errors.
    let t = du_transfer::<16>(&mesh);
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&t),
        light: &l,
        albedo: [0.8; 3],
    };
    let mut r = Renderer::new(good).unwrap();
    // Out of order: rasterize or resolve before relight.
    assert_eq!(r.rasterize(&scene).err(), Some(RenderError::OutOfOrder));
    assert_eq!(r.resolve(&scene).err(), Some(RenderError::OutOfOrder));
    let mut bad_light = l;
    bad_light.g.coeffs[5] = f32::NAN;
    let with = |s: Scene<'_>| {
        let mut r = Renderer::new(good).unwrap();
        r.render(&s).err()
    };
    assert_eq!(
        with(Scene {
            light: &bad_light,
            ..scene
        }),
        Some(RenderError::Light)
    );
    assert_eq!(
        with(Scene {
            albedo: [0.5, f32::NAN, 0.5],
            ..scene
        }),
        Some(RenderError::Albedo)
    );
    assert_eq!(
        with(Scene {
            albedo: [0.5, -0.1, 0.5],
            ..scene
        }),
        Some(RenderError::Albedo)
    );
    assert_eq!(
        with(Scene {
            transfer: SceneTransfer::None,
            ..scene
        }),
        Some(RenderError::MissingTransfer(Shading::Vertex))
    );
    // A transfer of another mesh: another vertex count, or the same count and another hash.
    let sphere = scenes::uv_sphere(8, 16);
    let other = du_transfer::<16>(&sphere);
    assert_eq!(
        with(Scene {
            transfer: SceneTransfer::Order3(&other),
            ..scene
        }),
        Some(RenderError::TransferVertices {
            mesh: mesh.vertex_count(),
            transfer: sphere.vertex_count()
        })
    );
    let mut i = *t.info();
    i.mesh_hash ^= 1;
    let renamed = Transfer::from_parts(i, t.data().clone()).unwrap();
    assert_eq!(
        with(Scene {
            transfer: SceneTransfer::Order3(&renamed),
            ..scene
        }),
        Some(RenderError::TransferMesh {
            mesh: mesh.content_hash(),
            transfer: i.mesh_hash
        })
    );
    // Pixel shading also needs a transfer; resolve with another mesh is out of order.
    let mut po = good;
    po.shading = Shading::Pixel;
    let mut r = Renderer::new(po).unwrap();
    let none = Scene {
        transfer: SceneTransfer::None,
        ..scene
    };
    assert_eq!(
        r.render(&none).err(),
        Some(RenderError::MissingTransfer(Shading::Pixel))
    );
    r.render(&scene).unwrap();
    let sphere_scene = Scene {
        mesh: &sphere,
        transfer: SceneTransfer::Order3(&other),
        ..scene
    };
    assert_eq!(
        r.resolve(&sphere_scene).err(),
        Some(RenderError::OutOfOrder)
    );
    // Every error has a message.
    assert!(!RenderError::Ssaa(3).to_string().is_empty());
}

#[test]
fn a_mesh_behind_the_camera_leaves_the_background() {
    let mesh = Mesh::bunny();
    let l = light();
    let mut o = RenderOptions::framing(&mesh, 32, 24).unwrap();
    // Move the bunny behind the eye, twice the viewing distance.
    o.model = Mat4::translation((o.camera.eye - o.camera.target) * 3.0);
    o.shading = Shading::Irradiance;
    o.background = Background::Color([0.25; 3]);
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::None,
        light: &l,
        albedo: [0.8; 3],
    };
    let mut r = Renderer::new(o).unwrap();
    r.relight(&scene).unwrap();
    let s = r.rasterize(&scene).unwrap();
    assert_eq!(s.drawn, 0, "{s:?}");
    assert_eq!(s.outside + s.culled, mesh.triangle_count() as u64, "{s:?}");
    let pm = r.resolve(&scene).unwrap();
    let p0 = pm.pixel(0, 0).unwrap();
    assert!(pm.pixels().iter().all(|&p| p == p0));
}

/// Mean red value of the first and the last covered pixel along each row (`horizontal`) or
/// column, of a linear irradiance render lit from `dir`.
fn edge_means(dir: Vec3, horizontal: bool) -> (f32, f32) {
    let mesh = Mesh::bunny();
    let l: ShRgb<16> = Light::directional(dir, [1.0; 3], 2.0).unwrap().sh();
    let (w, h) = (96u32, 72u32);
    let mut o = RenderOptions::framing(&mesh, w, h).unwrap();
    o.shading = Shading::Irradiance;
    o.background = Background::Color([0.0; 3]);
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::None,
        light: &l,
        albedo: [1.0; 3],
    };
    let mut r = Renderer::new(o).unwrap();
    let img = linear(&mut r, &scene);
    let (lines, len) = if horizontal { (h, w) } else { (w, h) };
    let (mut first, mut last, mut n) = (0.0, 0.0, 0);
    for a in 0..lines {
        let at = |b: u32| if horizontal { (b, a) } else { (a, b) };
        let covered: Vec<u32> = (0..len)
            .filter(|&b| {
                let (x, y) = at(b);
                r.visibility().get(x, y).is_some()
            })
            .collect();
        if let (Some(&f), Some(&l)) = (covered.first(), covered.last()) {
            let v = |b: u32| {
                let (x, y) = at(b);
                img[(y * w + x) as usize][0]
            };
            first += v(f);
            last += v(l);
            n += 1;
        }
    }
    (first / n as f32, last / n as f32)
}

#[test]
fn lights_land_where_the_world_frame_says() {
    // Camera on +Z looking at −Z with +Y up: +X is to the right, +Y at the top.
    let (left, right) = edge_means(Vec3::X, true);
    assert!(
        right > 2.0 * left,
        "light from +X: right {right} vs left {left}"
    );
    let (top, bottom) = edge_means(Vec3::Y, false);
    assert!(
        top > 2.0 * bottom,
        "sun overhead: top {top} vs bottom {bottom}"
    );
}

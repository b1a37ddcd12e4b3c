//! The fused, tiled frame of `Renderer::render` against the separate phases (`relight`,
//! `rasterize` into the whole visibility buffer, `resolve`): the same pixmap bit for bit and
//! the same counts, for every shading mode, supersampling factor, culling mode, background
//! and thread count, on the bunny and on adversarial meshes (triangles spanning many tiles,
//! coplanar duplicates, triangles crossing the near plane, triangles too small to survive
//! snapping, vertices that overflow to ∞ in clip space).

mod common;
#[path = "common/scenes.rs"]
mod scenes;

use scenes::{SHADINGS, du_transfer, light};

use shlight_core::light::Light;
use shlight_core::{ShRgb, Vec3};
use shlight_raster::raster::{Camera, Cull, RasterStats};
use shlight_raster::render::{
    Background, RenderError, RenderOptions, Renderer, Scene, SceneTransfer, Shading, ToneMap,
};
use shlight_raster::transfer::{Transfer, TransferData, TransferKind};
use shlight_raster::{BuildOptions, Mesh, MeshData};

/// Largest difference allowed between a tiled and a phased pixmap, in 8-bit codes: none.
const PIXEL_CODE_TOLERANCE: u8 = 0;

/// Large triangles crossing many tiles, two coplanar copies of one (the first drawn must
/// win the strict depth test on ties), a sliver, a triangle far smaller than the sub-pixel
/// grid, and a triangle with a vertex so far away that its clip coordinates overflow.
fn adversarial() -> Mesh {
    let p = vec![
        // 0..3: a big triangle across the view.
        Vec3::new(-3.0, -2.0, 0.0),
        Vec3::new(3.0, -2.0, 0.0),
        Vec3::new(0.0, 2.5, 0.0),
        // 3..6: a tilted one through it.
        Vec3::new(-2.0, 1.5, -1.0),
        Vec3::new(-1.0, -1.5, 1.0),
        Vec3::new(2.5, 0.5, 0.5),
        // 6..9: a coplanar triangle (another copy of the same geometry further down).
        Vec3::new(-0.5, -0.5, 0.4),
        Vec3::new(0.7, -0.4, 0.4),
        Vec3::new(0.1, 0.9, 0.4),
        // 9..12: a sliver.
        Vec3::new(-2.5, 0.0, 0.6),
        Vec3::new(2.5, 0.01, 0.6),
        Vec3::new(2.5, 0.02, 0.6),
        // 12..15: tiny.
        Vec3::new(0.3, 0.3, 0.7),
        Vec3::new(0.300_001, 0.3, 0.7),
        Vec3::new(0.3, 0.300_001, 0.7),
        // 15..18: one vertex far away (clip coordinates overflow to ∞).
        Vec3::new(0.0, 0.0, 0.2),
        Vec3::new(0.5, 0.0, 0.2),
        Vec3::new(0.0, 3.0e38, 0.2),
    ];
    let t = vec![
        [0, 1, 2],
        [3, 4, 5],
        [6, 7, 8],
        [6, 7, 8],
        [8, 7, 6],
        [9, 10, 11],
        [12, 13, 14],
        [15, 16, 17],
    ];
    // Keep the tiny triangle (which the default options drop as degenerate next to the
    // far vertex).
    let data = MeshData {
        positions: p,
        triangles: t,
        ..MeshData::default()
    };
    let options = BuildOptions {
        degenerate_height: 0.0,
        ..BuildOptions::DEFAULT
    };
    Mesh::from_data(data, &options).unwrap().0
}

/// A floor reaching behind the camera: its triangles cross the near plane.
fn floor() -> Mesh {
    let g = 6;
    let mut p = Vec::new();
    for i in 0..=g {
        for j in 0..=g {
            p.push(Vec3::new(
                -20.0 + 40.0 * i as f32 / g as f32,
                0.0,
                -20.0 + 40.0 * j as f32 / g as f32,
            ));
        }
    }
    let mut t = Vec::new();
    let v = |i: u32, j: u32| i * (g + 1) + j;
    for i in 0..g {
        for j in 0..g {
            t.push([v(i, j), v(i, j + 1), v(i + 1, j)]);
            t.push([v(i + 1, j), v(i, j + 1), v(i + 1, j + 1)]);
        }
    }
    Mesh::new(p, t).unwrap()
}

struct Case {
    name: &'static str,
    mesh: Mesh,
    camera: Option<Camera>,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "bunny",
            mesh: Mesh::bunny(),
            camera: None,
        },
        Case {
            name: "sphere",
            mesh: scenes::uv_sphere(24, 48),
            camera: None,
        },
        Case {
            name: "adversarial",
            mesh: adversarial(),
            camera: Some(Camera {
                eye: Vec3::new(0.3, 0.2, 6.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_deg: 50.0,
                near: 0.1,
                far: 50.0,
            }),
        },
        Case {
            name: "floor",
            mesh: floor(),
            camera: Some(Camera {
                eye: Vec3::new(0.5, 1.0, 3.0),
                target: Vec3::new(0.0, 0.0, -4.0),
                up: Vec3::Y,
                fov_y_deg: 70.0,
                near: 0.05,
                far: 100.0,
            }),
        },
    ]
}

/// Renders with the phases and with `render`, asserts equal pixmaps and counts.
fn check(
    case: &Case,
    o: RenderOptions,
    t3: &Transfer<16>,
    t2: &Transfer<9>,
    order2: bool,
) -> RasterStats {
    let l = light();
    let scene = Scene {
        mesh: &case.mesh,
        transfer: if order2 {
            SceneTransfer::Order2(t2)
        } else {
            SceneTransfer::Order3(t3)
        },
        light: &l,
        albedo: [0.8, 0.7, 0.6],
    };
    let mut slow_o = o;
    slow_o.threads = 1;
    let mut slow = Renderer::new(slow_o).unwrap();
    slow.relight(&scene).unwrap();
    let slow_stats = slow.rasterize(&scene).unwrap();
    let want = slow.resolve(&scene).unwrap().clone();
    let mut fast = Renderer::new(o).unwrap();
    let got = fast.render(&scene).unwrap().clone();
    let what = format!(
        "{} {:?} ssaa {} {:?} {:?} threads {} order2 {order2}",
        case.name, o.shading, o.ssaa, o.cull, o.background, o.threads
    );
    assert_eq!(fast.stats(), slow_stats, "counts differ: {what}");
    let worst = want
        .data()
        .iter()
        .zip(got.data())
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap_or(0);
    let first = want
        .data()
        .iter()
        .zip(got.data())
        .position(|(a, b)| a.abs_diff(*b) > PIXEL_CODE_TOLERANCE);
    assert!(
        worst.cmp(&PIXEL_CODE_TOLERANCE).is_le(),
        "tiled frame differs by up to {worst} codes (tolerance {PIXEL_CODE_TOLERANCE}), first \
         at byte {first:?} (pixel {:?}): {what}",
        first.map(|i| ((i / 4) % o.width as usize, (i / 4) / o.width as usize))
    );
    // The linear image after `render` equals the one after the phases.
    let (mut a, mut b) = (Vec::new(), Vec::new());
    slow.resolve_linear(&scene, &mut a).unwrap();
    fast.resolve_linear(&scene, &mut b).unwrap();
    let same = a
        .iter()
        .zip(&b)
        .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
    assert!(same && a.len() == b.len(), "linear images differ: {what}");
    slow_stats
}

fn options(case: &Case, w: u32, h: u32) -> RenderOptions {
    match case.camera {
        Some(c) => {
            // Framing only supplies the defaults here; the camera is the case's own.
            let mut o = RenderOptions::framing(&Mesh::bunny(), w, h).unwrap();
            o.camera = c;
            o
        }
        None => RenderOptions::framing(&case.mesh, w, h).unwrap(),
    }
}

#[test]
fn tiled_render_equals_the_phases_bit_for_bit() {
    let backgrounds = [
        Background::Color([0.05, 0.1, 0.2]),
        Background::Gradient {
            top: [0.4, 0.5, 0.9],
            bottom: [0.05, 0.03, 0.02],
        },
        Background::Environment,
    ];
    let shadings = SHADINGS;
    for case in cases() {
        let t3 = du_transfer::<16>(&case.mesh);
        let t2 = du_transfer::<9>(&case.mesh);
        let mut seen = RasterStats::default();
        for ssaa in [1, 2, 4] {
            // Odd sizes: partial tiles on the right and at the bottom.
            let (w, h) = if ssaa == 1 { (301, 171) } else { (157, 93) };
            for shading in shadings {
                for bg in backgrounds {
                    for cull in [Cull::Back, Cull::None, Cull::Front] {
                        if cull != Cull::Back && shading != Shading::Vertex {
                            continue;
                        }
                        for threads in [1, 2, 3] {
                            let mut o = options(&case, w, h);
                            o.ssaa = ssaa;
                            o.shading = shading;
                            o.background = bg;
                            o.cull = cull;
                            o.threads = threads;
                            o.tonemap = ToneMap::Aces;
                            let st = check(&case, o, &t3, &t2, false);
                            seen.skipped = seen.skipped.max(st.skipped);
                            seen.clipped = seen.clipped.max(st.clipped);
                            seen.culled = seen.culled.max(st.culled);
                            if shading == Shading::Pixel && threads == 1 {
                                check(&case, o, &t3, &t2, true);
                            }
                        }
                    }
                }
            }
        }
        // The adversarial cases reach the paths they are there for.
        match case.name {
            "adversarial" => assert!(
                seen.skipped >= 1 && seen.culled >= 2,
                "adversarial counts {seen:?}"
            ),
            "floor" => assert!(seen.clipped >= 1, "floor counts {seen:?}"),
            _ => {}
        }
    }
}

/// Per-vertex shading at one sample per pixel over a colour background, large enough that
/// the bunny's tiles are shaded as their fragments are drawn (at most one triangle per 32
/// samples) and its silhouette and the sphere's dense tiles go through the visibility
/// buffer — both in one frame, against the phases, bit for bit.
#[test]
fn shading_as_drawn_equals_the_phases_bit_for_bit() {
    for case in cases() {
        let t3 = du_transfer::<16>(&case.mesh);
        let t2 = du_transfer::<9>(&case.mesh);
        for (w, h) in [(1283, 723), (640, 361)] {
            for cull in [Cull::Back, Cull::None] {
                for threads in [1, 2] {
                    let mut o = options(&case, w, h);
                    o.shading = Shading::Vertex;
                    o.background = Background::Color([0.05, 0.1, 0.2]);
                    o.cull = cull;
                    o.threads = threads;
                    for tonemap in [ToneMap::Aces, ToneMap::Reinhard, ToneMap::None] {
                        o.tonemap = tonemap;
                        check(&case, o, &t3, &t2, false);
                    }
                }
            }
        }
    }
}

/// After `render`, a new light with `relight` + `resolve` (no new rasterization) gives the
/// frame `render` gives under that light.
#[test]
fn relight_and_resolve_after_render_equals_render() {
    let mesh = Mesh::bunny();
    let t = du_transfer::<16>(&mesh);
    let l1 = light();
    let l2 = Light::directional(Vec3::new(-0.7, 0.3, 0.2), [0.3, 0.6, 1.0], 1.5)
        .unwrap()
        .sh();
    let scene = |l| Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&t),
        light: l,
        albedo: [0.8; 3],
    };
    let mut o = RenderOptions::framing(&mesh, 200, 150).unwrap();
    o.background = Background::Color([0.1; 3]);
    let mut r = Renderer::new(o).unwrap();
    r.render(&scene(&l1)).unwrap();
    r.relight(&scene(&l2)).unwrap();
    let again = r.resolve(&scene(&l2)).unwrap().clone();
    let fresh = Renderer::new(o)
        .unwrap()
        .render(&scene(&l2))
        .unwrap()
        .clone();
    assert!(again.data() == fresh.data(), "relit frame differs");

    // `draw` is `render` without its relight: before any relight it is out of order; after
    // one, the same pixmap and counts as `render`.
    let mut d = Renderer::new(o).unwrap();
    assert_eq!(d.draw(&scene(&l2)).err(), Some(RenderError::OutOfOrder));
    d.relight(&scene(&l2)).unwrap();
    let drawn = d.draw(&scene(&l2)).unwrap().clone();
    assert!(
        drawn.data() == fresh.data(),
        "relight + draw differs from render"
    );
    let mut f = Renderer::new(o).unwrap();
    f.render(&scene(&l2)).unwrap();
    assert_eq!(d.stats(), f.stats());
}

/// Bits of a radiance array, for exact comparison.
fn bits(v: &[[f32; 3]]) -> Vec<[u32; 3]> {
    v.iter().map(|c| c.map(f32::to_bits)).collect()
}

/// The renderer's (vectorised, chunked, parallel) relight equals
/// `Transfer::exit_radiance_into` bit for bit: one and three channels, orders 2 and 3, with
/// and without per-vertex albedo, for every thread count.
#[test]
fn relight_equals_exit_radiance_into_bit_for_bit() {
    let plain = scenes::uv_sphere(90, 100); // > 8192 vertices: several chunks
    let n = plain.vertex_count();
    assert!(n > 8192, "{n} vertices");
    let albedo: Vec<[f32; 3]> = (0..n)
        .map(|i| {
            let t = i as f32 / n as f32;
            [t, 1.0 - t, 0.5 * t + 0.25]
        })
        .collect();
    let tinted = plain.clone().with_albedo(albedo).unwrap();
    let l = light();
    for mesh in [&plain, &tinted] {
        let t3 = du_transfer::<16>(mesh);
        let t2 = du_transfer::<9>(mesh);
        let rgb: Vec<ShRgb<16>> = t3
            .mono()
            .unwrap()
            .iter()
            .map(|t| ShRgb::from_mono(t, [0.9, 0.7, 0.5]))
            .collect();
        let mut info = *t3.info();
        info.kind = TransferKind::Interreflected;
        info.bounces = 1;
        let t_rgb = Transfer::from_parts(info, TransferData::Rgb(rgb)).unwrap();
        let albedo = [0.8, 0.6, 0.9];
        let light16 = l.scale_rgb(albedo);
        let light9: ShRgb<9> = light16.truncate();
        let want3 = t3.exit_radiance(&light16, mesh.albedo()).unwrap();
        let want2 = t2.exit_radiance(&light9, mesh.albedo()).unwrap();
        let want_rgb = t_rgb.exit_radiance(&light16, mesh.albedo()).unwrap();
        for threads in [1, 2, 3, 0] {
            let mut o = RenderOptions::framing(mesh, 32, 24).unwrap();
            o.threads = threads;
            let mut r = Renderer::new(o).unwrap();
            for (transfer, want, what) in [
                (SceneTransfer::Order3(&t3), &want3, "order 3"),
                (SceneTransfer::Order2(&t2), &want2, "order 2"),
                (SceneTransfer::Order3(&t_rgb), &want_rgb, "rgb order 3"),
            ] {
                let scene = Scene {
                    mesh,
                    transfer,
                    light: &l,
                    albedo,
                };
                r.relight(&scene).unwrap();
                let got = r.vertex_radiance();
                let first = bits(got).iter().zip(bits(want)).position(|(a, b)| *a != b);
                assert!(
                    first.is_none() && got.len() == want.len(),
                    "{what}, threads {threads}, albedo {}: first difference at vertex \
                     {first:?}: {:?} vs {:?}",
                    mesh.albedo().is_some(),
                    first.map(|i| got[i]),
                    first.map(|i| want[i]),
                );
            }
        }
    }
}

/// Tiles that keep the plain background from one tiled frame to the next are not written
/// again: interleaving frames of different meshes, tiled and phased, still gives each frame
/// exactly as a fresh renderer draws it.
#[test]
fn frames_in_any_order_equal_fresh_ones() {
    let bunny = Mesh::bunny();
    let sphere = scenes::uv_sphere(12, 24);
    let (tb, ts) = (du_transfer::<16>(&bunny), du_transfer::<16>(&sphere));
    let l = light();
    let scene = |mesh, t| Scene {
        mesh,
        transfer: SceneTransfer::Order3(t),
        light: &l,
        albedo: [0.8; 3],
    };
    for (ssaa, threads, bg) in [
        (1, 1, Background::Color([0.2, 0.1, 0.05])),
        (
            2,
            2,
            Background::Gradient {
                top: [0.5; 3],
                bottom: [0.0, 0.1, 0.3],
            },
        ),
        (1, 3, Background::Environment),
    ] {
        let mut o = RenderOptions::framing(&bunny, 333, 201).unwrap();
        o.ssaa = ssaa;
        o.threads = threads;
        o.background = bg;
        let fresh = |s: &Scene<'_>| Renderer::new(o).unwrap().render(s).unwrap().clone();
        let (sb, ss) = (scene(&bunny, &tb), scene(&sphere, &ts));
        let (want_b, want_s) = (fresh(&sb), fresh(&ss));
        let mut r = Renderer::new(o).unwrap();
        let what = format!("ssaa {ssaa} threads {threads} {bg:?}");
        assert!(
            r.render(&ss).unwrap().data() == want_s.data(),
            "sphere 1: {what}"
        );
        assert!(
            r.render(&sb).unwrap().data() == want_b.data(),
            "bunny 1: {what}"
        );
        r.relight(&ss).unwrap();
        r.rasterize(&ss).unwrap();
        assert!(
            r.resolve(&ss).unwrap().data() == want_s.data(),
            "sphere phased: {what}"
        );
        assert!(
            r.render(&sb).unwrap().data() == want_b.data(),
            "bunny 2: {what}"
        );
        assert!(
            r.render(&sb).unwrap().data() == want_b.data(),
            "bunny 3: {what}"
        );
        assert!(
            r.render(&ss).unwrap().data() == want_s.data(),
            "sphere 2: {what}"
        );
    }
}

/// The frames of the benchmark (1920×1080, framing, per-vertex shading) on the real dragons:
/// tiled equals phased, bit for bit, with the same counts, for 1 and 2 threads.
#[test]
#[ignore = "needs ../shared/data"]
fn dragons_at_1080p_tiled_equal_phased() {
    for file in ["dragon_vrip_res2.ply.gz", "dragon_vrip_res1.ply.gz"] {
        let path = common::data_dir().join(file);
        let mesh = shlight_raster::load::load(&path, &Default::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .mesh;
        let case = Case {
            name: file,
            mesh,
            camera: None,
        };
        let t3 = du_transfer::<16>(&case.mesh);
        let t2 = du_transfer::<9>(&case.mesh);
        for threads in [1, 2] {
            let mut o = options(&case, 1920, 1080);
            o.background = Background::Color([0.05, 0.06, 0.08]);
            o.threads = threads;
            let st = check(&case, o, &t3, &t2, false);
            assert!(st.drawn > 50_000, "{file}: {st:?}");
        }
    }
}

/// The one-sample, colour-background fast path of the resolve (16-pixel chunks, a padded last
/// chunk) against the general per-sample path, which a gradient background takes: with the
/// gradient's two ends equal, every covered pixel must have the same code, bit for bit, for
/// every shading mode and at widths that leave every remainder of the chunk size.
#[test]
fn one_sample_fast_path_equals_the_general_path() {
    let mesh = Mesh::bunny();
    let t = du_transfer::<16>(&mesh);
    let l = light();
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::Order3(&t),
        light: &l,
        albedo: [0.8; 3],
    };
    let c = [0.05, 0.06, 0.08];
    let mut covered_pixels = 0usize;
    for (w, h) in [(97, 61), (128, 64), (143, 80)] {
        for shading in SHADINGS {
            let mut o = RenderOptions::framing(&mesh, w, h).unwrap();
            o.shading = shading;
            o.tonemap = ToneMap::Aces;
            o.ssaa = 1;
            let draw = |background| {
                let mut o = o;
                o.background = background;
                let mut r = Renderer::new(o).unwrap();
                r.relight(&scene).unwrap();
                r.rasterize(&scene).unwrap();
                let px = r.resolve(&scene).unwrap().clone();
                let depth = r.visibility().depth().to_vec();
                (px, depth)
            };
            let (fast, depth) = draw(Background::Color(c));
            let (general, _) = draw(Background::Gradient { top: c, bottom: c });
            for (i, (a, b)) in fast.pixels().iter().zip(general.pixels()).enumerate() {
                if depth[i] < 1.0 {
                    covered_pixels += 1;
                    assert_eq!(a, b, "{shading:?} {w}x{h}: pixel {i}");
                }
            }
        }
    }
    assert!(
        covered_pixels > 10_000,
        "only {covered_pixels} covered pixels compared"
    );
}

/// A mesh whose vertices all project below the image (inside the guard band, so inside
/// every clip plane): the row bands of the phased rasterization are empty, and its counts
/// must still cover every triangle, the same for every thread count and for `render`.
/// (Found by the `render` fuzz target: with several threads the empty bands ran no job and
/// the counts came back zero.)
#[test]
fn counts_cover_every_triangle_when_nothing_reaches_the_image() {
    let mesh = Mesh::new(
        vec![
            Vec3::new(-0.5, -3.0, 0.0),
            Vec3::new(0.5, -3.0, 0.0),
            Vec3::new(0.0, -2.5, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 1]],
    )
    .unwrap();
    let l = light();
    let scene = Scene {
        mesh: &mesh,
        transfer: SceneTransfer::None,
        light: &l,
        albedo: [0.8; 3],
    };
    for ssaa in [1, 2] {
        for threads in [1, 2, 3] {
            let mut o = RenderOptions::framing(&mesh, 32, 24).unwrap();
            o.camera = Camera {
                eye: Vec3::new(0.0, 0.0, 5.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_deg: 40.0,
                near: 0.1,
                far: 100.0,
            };
            o.shading = Shading::Depth;
            o.background = Background::Color([0.1, 0.2, 0.3]);
            o.ssaa = ssaa;
            o.threads = threads;
            let mut phased = Renderer::new(o).unwrap();
            phased.relight(&scene).unwrap();
            let s = phased.rasterize(&scene).unwrap();
            let what = format!("ssaa {ssaa}, {threads} threads: {s:?}");
            let n = mesh.triangle_count();
            assert_eq!(
                s.drawn + s.culled + s.outside + s.skipped,
                n as u64,
                "{what}"
            );
            let mut fused = Renderer::new(o).unwrap();
            fused.render(&scene).unwrap();
            assert_eq!(fused.stats(), s, "{what}");
        }
    }
}

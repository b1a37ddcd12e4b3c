//! Rasterizer tests: fill rule and overdraw, perspective-correct interpolation, near-plane
//! clipping, bands, camera and bad input.

use proptest::prelude::*;
use shlight_raster::Mesh;
use shlight_raster::Vec3;
use shlight_raster::raster::{
    Camera, CameraError, ClipMesh, Cull, DepthBuffer, Framebuffer, Mat4, RasterError,
    RasterOptions, RasterStats, Rect, Viewport, draw,
};

/// Clip position (w = 1) of a point given in pixel coordinates (y down).
fn px_to_clip(x: f64, y: f64, w: u32, h: u32) -> [f32; 4] {
    let nx = 2.0 * x / f64::from(w) - 1.0;
    let ny = 1.0 - 2.0 * y / f64::from(h);
    [nx as f32, ny as f32, 0.5, 1.0]
}

/// Per-pixel write counts of a draw without depth test or culling.
fn overdraw(w: u32, h: u32, pts: &[(f64, f64)], tris: &[[u32; 3]]) -> (Vec<u32>, RasterStats) {
    let vp = Viewport::new(w, h).unwrap();
    let pos: Vec<[f32; 4]> = pts.iter().map(|&(x, y)| px_to_clip(x, y, w, h)).collect();
    let mesh = ClipMesh {
        positions: &pos,
        attributes: &[],
        attributes_per_vertex: 0,
        triangles: tris,
    };
    let opts = RasterOptions {
        cull: Cull::None,
        scissor: None,
        depth_test: false,
    };
    let mut counts = vec![0u32; (w * h) as usize];
    let stats = draw(
        vp,
        &mesh,
        &opts,
        None,
        &mut |x: u32, y: u32, _z: f32, _a: &[f32]| {
            counts[(y * w + x) as usize] += 1;
        },
    )
    .unwrap();
    (counts, stats)
}

fn ascii(counts: &[u32], w: u32) -> String {
    let mut s = String::new();
    for row in counts.chunks(w as usize) {
        for &c in row {
            s.push(match c {
                0 => '.',
                1 => '#',
                n => char::from_digit(n.min(9), 10).unwrap_or('9'),
            });
        }
        s.push('\n');
    }
    s
}

fn art(rows: &[&str]) -> String {
    rows.iter().map(|r| format!("{r}\n")).collect()
}

#[test]
fn fill_rule_shared_diagonal_ascii() {
    let pts = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];
    // Upper-left half alone: the hypotenuse is a bottom-right edge, so it is excluded.
    let (c, _) = overdraw(4, 4, &pts, &[[0, 3, 1]]);
    assert_eq!(
        ascii(&c, 4),
        art(&["###.", "##..", "#...", "...."]),
        "{}",
        ascii(&c, 4)
    );
    let (c, _) = overdraw(4, 4, &pts, &[[1, 3, 2]]);
    assert_eq!(ascii(&c, 4), art(&["...#", "..##", ".###", "####"]));
    // The other diagonal: the pixels centred on it belong to the upper-right triangle, whose
    // diagonal is a left edge.
    let (c, _) = overdraw(4, 4, &pts, &[[0, 2, 1]]);
    assert_eq!(ascii(&c, 4), art(&["####", ".###", "..##", "...#"]));
    // Both splits of the quad cover it exactly once.
    for tris in [[[0, 3, 1], [1, 3, 2]], [[0, 2, 1], [0, 3, 2]]] {
        let (c, s) = overdraw(4, 4, &pts, &tris);
        assert_eq!(ascii(&c, 4), art(&["####"; 4]));
        assert_eq!(s.drawn, 2);
    }
}

#[test]
fn fill_rule_offset_quad_and_slivers() {
    // A quad with its corners exactly on pixel centres: centres with x0 ≤ cx < x1 and
    // y0 ≤ cy < y1 are covered exactly once (left and top edges in, right and bottom out).
    let (x0, y0, x1, y1) = (1.5, 0.5, 6.5, 3.5);
    let pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    for tris in [[[0, 3, 1], [1, 3, 2]], [[0, 2, 1], [0, 3, 2]]] {
        let (c, _) = overdraw(8, 5, &pts, &tris);
        assert_eq!(
            ascii(&c, 8),
            art(&[".#####..", ".#####..", ".#####..", "........", "........"]),
            "{}",
            ascii(&c, 8)
        );
    }
    // Thin slivers: a strip 8 px wide split into 16 needle triangles fanning between the
    // top and bottom edges.
    let mut pts = Vec::new();
    let mut tris = Vec::new();
    for i in 0..=8u32 {
        pts.push((f64::from(i), 0.0));
        pts.push((f64::from(i) + 0.37, 6.0));
    }
    for i in 0..8u32 {
        let (a, b, c, d) = (2 * i, 2 * i + 2, 2 * i + 1, 2 * i + 3);
        tris.push([a, c, b]);
        tris.push([b, c, d]);
    }
    let (c, _) = overdraw(10, 6, &pts, &tris);
    // Row centres at x − 0.37·y/6 offset: all pixels covered once, no gaps, no doubles.
    assert!(c.iter().all(|&n| n <= 1), "{}", ascii(&c, 10));
    let mut expect = String::new();
    for y in 0..6 {
        for x in 0..10 {
            let cy = f64::from(y) + 0.5;
            let cx = f64::from(x) + 0.5;
            let left = 0.37 * cy / 6.0;
            expect.push(if cx >= left && cx < 8.0 + left {
                '#'
            } else {
                '.'
            });
        }
        expect.push('\n');
    }
    assert_eq!(ascii(&c, 10), expect);
}

#[test]
fn fill_rule_fan_around_a_vertex() {
    // 12 triangles around an interior vertex at a sub-pixel position, rim on a 10×8 rectangle.
    let c0 = (4.3, 3.7);
    let rim = [
        (0.0, 0.0),
        (3.0, 0.0),
        (7.0, 0.0),
        (10.0, 0.0),
        (10.0, 4.0),
        (10.0, 8.0),
        (6.0, 8.0),
        (2.5, 8.0),
        (0.0, 8.0),
        (0.0, 5.0),
        (0.0, 2.0),
        (0.0, 1.0),
    ];
    let mut pts = vec![c0];
    pts.extend_from_slice(&rim);
    let n = rim.len() as u32;
    let tris: Vec<[u32; 3]> = (0..n).map(|i| [0, 1 + (i + 1) % n, 1 + i]).collect();
    let (c, s) = overdraw(12, 9, &pts, &tris);
    let mut expect = String::new();
    for y in 0..9 {
        for x in 0..12 {
            expect.push(if x < 10 && y < 8 { '#' } else { '.' });
        }
        expect.push('\n');
    }
    assert_eq!(ascii(&c, 12), expect, "{}", ascii(&c, 12));
    assert_eq!(s.drawn, 12);
}

/// A tiny deterministic generator (SplitMix64) for the randomized meshes.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-0.5, 0.5) in 1/256 steps.
    fn jitter(&mut self) -> f64 {
        (self.next() % 256) as f64 / 256.0 - 0.5
    }
}

/// Largest difference allowed between a fragment's interpolated barycentric and the exact
/// screen-space one at its pixel centre, for unit `w` (no perspective): each screen weight is
/// the row's first covered pixel's, converted once (`≤ 3·2⁻²⁴` of a value in `[0, 1]`), plus
/// the pixel's distance times the `f32` step (`≤ 4·2⁻²⁴` of a product in `[−1, 1]`) and a
/// rounded sum, so about `1.2e-6` for weight 2 (`1 − w0 − w1`), and the normalisation by the
/// weights' sum (within a few ulps of 1) as much again: `4e-6` leaves a margin.
const SCREEN_WEIGHT_TOL: f64 = 4e-6;

#[test]
fn barycentrics_match_the_exact_weights_on_wide_and_thin_triangles() {
    // Vertices on the 1/256-pixel grid of a power-of-two viewport, so clip space and the
    // fixed-point snap are exact and the exact weights are rationals of those integers.
    let (w, h) = (1024u32, 512u32);
    let vp = Viewport::new(w, h).unwrap();
    let mut rng = Rng(0x5ca1e);
    let mut tris = Vec::new();
    for case in 0..48 {
        let grid = |v: f64| (v * 256.0).round() / 256.0;
        let mut p = |span: f64| {
            let r = rng.next();
            let x = grid((r % 1_000_000) as f64 / 1_000_000.0 * span);
            let y = grid(((r >> 20) % 1_000_000) as f64 / 1_000_000.0 * f64::from(h - 2));
            (x + 1.0, y + 1.0)
        };
        // Wide ones across most of the width, small ones, and slivers of a few rows.
        let span = [1000.0, 60.0, 1000.0][case % 3];
        let (a, b) = (p(span), p(span));
        let c = if case % 3 == 2 {
            (grid((a.0 + b.0) / 2.0 + 0.3), grid((a.1 + b.1) / 2.0 + 1.7))
        } else {
            p(span)
        };
        tris.push([a, b, c]);
    }
    let pos: Vec<[f32; 4]> = tris
        .iter()
        .flatten()
        .map(|&(x, y)| px_to_clip(x, y, w, h))
        .collect();
    let attrs: Vec<f32> = (0..pos.len())
        .flat_map(|i| (0..3).map(move |k| f32::from(u8::from(i % 3 == k))))
        .collect();
    let idx: Vec<[u32; 3]> = (0..tris.len() as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    let (mut worst, mut checked) = (0.0f64, 0usize);
    for (t, tri) in idx.iter().enumerate() {
        let mesh = ClipMesh {
            positions: &pos,
            attributes: &attrs,
            attributes_per_vertex: 3,
            triangles: std::slice::from_ref(tri),
        };
        // The exact weights at a pixel centre, from the vertices in 1/256 pixels.
        let v = tris[t].map(|(x, y)| ((x * 256.0) as i128, (y * 256.0) as i128));
        let edge = |a: (i128, i128), b: (i128, i128), p: (i128, i128)| {
            (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
        };
        let area = edge(v[0], v[1], v[2]);
        let options = RasterOptions {
            cull: Cull::None,
            depth_test: false,
            ..RasterOptions::default()
        };
        draw(
            vp,
            &mesh,
            &options,
            None,
            &mut |x: u32, y: u32, _z: f32, a: &[f32]| {
                let p = (i128::from(x) * 256 + 128, i128::from(y) * 256 + 128);
                let exact = [
                    edge(v[1], v[2], p) as f64 / area as f64,
                    edge(v[2], v[0], p) as f64 / area as f64,
                    edge(v[0], v[1], p) as f64 / area as f64,
                ];
                for k in 0..3 {
                    let d = (f64::from(a[k]) - exact[k]).abs();
                    worst = worst.max(d);
                    assert!(
                        d <= SCREEN_WEIGHT_TOL,
                        "triangle {t} pixel ({x},{y}) weight {k}: {} against {} (diff {d:e})",
                        a[k],
                        exact[k]
                    );
                }
                checked += 1;
            },
        )
        .unwrap();
    }
    assert!(checked > 200_000, "only {checked} fragments");
    println!("max |Δ| = {worst:e} over {checked} fragments (tolerance {SCREEN_WEIGHT_TOL:e})");
}

#[test]
fn randomized_meshes_cover_a_rectangle_exactly_once() {
    let mut rng = Rng(7);
    for case in 0..40 {
        // A jittered grid of nx × ny cells over [x0, x1] × [y0, y1] (sub-pixel corners).
        let (nx, ny) = (2 + (rng.next() % 6) as u32, 2 + (rng.next() % 6) as u32);
        let x0 = 1.0 + rng.jitter();
        let y0 = 1.0 + rng.jitter();
        let cell = 1.0 + (rng.next() % 4) as f64 + rng.jitter() * 0.5;
        let (x1, y1) = (x0 + cell * f64::from(nx), y0 + cell * f64::from(ny));
        let snap = |v: f64| (v * 256.0).round() / 256.0;
        let mut pts = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let mut x = x0 + cell * f64::from(i);
                let mut y = y0 + cell * f64::from(j);
                // Interior vertices move freely (≤ cell/4); boundary ones slide along the edge.
                if i > 0 && i < nx {
                    x += rng.jitter() * cell * 0.5;
                }
                if j > 0 && j < ny {
                    y += rng.jitter() * cell * 0.5;
                }
                pts.push((snap(x), snap(y)));
            }
        }
        let (x0, y0, x1, y1) = (snap(x0), snap(y0), snap(x1), snap(y1));
        let id = |i: u32, j: u32| j * (nx + 1) + i;
        let mut tris = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                // Random diagonal, random winding (culling is off).
                let pair = if rng.next() & 1 == 0 {
                    [[a, d, b], [b, d, c]]
                } else {
                    [[a, c, b], [a, d, c]]
                };
                for t in pair {
                    tris.push(if rng.next() & 1 == 0 {
                        t
                    } else {
                        [t[0], t[2], t[1]]
                    });
                }
            }
        }
        let (w, h) = (x1.ceil() as u32 + 2, y1.ceil() as u32 + 2);
        let (c, _) = overdraw(w, h, &pts, &tris);
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let want = u32::from(cx >= x0 && cx < x1 && cy >= y0 && cy < y1);
                assert_eq!(
                    c[(y * w + x) as usize],
                    want,
                    "case {case} pixel ({x},{y})\n{}",
                    ascii(&c, w)
                );
            }
        }
    }
}

/// Slow reference coverage: exact integer orientation tests and the textbook top-left rule
/// (a top edge is horizontal with the third vertex below; a left edge has the interior on
/// its +x side).
fn reference_covers(t: [(i64, i64); 3], p: (i64, i64)) -> bool {
    let cross = |a: (i64, i64), b: (i64, i64), c: (i64, i64)| {
        i128::from(b.0 - a.0) * i128::from(c.1 - a.1)
            - i128::from(b.1 - a.1) * i128::from(c.0 - a.0)
    };
    if cross(t[0], t[1], t[2]) == 0 {
        return false;
    }
    for k in 0..3 {
        let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        let side_c = cross(a, b, c).signum();
        let side_p = cross(a, b, p).signum();
        if side_p == 0 {
            let top = a.1 == b.1 && c.1 > a.1;
            let left = a.1 != b.1 && {
                // Interior on +x: at the third vertex's row, c lies right of the edge line.
                // x_edge(c.y) = a.x + (c.y − a.y)(b.x − a.x)/(b.y − a.y) < c.x
                let dy = i128::from(b.1 - a.1);
                let lhs = i128::from(a.0) * dy + i128::from(c.1 - a.1) * i128::from(b.0 - a.0);
                let rhs = i128::from(c.0) * dy;
                if dy > 0 { lhs < rhs } else { lhs > rhs }
            };
            if !(top || left) {
                return false;
            }
        } else if side_p != side_c {
            return false;
        }
    }
    true
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn coverage_matches_reference(
        c in proptest::array::uniform6(-512i64..(16 * 256 + 512)),
        axis in 0u8..3,
    ) {
        // Snap some coordinates to shared values to get horizontal/vertical edges and
        // pixel-centre hits often.
        let mut v = [(c[0], c[1]), (c[2], c[3]), (c[4], c[5])];
        match axis {
            0 => v[1].1 = v[0].1,
            1 => { v[0] = (v[0].0 / 256 * 256 + 128, v[0].1 / 256 * 256 + 128); v[2].0 = v[1].0; }
            _ => {}
        }
        let pts: Vec<(f64, f64)> =
            v.iter().map(|&(x, y)| (x as f64 / 256.0, y as f64 / 256.0)).collect();
        let (counts, _) = overdraw(16, 16, &pts, &[[0, 1, 2]]);
        for y in 0..16i64 {
            for x in 0..16i64 {
                let want = reference_covers(v, (x * 256 + 128, y * 256 + 128));
                let got = counts[(y * 16 + x) as usize];
                prop_assert_eq!(got, u32::from(want), "pixel ({}, {}) tri {:?}", x, y, v);
            }
        }
    }

    #[test]
    fn arbitrary_clip_input_never_panics(
        c in proptest::array::uniform12(prop_oneof![
            -4.0f32..4.0,
            Just(0.0f32),
            Just(f32::NAN),
            Just(1e30f32),
            Just(-1e-30f32),
        ]),
    ) {
        let vp = Viewport::new(17, 9).unwrap();
        let pos = [[c[0], c[1], c[2], c[3]], [c[4], c[5], c[6], c[7]], [c[8], c[9], c[10], c[11]]];
        let attrs = [1.0f32, 2.0, 3.0];
        let mesh = ClipMesh {
            positions: &pos,
            attributes: &attrs,
            attributes_per_vertex: 1,
            triangles: &[[0, 1, 2]],
        };
        let mut fb = Framebuffer::new(vp);
        let s = fb.draw(&mesh, &RasterOptions { cull: Cull::None, ..RasterOptions::default() }).unwrap();
        prop_assert_eq!(s.drawn + s.culled + s.outside + s.skipped, 1);
        for &d in fb.depth.as_slice() {
            prop_assert!((0.0..=1.0).contains(&d));
        }
    }
}

/// Largest |Δu|, |Δv| allowed between the rasterized and the analytic (ray–plane) mapping of
/// the grazing checkerboard; the quad spans 1 unit of u and v (measured max ≈ 1.0e-4).
/// Sources: 1/256-pixel vertex snapping and `f32` attributes/clip positions.
const UV_TOL: f64 = 5e-4;

#[test]
fn perspective_correct_checkerboard_at_grazing_angle() {
    let (w, h) = (160u32, 120u32);
    let vp = Viewport::new(w, h).unwrap();
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, 0.0),
        target: Vec3::new(0.0, -0.08, -1.0),
        up: Vec3::new(0.0, 1.0, 0.0),
        fov_y_deg: 50.0,
        near: 0.1,
        far: 100.0,
    };
    let vpm = cam.view_projection(vp.aspect()).unwrap();
    // A floor quad y = −1, x ∈ [−3, 3], z ∈ [−1.5, −40] with (u, v) ∈ [0, 1]².
    let corners = [
        (Vec3::new(-3.0, -1.0, -1.5), [0.0f32, 0.0]),
        (Vec3::new(3.0, -1.0, -1.5), [1.0, 0.0]),
        (Vec3::new(3.0, -1.0, -40.0), [1.0, 1.0]),
        (Vec3::new(-3.0, -1.0, -40.0), [0.0, 1.0]),
    ];
    let pos: Vec<[f32; 4]> = corners.iter().map(|c| vpm.transform_point(c.0)).collect();
    // 32 attributes (the maximum): u, v and 30 more linear combinations of them.
    let coef = |j: usize| -> (f32, f32) {
        match j {
            0 => (1.0, 0.0),
            1 => (0.0, 1.0),
            _ => ((j % 5) as f32 - 2.0, (j % 3) as f32 - 1.0),
        }
    };
    const NA: usize = 32;
    let attrs: Vec<f32> = corners
        .iter()
        .flat_map(|c| (0..NA).map(move |j| coef(j).0 * c.1[0] + coef(j).1 * c.1[1]))
        .collect();
    let mesh = ClipMesh {
        positions: &pos,
        attributes: &attrs,
        attributes_per_vertex: NA,
        triangles: &[[0, 1, 2], [0, 2, 3]],
    };
    let mut got = vec![None; (w * h) as usize];
    let mut depth = DepthBuffer::new(vp);
    let stats = draw(
        vp,
        &mesh,
        &RasterOptions::default(),
        Some(&mut depth),
        &mut |x: u32, y: u32, _z: f32, a: &[f32]| got[(y * w + x) as usize] = Some(a.to_vec()),
    )
    .unwrap();
    assert_eq!(stats.drawn, 2, "{stats:?}");
    // Analytic: the ray through each pixel centre in world space, intersected with y = −1.
    let view = cam.view().unwrap();
    let tan = (25.0f64).to_radians().tan();
    let aspect = f64::from(w) / f64::from(h);
    let (mut max_du, mut covered, mut inside, mut checked_parity) = (0.0f64, 0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let nx = (f64::from(x) + 0.5) / f64::from(w) * 2.0 - 1.0;
            let ny = 1.0 - (f64::from(y) + 0.5) / f64::from(h) * 2.0;
            // View-space direction, then to world with the view rotation's transpose.
            let dv = [nx * tan * aspect, ny * tan, -1.0];
            let m = view.cols;
            let dw: Vec<f64> = (0..3)
                .map(|r| (0..3).map(|c| f64::from(m[r][c]) * dv[c]).sum())
                .collect();
            let hit = (dw[1] < 0.0).then(|| {
                let t = -1.0 / dw[1];
                (dw[0] * t, dw[2] * t)
            });
            let analytic = hit.map(|(hx, hz)| ((hx + 3.0) / 6.0, (-hz - 1.5) / 38.5));
            let in_quad = analytic.is_some_and(|(u, v)| {
                let m = 0.02;
                u > m && u < 1.0 - m && v > m && v < 1.0 - m
            });
            if in_quad {
                inside += 1;
            }
            match (&got[(y * w + x) as usize], analytic) {
                (Some(a), Some((au, av))) => {
                    covered += 1;
                    let (u, v) = (f64::from(a[0]), f64::from(a[1]));
                    let d = (u - au).abs().max((v - av).abs());
                    max_du = max_du.max(d);
                    assert!(
                        d <= UV_TOL,
                        "pixel ({x},{y}): raster ({u},{v}) analytic ({au},{av}) diff {d:e}"
                    );
                    for (j, &aj) in a.iter().enumerate() {
                        let (cu, cv) = coef(j);
                        let want = f64::from(cu) * au + f64::from(cv) * av;
                        let tol = UV_TOL * f64::from(cu.abs() + cv.abs());
                        let dj = (f64::from(aj) - want).abs();
                        assert!(
                            dj <= tol,
                            "pixel ({x},{y}) attribute {j}: diff {dj:e} > {tol:e}"
                        );
                    }
                    // The 8×8 checkerboard colour agrees wherever the analytic point is
                    // farther than the tolerance from a square boundary.
                    let far = |t: f64| {
                        let f = t * 8.0 - (t * 8.0).floor();
                        f.min(1.0 - f) > 8.0 * UV_TOL
                    };
                    if far(au) && far(av) {
                        checked_parity += 1;
                        let parity =
                            |u: f64, v: f64| ((u * 8.0).floor() + (v * 8.0).floor()) as i64 & 1;
                        assert_eq!(parity(u, v), parity(au, av), "checker colour at ({x},{y})");
                    }
                }
                (None, _) => assert!(!in_quad, "pixel ({x},{y}) inside the quad not covered"),
                (Some(_), None) => panic!("pixel ({x},{y}) covered above the horizon"),
            }
        }
    }
    assert!(
        covered > 3000 && inside > 3000 && checked_parity > 2000,
        "covered {covered} inside {inside} parity-checked {checked_parity}"
    );
    println!("max |Δuv| = {max_du:e} over {covered} pixels (tolerance {UV_TOL:e})");
}

#[test]
fn near_plane_crossing_triangle_shows_its_visible_part() {
    let (w, h) = (64u32, 48u32);
    let vp = Viewport::new(w, h).unwrap();
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, 0.0),
        target: Vec3::new(0.0, 0.0, -1.0),
        up: Vec3::new(0.0, 1.0, 0.0),
        fov_y_deg: 60.0,
        near: 0.5,
        far: 50.0,
    };
    let vpm = cam.view_projection(vp.aspect()).unwrap();
    // A floor triangle with two vertices behind the eye: only its far part is visible.
    let tri = [
        Vec3::new(-4.0, -1.0, 3.0),
        Vec3::new(4.0, -1.0, 3.0),
        Vec3::new(0.5, -1.0, -10.0),
    ];
    let pos: Vec<[f32; 4]> = tri.iter().map(|&p| vpm.transform_point(p)).collect();
    for order in [[0u32, 1, 2], [0, 2, 1]] {
        let mesh = ClipMesh {
            positions: &pos,
            attributes: &[],
            attributes_per_vertex: 0,
            triangles: &[order],
        };
        let mut cov = vec![false; (w * h) as usize];
        let opts = RasterOptions {
            cull: Cull::None,
            ..RasterOptions::default()
        };
        let mut depth = DepthBuffer::new(vp);
        let stats = draw(
            vp,
            &mesh,
            &opts,
            Some(&mut depth),
            &mut |x: u32, y: u32, _z: f32, _a: &[f32]| {
                cov[(y * w + x) as usize] = true;
            },
        )
        .unwrap();
        assert_eq!((stats.drawn, stats.clipped), (1, 1), "{stats:?}");
        // Analytic coverage: the ray hits the triangle at view depth ≥ near. Pixels within a
        // margin of the boundary (in the triangle's barycentrics or in depth) are not judged.
        let tan = (30.0f64).to_radians().tan();
        let aspect = f64::from(w) / f64::from(h);
        let (mut judged, mut hits) = (0, 0);
        for y in 0..h {
            for x in 0..w {
                let nx = (f64::from(x) + 0.5) / f64::from(w) * 2.0 - 1.0;
                let ny = 1.0 - (f64::from(y) + 0.5) / f64::from(h) * 2.0;
                let d = [nx * tan * aspect, ny * tan, -1.0];
                let want = if d[1] >= 0.0 {
                    Some(false)
                } else {
                    let t = -1.0 / d[1];
                    let (hx, hz) = (d[0] * t, d[2] * t);
                    // Barycentrics in the xz plane.
                    let p = |v: Vec3| (f64::from(v.x), f64::from(v.z));
                    let (a, b, c) = (p(tri[0]), p(tri[1]), p(tri[2]));
                    let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
                    let l = |p0: (f64, f64), p1: (f64, f64)| {
                        ((p1.0 - p0.0) * (hz - p0.1) - (p1.1 - p0.1) * (hx - p0.0)) / area
                    };
                    let bc = [l(b, c), l(c, a), l(a, b)];
                    let m = 0.01;
                    let depth_v = -hz;
                    if bc.iter().all(|&x| x > m) && depth_v > 0.5 * 1.02 {
                        Some(true)
                    } else if bc.iter().any(|&x| x < -m) || depth_v < 0.5 * 0.98 {
                        Some(false)
                    } else {
                        None
                    }
                };
                if let Some(want) = want {
                    judged += 1;
                    hits += u32::from(want);
                    assert_eq!(cov[(y * w + x) as usize], want, "pixel ({x},{y})");
                }
            }
        }
        assert!(hits > 200 && judged > 2500, "hits {hits} judged {judged}");
    }
}

fn bunny_frame(scissor: Option<Rect>, fb: &mut Framebuffer) -> RasterStats {
    let mesh = Mesh::bunny();
    let vp = fb.viewport();
    let cam = Camera::frame_mesh(&mesh, 40.0, vp.aspect()).unwrap();
    let model = Mat4::from_mat3(&shlight_raster::core_sh::vec::Mat3::rotation_y(0.6));
    let m = cam.view_projection(vp.aspect()).unwrap().mul(&model);
    let pos: Vec<[f32; 4]> = mesh
        .positions()
        .iter()
        .map(|&p| m.transform_point(p))
        .collect();
    let attrs: Vec<f32> = mesh
        .normals()
        .iter()
        .flat_map(|n| [n.x * 0.5 + 0.5, n.y * 0.5 + 0.5, n.z * 0.5 + 0.5])
        .collect();
    let cm = ClipMesh {
        positions: &pos,
        attributes: &attrs,
        attributes_per_vertex: 3,
        triangles: mesh.triangles(),
    };
    fb.draw(
        &cm,
        &RasterOptions {
            scissor,
            ..RasterOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn four_bands_equal_one_pass_bit_for_bit() {
    let vp = Viewport::new(203, 157).unwrap();
    let mut one = Framebuffer::new(vp);
    let s = bunny_frame(None, &mut one);
    assert!(s.drawn > 1000 && s.culled > 1000, "{s:?}");
    let covered = one.depth.as_slice().iter().filter(|&&d| d < 1.0).count();
    assert!(covered > 5000, "bunny covers {covered} pixels");
    let mut banded = Framebuffer::new(vp);
    let cuts = [0, 37, 80, 81, 157];
    for b in cuts.windows(2) {
        bunny_frame(
            Some(Rect {
                x0: 0,
                x1: 203,
                y0: b[0],
                y1: b[1],
            }),
            &mut banded,
        );
    }
    let bits = |f: &Framebuffer| -> Vec<u32> {
        f.color()
            .iter()
            .flatten()
            .chain(f.depth.as_slice())
            .map(|v| v.to_bits())
            .collect()
    };
    assert!(bits(&one) == bits(&banded), "banded render differs");
    // 2×2 tiles as well.
    let mut tiled = Framebuffer::new(vp);
    for (x0, x1) in [(0, 101), (101, 203)] {
        for (y0, y1) in [(0, 70), (70, 157)] {
            bunny_frame(Some(Rect { x0, x1, y0, y1 }), &mut tiled);
        }
    }
    assert!(bits(&one) == bits(&tiled), "tiled render differs");
}

#[test]
fn default_framing_fits_the_bounding_sphere() {
    let mesh = Mesh::bunny();
    for aspect in [0.5f32, 1.0, 2.0] {
        let cam = Camera::frame_mesh(&mesh, 45.0, aspect).unwrap();
        let m = cam.view_projection(aspect).unwrap();
        for &p in mesh.positions() {
            let c = m.transform_point(p);
            assert!(c[3] > 0.0);
            for k in 0..3 {
                let ndc = c[k] / c[3];
                let lo = if k == 2 { 0.0 } else { -1.0 };
                assert!((lo..=1.0).contains(&ndc), "aspect {aspect} ndc {ndc}");
            }
        }
    }
}

#[test]
fn bad_inputs_give_typed_errors_or_skips() {
    assert_eq!(Viewport::new(0, 5), Err(RasterError::ZeroSize));
    assert_eq!(Viewport::new(5, 0), Err(RasterError::ZeroSize));
    assert_eq!(Viewport::new(20_000, 5), Err(RasterError::TooLarge));
    assert_eq!(Viewport::new(16_384, 16_384), Err(RasterError::TooLarge));
    let good = Camera {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::new(0.0, 1.0, 0.0),
        fov_y_deg: 45.0,
        near: 0.1,
        far: 10.0,
    };
    assert!(good.view_projection(1.0).is_ok());
    let with = |f: &dyn Fn(&mut Camera)| {
        let mut c = good;
        f(&mut c);
        c.view_projection(1.5).err()
    };
    assert_eq!(
        with(&|c| c.target = c.eye),
        Some(CameraError::EyeEqualsTarget)
    );
    assert_eq!(
        with(&|c| c.up = Vec3::new(0.0, 0.0, -2.0)),
        Some(CameraError::UpParallelToView)
    );
    assert_eq!(
        with(&|c| c.up = Vec3::new(0.0, 0.0, 0.0)),
        Some(CameraError::UpParallelToView)
    );
    assert_eq!(with(&|c| c.fov_y_deg = 0.0), Some(CameraError::FieldOfView));
    assert_eq!(
        with(&|c| c.fov_y_deg = 180.0),
        Some(CameraError::FieldOfView)
    );
    assert_eq!(
        with(&|c| c.fov_y_deg = -10.0),
        Some(CameraError::FieldOfView)
    );
    assert_eq!(
        with(&|c| c.fov_y_deg = f32::NAN),
        Some(CameraError::NonFinite)
    );
    assert_eq!(
        with(&|c| c.eye.x = f32::INFINITY),
        Some(CameraError::NonFinite)
    );
    assert_eq!(with(&|c| c.near = 0.0), Some(CameraError::ClipPlanes));
    assert_eq!(with(&|c| c.far = 0.05), Some(CameraError::ClipPlanes));
    assert_eq!(good.projection(0.0).err(), Some(CameraError::Aspect));
    assert_eq!(good.projection(f32::NAN).err(), Some(CameraError::Aspect));
    let z = Vec3::new(0.0, 0.0, 0.0);
    assert_eq!(
        Camera::framing(z, f32::NAN, Vec3::new(0.0, 0.0, 1.0), good.up, 45.0, 1.0).err(),
        Some(CameraError::NonFinite)
    );
    assert_eq!(
        Camera::framing(z, 1.0, z, good.up, 45.0, 1.0).err(),
        Some(CameraError::EyeEqualsTarget)
    );
    assert_eq!(
        Camera::framing(z, 1.0, Vec3::new(0.0, 0.0, 1.0), good.up, 180.0, 1.0).err(),
        Some(CameraError::FieldOfView)
    );

    // NaN vertices and out-of-range indices: skipped and counted, the rest is drawn.
    let vp = Viewport::new(8, 8).unwrap();
    let pos = [
        [-1.0f32, -1.0, 0.5, 1.0],
        [1.0, -1.0, 0.5, 1.0],
        [1.0, 1.0, 0.5, 1.0],
        [f32::NAN, 0.0, 0.5, 1.0],
    ];
    let mesh = ClipMesh {
        positions: &pos,
        attributes: &[0.0; 4],
        attributes_per_vertex: 1,
        triangles: &[[0, 1, 2], [0, 1, 3], [0, 1, 9]],
    };
    let mut fb = Framebuffer::new(vp);
    let s = fb.draw(&mesh, &RasterOptions::default()).unwrap();
    assert_eq!((s.drawn, s.skipped), (1, 2), "{s:?}");
    // Bad setups.
    let bad = ClipMesh {
        attributes: &[0.0; 3],
        ..mesh
    };
    assert_eq!(
        fb.draw(&bad, &RasterOptions::default()),
        Err(RasterError::Attributes)
    );
    let many = vec![0.0f32; 4 * 33];
    let bad = ClipMesh {
        attributes: &many,
        attributes_per_vertex: 33,
        ..mesh
    };
    assert_eq!(
        fb.draw(&bad, &RasterOptions::default()),
        Err(RasterError::Attributes)
    );
    let mut sink = |_: u32, _: u32, _: f32, _: &[f32]| {};
    assert_eq!(
        draw(vp, &mesh, &RasterOptions::default(), None, &mut sink),
        Err(RasterError::BufferSize)
    );
    let mut other = DepthBuffer::new(Viewport::new(4, 8).unwrap());
    assert_eq!(
        draw(
            vp,
            &mesh,
            &RasterOptions::default(),
            Some(&mut other),
            &mut sink
        ),
        Err(RasterError::BufferSize)
    );
    // Culling: the CCW (front-facing) triangle is culled with Cull::Front.
    let s = fb
        .draw(
            &mesh,
            &RasterOptions {
                cull: Cull::Front,
                ..RasterOptions::default()
            },
        )
        .unwrap();
    assert_eq!((s.drawn, s.culled), (0, 1), "{s:?}");
}

#[test]
fn depth_test_keeps_the_nearest() {
    let vp = Viewport::new(4, 4).unwrap();
    let quad = |z: f32| {
        [
            [-1.0f32, -1.0, z, 1.0],
            [1.0, -1.0, z, 1.0],
            [1.0, 1.0, z, 1.0],
            [-1.0, 1.0, z, 1.0],
        ]
    };
    let mut pos = quad(0.7).to_vec();
    pos.extend(quad(0.3));
    let attrs = [[1.0f32, 0.0, 0.0]; 4]
        .iter()
        .chain(&[[0.0f32, 1.0, 0.0]; 4])
        .flatten()
        .copied()
        .collect::<Vec<_>>();
    // Near quad first, then far: the far one must not overwrite.
    let mesh = ClipMesh {
        positions: &pos,
        attributes: &attrs,
        attributes_per_vertex: 3,
        triangles: &[[4, 5, 6], [4, 6, 7], [0, 1, 2], [0, 2, 3]],
    };
    let mut fb = Framebuffer::new(vp);
    fb.draw(&mesh, &RasterOptions::default()).unwrap();
    assert!(fb.color().iter().all(|&c| c == [0.0, 1.0, 0.0]));
    assert!(fb.depth.as_slice().iter().all(|&d| (d - 0.3).abs() < 1e-6));
}

/// Matrix/camera identities are exact up to a few `f32` ulps of the magnitudes involved.
const MAT_TOL: f32 = 1e-5;

fn close4(a: [f32; 4], b: [f32; 4], tol: f32) {
    let d = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(d <= tol, "{a:?} vs {b:?}: diff {d:e} > {tol:e}");
}

#[test]
fn matrices_compose_as_column_vectors() {
    let t = Mat4::translation(Vec3::new(1.0, -2.0, 3.0));
    let s = Mat4::scale(2.0);
    let r = Mat4::from_mat3(&shlight_raster::core_sh::vec::Mat3::rotation_z(
        core::f32::consts::FRAC_PI_2,
    ));
    let p = Vec3::new(1.0, 0.5, -1.0);
    // t · s applies the scale first.
    close4(t.mul(&s).transform_point(p), [3.0, -1.0, 1.0, 1.0], MAT_TOL);
    // A quarter turn about z takes +x to +y.
    close4(
        r.transform_point(Vec3::new(1.0, 0.0, 0.0)),
        [0.0, 1.0, 0.0, 1.0],
        MAT_TOL,
    );
    close4(
        Mat4::IDENTITY.mul(&t).transform_point(p),
        t.transform_point(p),
        0.0,
    );
}

#[test]
fn view_and_projection_map_the_frustum() {
    let cam = Camera {
        eye: Vec3::new(1.0, 2.0, 3.0),
        target: Vec3::new(1.0, 2.0, -7.0),
        up: Vec3::new(0.3, 1.0, 0.0),
        fov_y_deg: 90.0,
        near: 0.5,
        far: 20.0,
    };
    let view = cam.view().unwrap();
    close4(view.transform_point(cam.eye), [0.0, 0.0, 0.0, 1.0], MAT_TOL);
    close4(
        view.transform_point(cam.target),
        [0.0, 0.0, -10.0, 1.0],
        1e-4,
    );
    let m = cam.view_projection(2.0).unwrap();
    let ndc = |p: Vec3| {
        let c = m.transform_point(p);
        [c[0] / c[3], c[1] / c[3], c[2] / c[3], 1.0]
    };
    // Near and far on the axis → depth 0 and 1; the frustum's corner at the near plane.
    close4(ndc(Vec3::new(1.0, 2.0, 2.5)), [0.0, 0.0, 0.0, 1.0], MAT_TOL);
    close4(
        ndc(Vec3::new(1.0, 2.0, -17.0)),
        [0.0, 0.0, 1.0, 1.0],
        MAT_TOL,
    );
    // fov 90°: at distance 10 the half height is 10, half width 20 (aspect 2); up is tilted,
    // so test through the view matrix's own axes.
    let inv_rot = |v: [f32; 3]| {
        let c = view.cols;
        Vec3::new(
            c[0][0] * v[0] + c[0][1] * v[1] + c[0][2] * v[2],
            c[1][0] * v[0] + c[1][1] * v[1] + c[1][2] * v[2],
            c[2][0] * v[0] + c[2][1] * v[1] + c[2][2] * v[2],
        )
    };
    let corner = cam.eye + inv_rot([20.0, 10.0, -10.0]);
    let n = ndc(corner);
    close4([n[0], n[1], 0.0, 1.0], [1.0, 1.0, 0.0, 1.0], 1e-4);
}

#[test]
fn guard_band_clipped_giant_quad_covers_the_screen_once() {
    // A quad 10^6 times the image, split in two: guard-band clipping must keep both halves
    // and their shared diagonal watertight.
    let (w, h) = (37u32, 23u32);
    let big = 1.0e6f64;
    // The shared diagonal 1–3 is the line x + y = 11.3, crossing the image.
    let pts = [
        (-big, -big * 0.7),
        (big, -big + 11.3),
        (big * 0.9, big),
        (-big, big + 11.3),
    ];
    let (c, s) = overdraw(w, h, &pts, &[[0, 3, 1], [1, 3, 2]]);
    assert_eq!(s.clipped, 2, "{s:?}");
    assert!(c.iter().all(|&n| n == 1), "{}", ascii(&c, w));
}

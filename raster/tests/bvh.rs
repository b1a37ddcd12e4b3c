//! Ray casting: the BVH against the brute-force reference, watertightness, self-intersection
//! (no acne, no leaks), scale invariance, barycentrics, bad input, determinism of the build.
//!
//! Tests on the dragons in `../shared/data` are `#[ignore]`d (CI runs them with `--ignored`).

mod common;

use common::data_dir;
use shlight_core::sampling::{Pcg32, cosine_hemisphere, uniform_sphere};
use shlight_raster::bvh::{Bvh, BvhOptions};
use shlight_raster::ray::{BruteForce, Hit, Ray, RayCaster, SPAWN_OFFSET, spawn_ray};
use shlight_raster::{BuildOptions, Mesh, MeshData, Vec3};

/// Two casters that run the same triangle test report the same `t` for the same triangle bit
/// for bit; when they report different triangles (an exact or near tie: a shared edge or
/// coincident triangles) the `t`s agree to this, relative.
const TIE_T_TOL: f32 = 1e-6;

/// Hit points of the same ray on the bunny and on the bunny scaled by 1e-3 or 1e3 (positions
/// rounded differently) agree to this fraction of the mesh scale plus the hit distance.
const SCALED_HIT_TOL: f32 = 1e-4;

/// The hit point `origin + t dir` and the barycentric point agree to this fraction of the
/// distance from the origin plus the mesh scale (a few `f32` ulps of each).
const BARY_TOL: f32 = 1e-5;

fn rng(seed: u64) -> Pcg32 {
    Pcg32::from_seed(seed)
}

fn uniform(r: &mut Pcg32, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * r.next_f32()
}

fn sphere_dir(r: &mut Pcg32) -> Vec3 {
    uniform_sphere(r.next_f32(), r.next_f32())
}

/// An orthonormal frame `(t, b)` completing the unit normal `n`.
fn frame(n: Vec3) -> (Vec3, Vec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        Vec3::new(b, s + n.y * n.y * a, -n.y),
    )
}

fn lerp3(a: Vec3, b: Vec3, c: Vec3, u: f32, v: f32) -> Vec3 {
    a * (1.0 - u - v) + b * u + c * v
}

/// A random point of a random triangle of `mesh`.
fn surface_point(mesh: &Mesh, r: &mut Pcg32) -> Vec3 {
    let t = (r.next_u32() as usize) % mesh.triangle_count();
    let [a, b, c] = mesh.triangle_positions(t).unwrap();
    let (mut u, mut v) = (r.next_f32(), r.next_f32());
    if u + v > 1.0 {
        (u, v) = (1.0 - u, 1.0 - v);
    }
    lerp3(a, b, c, u, v)
}

/// A mix of rays for `mesh`: random origins in (twice) the box with random directions, rays
/// aimed at random surface points, and random finite segments.
fn random_rays(mesh: &Mesh, n: usize, seed: u64) -> Vec<Ray> {
    let b = mesh.bounds();
    let c = b.center();
    let h = (b.max - b.min) * 1.0;
    let mut r = rng(seed);
    (0..n)
        .map(|i| {
            let o = Vec3::new(
                c.x + h.x * uniform(&mut r, -1.0, 1.0),
                c.y + h.y * uniform(&mut r, -1.0, 1.0),
                c.z + h.z * uniform(&mut r, -1.0, 1.0),
            );
            let mut ray = match i % 3 {
                0 => Ray::new(o, sphere_dir(&mut r)),
                _ => Ray::new(o, surface_point(mesh, &mut r) - o),
            };
            if i % 4 == 1 {
                ray.t_max = uniform(&mut r, 0.2, 1.5);
            }
            if i % 5 == 2 {
                ray.t_min = uniform(&mut r, 0.0, 0.8);
            }
            ray
        })
        .collect()
}

/// Asserts that `a` and `b` answer every ray alike; returns (occluded, hits) counts.
fn assert_same(
    a: &impl RayCaster,
    b: &impl RayCaster,
    rays: &[Ray],
    label: &str,
) -> (usize, usize) {
    let (mut occ, mut hits) = (0, 0);
    for ray in rays {
        let (oa, ob) = (a.occluded(ray), b.occluded(ray));
        assert_eq!(oa, ob, "{label}: occlusion differs for {ray:?}");
        occ += usize::from(oa);
        match (a.closest_hit(ray), b.closest_hit(ray)) {
            (None, None) => {}
            (Some(x), Some(y)) => {
                hits += 1;
                if x.triangle == y.triangle {
                    assert_eq!(x, y, "{label}: same triangle, different hit for {ray:?}");
                } else {
                    let d = (x.t - y.t).abs();
                    assert!(
                        d <= TIE_T_TOL * y.t.abs(),
                        "{label}: triangles {} vs {}, t {} vs {} (diff {d}) for {ray:?}",
                        x.triangle,
                        y.triangle,
                        x.t,
                        y.t
                    );
                }
            }
            (x, y) => panic!("{label}: closest hit {x:?} vs {y:?} for {ray:?}"),
        }
        assert_eq!(
            oa,
            a.closest_hit(ray).is_some(),
            "{label}: occluded disagrees with closest_hit for {ray:?}"
        );
    }
    (occ, hits)
}

/// A UV sphere of radius `r` about `c`: poles and `rings − 1` rings of `segs` vertices,
/// counter-clockwise seen from outside.
fn uv_sphere(rings: u32, segs: u32, c: Vec3, r: f32) -> Mesh {
    let mut p = vec![c + Vec3::Z * r];
    for i in 1..rings {
        let th = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..segs {
            let ph = 2.0 * std::f32::consts::PI * j as f32 / segs as f32;
            p.push(c + Vec3::from_spherical(th, ph) * r);
        }
    }
    p.push(c - Vec3::Z * r);
    let south = p.len() as u32 - 1;
    let at = |i: u32, j: u32| 1 + (i - 1) * segs + j % segs;
    let mut t = Vec::new();
    for j in 0..segs {
        t.push([0, at(1, j), at(1, j + 1)]);
        t.push([south, at(rings - 1, j + 1), at(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..segs {
            let (a, b, c2, d) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
            t.push([a, c2, d]);
            t.push([a, d, b]);
        }
    }
    let m = Mesh::new(p, t).unwrap();
    assert!(m.signed_volume() > 0.0, "sphere winding");
    m
}

/// The cube `[-1, 1]³` with each face an `k × k` grid of split quads, welded.
fn grid_cube(k: u32) -> Mesh {
    let mut data = MeshData::default();
    // (normal axis, sign): face spanned by the two other axes, wound outward.
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let base = data.positions.len() as u32;
            let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..=k {
                for j in 0..=k {
                    let mut c = [0.0f32; 3];
                    c[axis] = sign;
                    c[ua] = -1.0 + 2.0 * i as f32 / k as f32;
                    c[va] = -1.0 + 2.0 * j as f32 / k as f32;
                    data.positions.push(Vec3::from(c));
                }
            }
            let at = |i: u32, j: u32| base + i * (k + 1) + j;
            for i in 0..k {
                for j in 0..k {
                    let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
                    // (ua × va) = +axis: counter-clockwise in (u, v) faces +axis.
                    if sign > 0.0 {
                        data.triangles.extend([[a, b, d], [a, d, c]]);
                    } else {
                        data.triangles.extend([[a, d, b], [a, c, d]]);
                    }
                }
            }
        }
    }
    let (m, report) = Mesh::from_data(data, &BuildOptions::WELDED).unwrap();
    assert_eq!(report.dropped_triangles(), 0);
    assert_eq!(
        m.vertex_count() as u32,
        6 * (k - 1) * (k - 1) + 12 * (k - 1) + 8
    );
    assert!(m.signed_volume() > 0.0, "cube winding");
    m
}

/// The plane z = 0 over `[0, n]²`, grid vertices jittered in x and y, alternating diagonals.
fn jittered_plane(n: u32, seed: u64) -> Mesh {
    let mut r = rng(seed);
    let mut p = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let inner = i > 0 && i < n && j > 0 && j < n;
            let jit = |r: &mut Pcg32| if inner { uniform(r, -0.3, 0.3) } else { 0.0 };
            p.push(Vec3::new(
                i as f32 + jit(&mut r),
                j as f32 + jit(&mut r),
                0.0,
            ));
        }
    }
    let at = |i: u32, j: u32| i * (n + 1) + j;
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            if (i + j) % 2 == 0 {
                t.extend([[a, b, d], [a, d, c]]);
            } else {
                t.extend([[a, b, c], [b, d, c]]);
            }
        }
    }
    Mesh::new(p, t).unwrap()
}

fn scaled(mesh: &Mesh, s: f32) -> Mesh {
    let mut data = mesh.clone().into_data();
    for p in &mut data.positions {
        *p = *p * s;
    }
    Mesh::from_data(data, &BuildOptions::DEFAULT).unwrap().0
}

#[test]
fn bvh_matches_brute_force_on_the_bunny() {
    let bunny = Mesh::bunny();
    let bf = BruteForce::new(&bunny);
    let rays = random_rays(&bunny, 4_000, 1);
    for options in [
        BvhOptions::DEFAULT,
        BvhOptions {
            max_leaf_size: 1,
            ..BvhOptions::DEFAULT
        },
        BvhOptions {
            max_leaf_size: 16,
            traversal_cost: 0.0,
        },
    ] {
        let bvh = Bvh::with_options(&bunny, &options);
        assert_eq!(bvh.triangle_count(), bunny.triangle_count());
        let (occ, hits) = assert_same(&bvh, &bf, &rays, &format!("bunny {options:?}"));
        // The mix really exercises both outcomes.
        assert!(occ > 1_000 && occ < 3_500, "occluded {occ}, hits {hits}");
    }
    // Hemisphere rays off the surface, as the transfer precompute casts them.
    let bvh = Bvh::new(&bunny);
    let mut r = rng(2);
    let rays: Vec<Ray> = bunny
        .positions()
        .iter()
        .zip(bunny.normals())
        .map(|(&p, &n)| {
            let (t, b) = frame(n);
            let l = cosine_hemisphere(r.next_f32(), r.next_f32());
            spawn_ray(p, n, t * l.x + b * l.y + n * l.z, bvh.offset_scale())
        })
        .collect();
    assert_same(&bvh, &bf, &rays, "bunny hemisphere rays");
}

#[test]
fn bvh_matches_brute_force_on_random_soups() {
    let mut r = rng(3);
    for soup in 0..40 {
        let n = 1 + (r.next_u32() % 300) as usize;
        let mut data = MeshData::default();
        for _ in 0..n {
            let c = Vec3::new(
                uniform(&mut r, -1.0, 1.0),
                uniform(&mut r, -1.0, 1.0),
                uniform(&mut r, -1.0, 1.0),
            );
            // Sizes from tiny to box-spanning; some axis-aligned and some slivers.
            let size = 10f32.powf(uniform(&mut r, -3.0, 0.3));
            let base = data.positions.len() as u32;
            for k in 0..3 {
                let mut d = sphere_dir(&mut r) * size;
                if soup % 4 == 1 {
                    d.z = 0.0;
                }
                if soup % 4 == 2 && k == 2 {
                    d = (data.positions[base as usize + 1] - c) * 0.5
                        + sphere_dir(&mut r) * size * 1e-3;
                }
                data.positions.push(c + d);
            }
            data.triangles.push([base, base + 1, base + 2]);
        }
        let mesh = Mesh::from_data(data, &BuildOptions::DEFAULT).unwrap().0;
        let bf = BruteForce::new(&mesh);
        let rays = random_rays(&mesh, 400, 100 + soup);
        for leaf in [1, 4, 16] {
            let options = BvhOptions {
                max_leaf_size: leaf,
                ..BvhOptions::DEFAULT
            };
            let bvh = Bvh::with_options(&mesh, &options);
            assert_same(
                &bvh,
                &bf,
                &rays,
                &format!("soup {soup} ({n} triangles), leaf {leaf}"),
            );
        }
    }
}

/// Rays from random origins (above and below) aimed exactly at every vertex and at points on
/// every edge of a jittered plane: none may slip through.
#[test]
fn watertight_on_shared_edges_and_vertices_of_a_plane() {
    let plane = jittered_plane(24, 4);
    let bvh = Bvh::new(&plane);
    let bf = BruteForce::new(&plane);
    let mut r = rng(5);
    let mut targets: Vec<Vec3> = plane.positions().to_vec();
    for t in plane.triangles() {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (a, b) = (plane.positions()[a as usize], plane.positions()[b as usize]);
            targets.push(a + (b - a) * 0.5);
            targets.push(a + (b - a) * r.next_f32());
        }
    }
    let (mut rays, mut misses) = (0, 0);
    for &p in &targets {
        // Stay inside the plane's extent: the border vertices' outer sides are open.
        if p.x <= 0.0 || p.y <= 0.0 || p.x >= 24.0 || p.y >= 24.0 {
            continue;
        }
        for k in 0..4 {
            let o = Vec3::new(
                uniform(&mut r, -30.0, 54.0),
                uniform(&mut r, -30.0, 54.0),
                if k % 2 == 0 { 1.0 } else { -1.0 } * uniform(&mut r, 0.01, 40.0),
            );
            let ray = Ray::new(o, p - o);
            rays += 1;
            for caster in [&bvh as &dyn RayCaster, &bf] {
                misses += usize::from(caster.closest_hit(&ray).is_none());
                misses += usize::from(!caster.occluded(&ray));
            }
        }
    }
    assert!(rays > 10_000, "{rays} rays");
    assert_eq!(
        misses, 0,
        "{misses} misses among {rays} rays at edges and vertices"
    );
}

/// Rays from inside a closed sphere, and from outside aimed at its vertices and edges, always
/// hit it.
#[test]
fn watertight_on_a_closed_sphere() {
    let c = Vec3::new(0.3, -0.2, 0.1);
    let sphere = uv_sphere(40, 80, c, 2.0);
    let bvh = Bvh::new(&sphere);
    let mut r = rng(6);
    let mut misses = 0;
    let mut rays = 0;
    let mut targets: Vec<Vec3> = sphere.positions().to_vec();
    for t in sphere.triangles().iter().step_by(3) {
        let (a, b) = (
            sphere.positions()[t[0] as usize],
            sphere.positions()[t[1] as usize],
        );
        targets.push(a + (b - a) * r.next_f32());
    }
    for &p in &targets {
        // From the centre, from a random interior point, and from outside.
        let inner = c + sphere_dir(&mut r) * uniform(&mut r, 0.0, 1.8);
        let outer = c + sphere_dir(&mut r) * uniform(&mut r, 2.5, 50.0);
        for o in [c, inner] {
            let ray = Ray::new(o, p - o);
            rays += 1;
            misses += usize::from(bvh.closest_hit(&ray).is_none());
            // Continue past the target: the ray must still be stopped by the surface.
            let beyond = Ray::new(o, (p - o) * 3.0);
            misses += usize::from(!bvh.occluded(&beyond));
        }
        // Clearly entering (a ray grazing a convex vertex may pass just outside it).
        let to = (p - outer).try_normalize().unwrap();
        if to.dot((p - c) * 0.5) < -0.2 {
            let ray = Ray::new(outer, p - outer);
            rays += 1;
            misses += usize::from(bvh.closest_hit(&ray).is_none());
        }
    }
    // Random directions from inside points.
    for _ in 0..20_000 {
        let o = c + sphere_dir(&mut r) * uniform(&mut r, 0.0, 1.95);
        rays += 1;
        misses += usize::from(!bvh.occluded(&Ray::new(o, sphere_dir(&mut r))));
    }
    assert_eq!(misses, 0, "{misses} leaks among {rays} rays");
}

/// The same mesh scaled by a power of two gives bit-identical answers (t scaled exactly);
/// scaled by 1e-3 or 1e3 (not exact in binary) the same answers up to the rounding of the
/// scaled input, which flips no ray here.
#[test]
fn answers_are_scale_invariant() {
    let bunny = Mesh::bunny();
    let base = Bvh::new(&bunny);
    let rays = |m: &Mesh, bvh: &Bvh, s: f32| -> Vec<Ray> {
        let mut r = rng(7);
        let mut out = Vec::new();
        for (&p, &n) in m.positions().iter().zip(m.normals()) {
            let (t, b) = frame(n);
            for _ in 0..4 {
                let l = cosine_hemisphere(r.next_f32(), r.next_f32());
                out.push(spawn_ray(
                    p,
                    n,
                    t * l.x + b * l.y + n * l.z,
                    bvh.offset_scale(),
                ));
            }
            // And one into the surface.
            out.push(spawn_ray(p, n, -n, bvh.offset_scale()));
        }
        // Rays from outside, in scaled units.
        for _ in 0..2_000 {
            let o = sphere_dir(&mut r) * 20.0 * s;
            out.push(Ray::new(o, surface_point(m, &mut r) - o));
        }
        out
    };
    let base_rays = rays(&bunny, &base, 1.0);
    let base_occ: Vec<bool> = base_rays.iter().map(|r| base.occluded(r)).collect();
    let base_hit: Vec<Option<Hit>> = base_rays.iter().map(|r| base.closest_hit(r)).collect();
    assert!(base_occ.iter().filter(|&&o| o).count() > base_rays.len() / 4);
    for s in [1.0 / 1024.0, 1024.0, 1e-3, 1e3] {
        let m = scaled(&bunny, s);
        let bvh = Bvh::new(&m);
        let exact = s.log2().fract() == 0.0;
        if exact {
            assert_eq!(bvh.offset_scale(), base.offset_scale() * s);
        }
        let scaled_rays = rays(&m, &bvh, s);
        let mut flips = 0;
        // Spawned rays keep their (unit) directions, so t scales; aimed rays scale dir.
        let spawned = 5 * m.vertex_count();
        for (i, ray) in scaled_rays.iter().enumerate() {
            let occ = bvh.occluded(ray);
            flips += usize::from(occ != base_occ[i]);
            let hit = bvh.closest_hit(ray);
            let ts = if i < spawned { s } else { 1.0 };
            if exact {
                let want = base_hit[i].map(|h| Hit { t: h.t * ts, ..h });
                assert_eq!(hit, want, "scale {s}: ray {i} {ray:?}");
            } else if let (Some(h), Some(w)) = (hit, base_hit[i])
                && h.triangle == w.triangle
            {
                // Hit points agree to the rounding of the scaled positions (magnified at
                // grazing incidence).
                let d = (ray.at(h.t) - ray.at(w.t * ts)).length();
                let allowed = SCALED_HIT_TOL * (bvh.offset_scale() + (ray.dir * h.t).length());
                assert!(
                    d <= allowed,
                    "scale {s}: ray {i} hit points {d} apart > {allowed}"
                );
            }
        }
        assert_eq!(
            flips,
            0,
            "scale {s}: {flips} of {} rays changed occlusion",
            scaled_rays.len()
        );
    }
}

#[test]
fn barycentrics_reconstruct_the_hit_point() {
    let bunny = Mesh::bunny();
    let bvh = Bvh::new(&bunny);
    let scale = bvh.offset_scale();
    let mut worst = 0.0f32;
    let mut hits = 0;
    for ray in random_rays(&bunny, 3_000, 8) {
        let Some(h) = bvh.closest_hit(&ray) else {
            continue;
        };
        hits += 1;
        let [a, b, c] = bunny.triangle_positions(h.triangle as usize).unwrap();
        let w = 1.0 - h.u - h.v;
        for x in [h.u, h.v, w] {
            assert!(
                (-1e-6..=1.0 + 1e-6).contains(&x),
                "barycentric {x} in {h:?}"
            );
        }
        let d = (ray.at(h.t) - lerp3(a, b, c, h.u, h.v)).length();
        let allowed = BARY_TOL * ((ray.dir * h.t).length() + scale);
        worst = worst.max(d / allowed);
        assert!(
            d <= allowed,
            "distance {d} > {allowed} for {h:?} of {ray:?}"
        );
    }
    assert!(hits > 1_000);
    eprintln!("worst reconstruction error: {worst:.3} of the tolerance");
}

/// `count` cosine-distributed directions about `n`, plus grazing ones (1e-3 above the
/// tangent plane) all around it.
fn hemisphere(n: Vec3, r: &mut Pcg32, count: usize) -> Vec<Vec3> {
    let (t, b) = frame(n);
    let mut out: Vec<Vec3> = (0..count)
        .map(|_| {
            let l = cosine_hemisphere(r.next_f32(), r.next_f32());
            t * l.x + b * l.y + n * l.z
        })
        .collect();
    for k in 0..8 {
        let phi = 2.0 * std::f32::consts::PI * (k as f32 + r.next_f32()) / 8.0;
        let (s, c) = phi.sin_cos();
        out.push(t * c + b * s + n * 1e-3);
    }
    out
}

/// On a convex mesh no ray leaving a vertex into its normal's hemisphere can hit the mesh.
#[test]
fn no_acne_on_convex_meshes() {
    for (name, mesh) in [
        ("sphere", uv_sphere(24, 48, Vec3::new(5.0, 1.0, -2.0), 0.7)),
        ("cube", grid_cube(6)),
    ] {
        let bvh = Bvh::new(&mesh);
        let mut r = rng(9);
        let (mut rays, mut occluded) = (0, 0);
        for (&p, &n) in mesh.positions().iter().zip(mesh.normals()) {
            for d in hemisphere(n, &mut r, 32) {
                rays += 1;
                occluded += usize::from(bvh.occluded(&spawn_ray(p, n, d, bvh.offset_scale())));
            }
        }
        assert_eq!(
            occluded, 0,
            "{name}: {occluded} of {rays} outward rays occluded"
        );
    }
}

/// From every bunny vertex, rays into directions above the planes of all its triangles cannot
/// hit those triangles (each contains the vertex and is flat): any hit would be acne.
#[test]
fn no_acne_on_the_bunny_one_rings() {
    let bunny = Mesh::bunny();
    let scale = Bvh::new(&bunny).offset_scale();
    let mut rings = vec![Vec::new(); bunny.vertex_count()];
    for (i, t) in bunny.triangles().iter().enumerate() {
        for &v in t {
            rings[v as usize].push(i);
        }
    }
    let face_normal = |t: usize| {
        let [a, b, c] = bunny.triangle_positions(t).unwrap();
        (b - a).cross(c - a).try_normalize().unwrap()
    };
    let mut r = rng(10);
    let (mut rays, mut acne, mut skipped) = (0, 0, 0);
    for (v, ring) in rings.iter().enumerate() {
        let (p, n) = (bunny.positions()[v], bunny.normals()[v]);
        let normals: Vec<Vec3> = ring.iter().map(|&t| face_normal(t)).collect();
        if normals.iter().any(|f| f.dot(n) <= 0.0) {
            skipped += 1; // the offset origin would be below one of the planes
            continue;
        }
        let tris: Vec<[u32; 3]> = ring.iter().map(|&t| bunny.triangles()[t]).collect();
        let local = BruteForce::from_triangles(bunny.positions(), &tris);
        for d in hemisphere(n, &mut r, 64) {
            if normals.iter().all(|f| f.dot(d) > 0.0) {
                rays += 1;
                acne += usize::from(local.occluded(&spawn_ray(p, n, d, scale)));
            }
        }
    }
    assert!(
        rays > 50_000 && skipped < 20,
        "{rays} rays, {skipped} vertices skipped"
    );
    assert_eq!(acne, 0, "{acne} of {rays} rays hit their own one-ring");
}

/// No light leaks into or out of the closed bunny: rays aimed at surface points from outside
/// hit by then, and rays spawned from a vertex into the surface hit it again from inside.
#[test]
fn no_leaks_through_the_bunny() {
    let bunny = Mesh::bunny();
    let bvh = Bvh::new(&bunny);
    assert_no_leaks(&bunny, &bvh, 10_000, 11);
}

fn assert_no_leaks(mesh: &Mesh, bvh: &Bvh, n: usize, seed: u64) {
    let mut r = rng(seed);
    let c = mesh.bounds().center();
    let radius = mesh.bounds().diagonal() as f32;
    let mut leaks = 0;
    for _ in 0..n {
        let o = c + sphere_dir(&mut r) * radius * uniform(&mut r, 0.6, 3.0);
        let p = surface_point(mesh, &mut r);
        let ray = Ray::segment(o, p - o, 0.0, 1.0 + 1e-4);
        leaks += usize::from(!bvh.occluded(&ray));
    }
    assert_eq!(
        leaks, 0,
        "{leaks} of {n} rays aimed at the surface from outside missed it"
    );
    // Inward from each vertex: from inside a closed mesh every ray hits.
    let mut inward_misses = 0;
    for (&p, &n) in mesh.positions().iter().zip(mesh.normals()) {
        let d = -n + sphere_dir(&mut r) * 0.5;
        if d.dot(n) < 0.0 {
            let ray = spawn_ray(p, n, d, bvh.offset_scale());
            inward_misses += usize::from(bvh.closest_hit(&ray).is_none());
        }
    }
    assert_eq!(inward_misses, 0, "{inward_misses} rays escaped from inside");
}

#[test]
fn the_spawn_offset_follows_the_side_of_the_direction() {
    let p = Vec3::new(1.0, 2.0, 3.0);
    let n = Vec3::new(0.0, 0.0, 2.0); // need not be unit
    let up = spawn_ray(p, n, Vec3::new(1.0, 0.0, 0.5), 100.0);
    assert_eq!(up.origin, p + Vec3::Z * (SPAWN_OFFSET * 100.0));
    let down = spawn_ray(p, n, Vec3::new(1.0, 0.0, -0.5), 100.0);
    assert_eq!(down.origin, p - Vec3::Z * (SPAWN_OFFSET * 100.0));
    assert_eq!((up.t_min, up.t_max), (0.0, f32::INFINITY));
    // Bad normals and scales leave the origin alone.
    for (n, s) in [
        (Vec3::ZERO, 1.0),
        (Vec3::new(f32::NAN, 0.0, 1.0), 1.0),
        (Vec3::Z, f32::NAN),
        (Vec3::Z, -1.0),
        (Vec3::Z, f32::INFINITY),
    ] {
        assert_eq!(spawn_ray(p, n, Vec3::Z, s).origin, p, "{n:?} {s}");
    }
}

#[test]
fn bad_rays_and_empty_trees_miss() {
    let bunny = Mesh::bunny();
    let bvh = Bvh::new(&bunny);
    let bf = BruteForce::new(&bunny);
    let o = Vec3::new(0.0, 5.0, 30.0);
    let d = -Vec3::Z;
    assert!(bvh.occluded(&Ray::new(o, d)), "the good ray hits");
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let bad = [
        Ray::new(Vec3::new(nan, 5.0, 30.0), d),
        Ray::new(Vec3::new(0.0, inf, 30.0), d),
        Ray::new(o, Vec3::new(0.0, nan, -1.0)),
        Ray::new(o, Vec3::new(0.0, 0.0, -inf)),
        Ray::new(o, Vec3::ZERO),
        Ray::new(o, Vec3::new(0.0, 0.0, -1e-40)),
        Ray::segment(o, d, 2.0, 2.0),
        Ray::segment(o, d, 50.0, 10.0),
        Ray::segment(o, d, nan, inf),
        Ray::segment(o, d, 0.0, nan),
        Ray::segment(o, d, inf, inf),
    ];
    for ray in &bad {
        assert!(!ray.is_valid(), "{ray:?}");
        assert!(
            !bvh.occluded(ray) && bvh.closest_hit(ray).is_none(),
            "{ray:?}"
        );
        assert!(
            !bf.occluded(ray) && bf.closest_hit(ray).is_none(),
            "{ray:?}"
        );
    }
    // Trees over nothing usable: no triangles, indices out of range, non-finite corners.
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(nan, 0.0, 0.0)];
    for tris in [vec![], vec![[0, 1, 7]], vec![[0, 1, 3], [u32::MAX, 0, 1]]] {
        let bvh = Bvh::from_triangles(&p, &tris, &BvhOptions::DEFAULT);
        let bf = BruteForce::from_triangles(&p, &tris);
        assert_eq!((bvh.triangle_count(), bf.triangle_count()), (0, 0));
        assert_eq!((bvh.bounds(), bvh.offset_scale()), (None, 0.0));
        let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), d);
        assert!(!bvh.occluded(&ray) && bvh.closest_hit(&ray).is_none());
        assert!(!bf.occluded(&ray) && bf.closest_hit(&ray).is_none());
    }
    // Bad triangles are skipped but the good ones keep their indices.
    let tris = [[0, 1, 7], [0, 1, 2], [0, 1, 3]];
    let bvh = Bvh::from_triangles(&p, &tris, &BvhOptions::DEFAULT);
    let hit = bvh
        .closest_hit(&Ray::new(Vec3::new(0.2, 0.2, 1.0), d))
        .unwrap();
    assert_eq!((bvh.triangle_count(), hit.triangle), (1, 1));
    // Options out of range are clamped or defaulted.
    let odd = BvhOptions {
        max_leaf_size: 0,
        traversal_cost: f32::NAN,
    };
    assert_same(
        &Bvh::with_options(&bunny, &odd),
        &bf,
        &random_rays(&bunny, 300, 12),
        "odd options",
    );
}

#[test]
fn segments_are_open_at_both_ends() {
    let m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
    let bvh = Bvh::new(&m);
    let o = Vec3::new(0.25, 0.25, 2.0);
    let d = Vec3::new(0.0, 0.0, -0.5); // the plane is at t = 4 exactly
    for (t_min, t_max, hit) in [
        (0.0, 4.0, false),
        (0.0, 4.000_001, true),
        (4.0, 10.0, false),
        (3.999_999, 10.0, true),
        (-inf(), inf(), true),
    ] {
        let ray = Ray::segment(o, d, t_min, t_max);
        assert_eq!(bvh.occluded(&ray), hit, "({t_min}, {t_max})");
        assert_eq!(bvh.closest_hit(&ray).map(|h| h.t), hit.then_some(4.0));
    }
    // Hits from behind the origin with a negative t_min, and from either side.
    let back = Ray::segment(Vec3::new(0.25, 0.25, -1.0), -d, -10.0, 0.0);
    assert!(!bvh.occluded(&back));
    let back = Ray::segment(Vec3::new(0.25, 0.25, 1.0), -d, -10.0, 0.0);
    assert_eq!(bvh.closest_hit(&back).map(|h| h.t), Some(-2.0));
}

fn inf() -> f32 {
    f32::INFINITY
}

/// Duplicated triangles tie exactly: the lower index wins, in the BVH as in the brute force;
/// a ray exactly through the shared edge of two triangles reports one of them.
#[test]
fn ties_go_to_the_lower_index() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
    let tris = vec![[1, 3, 2], [0, 1, 2], [0, 1, 2], [1, 2, 0]];
    let bvh = Bvh::from_triangles(&p, &tris, &BvhOptions::DEFAULT);
    let bf = BruteForce::from_triangles(&p, &tris);
    let ray = Ray::new(Vec3::new(0.2, 0.3, 1.0), -Vec3::Z);
    assert_eq!(bvh.closest_hit(&ray).unwrap().triangle, 1);
    assert_eq!(bf.closest_hit(&ray).unwrap().triangle, 1);
    // Through the diagonal edge (1, 2) shared by triangles 0 and 1.
    let edge = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z);
    let (a, b) = (
        bvh.closest_hit(&edge).unwrap(),
        bf.closest_hit(&edge).unwrap(),
    );
    assert_eq!(a, b);
    assert_eq!(a.t, 1.0);
    assert!(a.triangle == 0, "{a:?}");
}

#[test]
fn build_is_deterministic() {
    let bunny = Mesh::bunny();
    let a = Bvh::new(&bunny);
    let b = Bvh::new(&bunny.clone());
    assert_eq!(a, b);
    // A real tree, not a few big leaves: the bunny's 3,674 triangles take 143 eight-wide nodes
    // (leaves of up to one packet of eight).
    assert!(
        a.node_count() > 120 && a.depth() <= 64,
        "{} nodes, depth {}",
        a.node_count(),
        a.depth()
    );
    let plane = jittered_plane(30, 13);
    assert_eq!(Bvh::new(&plane), Bvh::new(&plane));
}

/// Triangles at geometrically growing positions make every SAH split lopsided; the depth
/// stays bounded and the answers right.
#[test]
fn depth_is_bounded_on_adversarial_input() {
    let mut p = Vec::new();
    let mut t = Vec::new();
    for i in 0..3_000u32 {
        let x = 1.03f32.powi(i as i32);
        let s = x * 0.01;
        p.extend([
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + s, 0.0, 0.0),
            Vec3::new(x, s, s),
        ]);
        t.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    let bvh = Bvh::from_triangles(&p, &t, &BvhOptions::DEFAULT);
    assert!(bvh.depth() <= 64, "depth {}", bvh.depth());
    let bf = BruteForce::from_triangles(&p, &t);
    let mut r = rng(14);
    let rays: Vec<Ray> = (0..2_000)
        .map(|_| {
            let i = r.next_u32() % 3_000;
            let target =
                p[3 * i as usize] + Vec3::new(0.001, 0.002, 0.002) * 1.03f32.powi(i as i32);
            let o = Vec3::new(uniform(&mut r, -1e30, 1e30), 1e3, -1e3);
            Ray::new(o, target - o)
        })
        .collect();
    assert_same(&bvh, &bf, &rays, "adversarial");
}

#[test]
fn a_single_triangle_tree_works() {
    let m = Mesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1.0, 0.5)],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let bvh = Bvh::new(&m);
    assert_eq!(
        (bvh.triangle_count(), bvh.node_count(), bvh.depth()),
        (1, 1, 1)
    );
    let rays = random_rays(&m, 2_000, 15);
    let (occ, _) = assert_same(&bvh, &BruteForce::new(&m), &rays, "one triangle");
    assert!(occ > 100);
}

// ---- The dragons in ../shared/data --------------------------------------------------------

fn dragon(res: u32) -> Mesh {
    let path = data_dir().join(format!("dragon_vrip_res{res}.ply.gz"));
    shlight_raster::load::load(&path, &Default::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .mesh
}

#[test]
#[ignore = "needs ../shared/data"]
fn dragons_bvh_matches_brute_force() {
    // Three tree sizes: res4's fits in L2, res2's (10.5 MiB) does not, and res1's (47 MiB) is
    // the one whose occlusion batches defer their leaf tests instead of testing them in rounds.
    for (res, n) in [(4, 3_000), (2, 300), (1, 150)] {
        let mesh = dragon(res);
        let bvh = Bvh::new(&mesh);
        assert_eq!(bvh, Bvh::new(&mesh), "res{res}: build is deterministic");
        let bf = BruteForce::new(&mesh);
        let mut rays = random_rays(&mesh, n, 16);
        let mut r = rng(17);
        for v in (0..mesh.vertex_count()).step_by(mesh.vertex_count() / n) {
            let (p, nrm) = (mesh.positions()[v], mesh.normals()[v]);
            let d = hemisphere(nrm, &mut r, 1)[0];
            rays.push(spawn_ray(p, nrm, d, bvh.offset_scale()));
        }
        let (occ, hits) = assert_same(&bvh, &bf, &rays, &format!("dragon res{res}"));
        eprintln!("res{res}: {} rays, {occ} occluded, {hits} hits", rays.len());
        let mut batch_occ = vec![false; rays.len()];
        let mut batch_hit = vec![None; rays.len()];
        bvh.occluded_batch(&rays, &mut batch_occ);
        bvh.closest_hit_batch(&rays, &mut batch_hit);
        for (i, ray) in rays.iter().enumerate() {
            assert_eq!(
                batch_occ[i],
                bvh.occluded(ray),
                "res{res}: batch occlusion of {ray:?}"
            );
            assert_eq!(
                batch_hit[i],
                bvh.closest_hit(ray),
                "res{res}: batch hit of {ray:?}"
            );
        }
    }
}

#[test]
#[ignore = "needs ../shared/data"]
fn no_leaks_through_the_dragons() {
    for res in [4, 2] {
        let mesh = dragon(res);
        let bvh = Bvh::new(&mesh);
        let mut r = rng(18);
        let mut leaks = 0;
        let c = mesh.bounds().center();
        let radius = mesh.bounds().diagonal() as f32;
        for _ in 0..20_000 {
            let o = c + sphere_dir(&mut r) * radius * uniform(&mut r, 0.6, 3.0);
            let p = surface_point(&mesh, &mut r);
            leaks += usize::from(!bvh.occluded(&Ray::segment(o, p - o, 0.0, 1.0 + 1e-4)));
        }
        assert_eq!(leaks, 0, "res{res}: {leaks} rays slipped through");
    }
}

/// The batch queries answer exactly as the single-ray ones, for coherent bundles (rays from
/// one vertex), incoherent rays, invalid rays mixed in, and output slices of other lengths.
#[test]
fn batches_match_single_rays() {
    let bunny = Mesh::bunny();
    let bvh = Bvh::new(&bunny);
    let bf = BruteForce::new(&bunny);
    let mut r = rng(19);
    let mut rays = random_rays(&bunny, 1_500, 20);
    for (&p, &n) in bunny.positions().iter().zip(bunny.normals()).step_by(3) {
        for d in hemisphere(n, &mut r, 6) {
            rays.push(spawn_ray(p, n, d, bvh.offset_scale()));
        }
    }
    for (i, bad) in [
        Ray::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
        Ray::segment(Vec3::ZERO, Vec3::X, 1.0, 0.0),
    ]
    .into_iter()
    .enumerate()
    {
        rays.insert(37 * i + 5, bad);
    }
    let want_occ: Vec<bool> = rays.iter().map(|r| bvh.occluded(r)).collect();
    let want_hit: Vec<Option<Hit>> = rays.iter().map(|r| bvh.closest_hit(r)).collect();
    for caster in [&bvh as &dyn RayCaster, &bf] {
        for chunk in [1, 3, 8, 61, rays.len()] {
            let mut occ = vec![true; rays.len()];
            let mut hit = vec![
                Some(Hit {
                    t: -1.0,
                    triangle: 0,
                    u: 0.0,
                    v: 0.0
                });
                rays.len()
            ];
            for (k, c) in rays.chunks(chunk).enumerate() {
                let at = k * chunk;
                caster.occluded_batch(c, &mut occ[at..at + c.len()]);
                caster.closest_hit_batch(c, &mut hit[at..at + c.len()]);
            }
            assert_eq!(occ, want_occ, "chunk {chunk}");
            assert_eq!(hit, want_hit, "chunk {chunk}");
        }
    }
    // Only min(rays, out) entries are answered; the rest of `out` is untouched.
    let mut short = [true; 4];
    bvh.occluded_batch(&rays[..2], &mut short);
    assert_eq!(short[..2], want_occ[..2]);
    assert_eq!(short[2..], [true, true]);
    let mut long = vec![None; 3];
    bvh.closest_hit_batch(&rays[..10], &mut long);
    assert_eq!(long, want_hit[..3]);
    bvh.occluded_batch(&[], &mut short);
    bvh.closest_hit_batch(&rays, &mut []);
}

/// The BVH's answers for `r` against the brute-force caster's, bit for bit (single and
/// batch queries).
fn assert_bvh_equals_brute_force(mesh: &Mesh, options: &BvhOptions, r: &Ray) {
    let bvh = Bvh::with_options(mesh, options);
    let brute = BruteForce::new(mesh);
    let bits =
        |h: Option<Hit>| h.map(|h| (h.t.to_bits(), h.triangle, h.u.to_bits(), h.v.to_bits()));
    assert_eq!(bvh.occluded(r), brute.occluded(r), "occlusion of {r:?}");
    assert_eq!(
        bits(bvh.closest_hit(r)),
        bits(brute.closest_hit(r)),
        "closest hit of {r:?}"
    );
    let (mut occ, mut hit) = ([false], [None]);
    bvh.occluded_batch(std::slice::from_ref(r), &mut occ);
    bvh.closest_hit_batch(std::slice::from_ref(r), &mut hit);
    assert_eq!(occ[0], brute.occluded(r), "batch occlusion of {r:?}");
    assert_eq!(
        bits(hit[0]),
        bits(brute.closest_hit(r)),
        "batch closest hit of {r:?}"
    );
}

/// A segment that starts behind its origin (`t_min < 0`) hits a triangle behind it: the
/// slab test's relative far slack shrinks a negative far distance, and an absolute slack
/// of `|t_min|` makes up for it. Found by the `rays` fuzz target (the BVH said "not
/// occluded").
#[test]
fn a_segment_starting_behind_the_origin_finds_the_triangles_there() {
    let mesh = Mesh::new(
        vec![
            Vec3::new(-881_138_600.0, -0.5, -2.0),
            Vec3::new(-7.5, 7.0, -5.5),
            Vec3::new(2.0, -3.5, 429_016.03),
        ],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let r = Ray::segment(
        Vec3::new(-5.5, 1.5, 2.734_927_6e28),
        Vec3::new(2.0, 0.296_920_5, 2.932_800_3e34),
        -3.0,
        0.0,
    );
    assert!(BruteForce::new(&mesh).occluded(&r));
    assert_bvh_equals_brute_force(&mesh, &BvhOptions::default(), &r);
}

/// Two triangles hit at exactly the same `t` (ties go to the lower index) where the entry
/// distance of the lower one's box rounds above that `t`: the pruning against the best hit
/// allows for the slab test's rounding. Found by the `rays` fuzz target (the BVH returned
/// triangle 21 instead of 9).
#[test]
fn an_exact_tie_is_found_where_the_box_entry_rounds_above_the_hit() {
    let v = |x, y, z| Vec3::new(x, y, z);
    let mesh = Mesh::new(
        vec![
            v(2.0, -3.5, 429_016.03),
            v(-3.5, 1.324_113_5e-28, -4.5),
            v(6.0, -5.0, -1.974_156_4e-20),
            v(7.5, -1.435_236_7e-10, -2.0),
            v(6.5, -7.5, 7.0),
            v(-7.5, 7.0, -5.5),
            v(-6.337_63e-21, -6.0, 6.0),
            v(4.0, -5.200_387e-24, -3.5),
        ],
        vec![
            [1, 5, 7],
            [1, 4, 3],
            [4, 2, 6],
            [2, 6, 5],
            [7, 2, 4],
            [1, 5, 3],
            [6, 0, 2],
            [4, 0, 5],
            [2, 5, 6],
            [5, 3, 6],
            [5, 0, 2],
            [0, 7, 2],
            [1, 2, 5],
            [1, 0, 2],
            [3, 6, 5],
            [4, 2, 3],
            [1, 6, 3],
            [4, 6, 1],
            [7, 6, 4],
            [4, 2, 1],
            [5, 7, 2],
            [4, 3, 1],
            [1, 0, 2],
            [7, 2, 1],
            [3, 1, 5],
            [1, 0, 6],
        ],
    )
    .unwrap();
    let r = Ray::segment(
        Vec3::new(2.0, -1.5, 9.409_811e20),
        Vec3::new(2.0, 0.0, -2.695_532_2e36),
        -3.0,
        5.0,
    );
    let options = BvhOptions {
        max_leaf_size: 2,
        ..BvhOptions::default()
    };
    assert_eq!(
        BruteForce::new(&mesh).closest_hit(&r).map(|h| h.triangle),
        Some(9)
    );
    assert_bvh_equals_brute_force(&mesh, &options, &r);
}

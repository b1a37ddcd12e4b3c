//! Any small mesh and rays: the BVH gives exactly the brute-force caster's answers (the
//! same occlusion; the same closest hit: `t`, triangle and barycentrics, bit for bit) except
//! where a brute-force hit lies clearly outside its own triangle's box (the `f32` triangle
//! test's rounding on coordinates of very different magnitudes, which the BVH's box test
//! rightly culls); every BVH hit is the triangle test's own answer; its batch queries give
//! exactly its single-ray answers, whatever the leaf size.
#![no_main]

mod bytes;

use bytes::Bytes;
use libfuzzer_sys::fuzz_target;
use shlight_raster::Mesh;
use shlight_raster::bvh::{Bvh, BvhOptions};
use shlight_raster::ray::{BruteForce, Hit, Ray, RayCaster, offset_scale};

fn bits(h: Option<Hit>) -> Option<(u32, u32, u32, u32)> {
    h.map(|h| (h.t.to_bits(), h.triangle, h.u.to_bits(), h.v.to_bits()))
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let Some(mesh) = b.mesh(33, 40, 16) else {
        return;
    };
    let options = BvhOptions {
        max_leaf_size: 1 + u32::from(b.u8() % 8),
        traversal_cost: 1.0,
    };
    let bvh = Bvh::with_options(&mesh, &options);
    let brute = BruteForce::new(&mesh);
    let nr = 1 + usize::from(b.u8() % 24);
    let rays: Vec<Ray> = (0..nr)
        .map(|_| {
            let (o, d) = (b.vec3(16), b.vec3(16));
            match b.u8() % 3 {
                0 => Ray::new(o, d),
                1 => Ray::segment(o, d, b.coord(16), b.coord(16)),
                _ => Ray::segment(o, d, 0.0, b.coord(16).abs()),
            }
        })
        .collect();
    if std::env::var_os("SHLIGHT_FUZZ_DEBUG").is_some() {
        eprintln!(
            "mesh {:?} {:?}\n{options:?}",
            mesh.positions(),
            mesh.triangles()
        );
    }
    let mut occ = vec![false; nr];
    let mut hits = vec![None; nr];
    bvh.occluded_batch(&rays, &mut occ);
    bvh.closest_hit_batch(&rays, &mut hits);
    for (i, r) in rays.iter().enumerate() {
        let (occ1, hit1) = (bvh.occluded(r), bvh.closest_hit(r));
        // The BVH's batch answers are its single-ray answers, exactly.
        assert_eq!(occ[i], occ1, "batch occlusion of {r:?}");
        assert_eq!(bits(hits[i]), bits(hit1), "batch closest hit of {r:?}");
        let want_occ = brute.occluded(r);
        let want_hit = brute.closest_hit(r);
        assert_eq!(
            want_hit.is_some(),
            want_occ,
            "brute force: hit vs occlusion of {r:?}"
        );
        if let Some(h) = hit1 {
            // Every BVH hit is the triangle test's own answer for that triangle.
            let alone = single(&mesh, h.triangle).closest_hit(r).map(|a| Hit {
                triangle: h.triangle,
                ..a
            });
            assert_eq!(
                bits(alone),
                bits(Some(h)),
                "BVH hit not the triangle's: {r:?}"
            );
        }
        if occ1 != want_occ {
            // Allowed only where each triangle the brute force hits shows its hit clearly
            // outside the triangle's box (the f32 test's rounding on coordinates of very
            // different magnitudes: a hit the BVH rightly culls with the box).
            assert!(!occ1, "BVH occluded, brute force not: {r:?}");
            for t in 0..mesh.triangle_count() as u32 {
                if let Some(h) = single(&mesh, t).closest_hit(r) {
                    let h = Hit { triangle: t, ..h };
                    assert!(off_box(&mesh, r, &h), "occlusion of {r:?}: missed {h:?}");
                }
            }
        }
        if bits(hit1) != bits(want_hit) {
            let w = want_hit.expect("the BVH hit, so the brute force did");
            assert!(
                off_box(&mesh, r, &w),
                "closest hit of {r:?}: {hit1:?} vs {w:?}"
            );
        }
    }
});

/// A brute-force caster over triangle `t` alone.
fn single(mesh: &Mesh, t: u32) -> BruteForce {
    let tri = mesh.triangles()[t as usize];
    BruteForce::from_triangles(mesh.positions(), &[tri])
}

/// Whether the hit point of `h` lies clearly outside its triangle's bounding box: by more
/// than half the BVH's box padding (`2⁻²⁰` of the mesh's `offset_scale`, at least 16 ulps of
/// its largest coordinate; the other half covers the rounding of the padded box and of the
/// slab test) plus four ulps of the hit point's and the origin's largest coordinate (the
/// rounding of `origin + t·dir`). A hit that far outside is one the BVH may cull with the
/// box, wherever the traversal meets it.
fn off_box(mesh: &Mesh, r: &Ray, h: &Hit) -> bool {
    let t = mesh.triangles()[h.triangle as usize];
    let p = t.map(|i| mesh.positions()[i as usize].to_array());
    let q = (r.origin + r.dir * h.t).to_array();
    let big = q
        .iter()
        .chain(&r.origin.to_array())
        .fold(0.0f32, |m, v| m.max(v.abs()));
    let tol = 0.5 * offset_scale(&mesh.bounds()) / (1u32 << 20) as f32 + 4.0 * f32::EPSILON * big;
    (0..3).any(|k| {
        let lo = p[0][k].min(p[1][k]).min(p[2][k]) - tol;
        let hi = p[0][k].max(p[1][k]).max(p[2][k]) + tol;
        !(lo..=hi).contains(&q[k])
    })
}

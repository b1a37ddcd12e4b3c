//! The two compiled copies of the tile kernels (`shlight_dispatch`: baseline and AVX2) give
//! the same frames bit for bit, for every shading mode, tone map, supersampling factor and
//! thread count, through `render` (fused tiles) and through the phases; those of the BVH's
//! batch traversal give the same answers, bit for bit, as each other and as single rays. Its
//! own test binary: it switches the process-wide path.

#[path = "common/scenes.rs"]
mod scenes;

use scenes::{SHADINGS, du_transfer, light};
use shlight_core::sampling::{Pcg32, uniform_sphere};
use shlight_dispatch::{Path, force_baseline, path};
use shlight_raster::bvh::Bvh;
use shlight_raster::raster::Cull;
use shlight_raster::ray::{Hit, RayCaster, spawn_ray};
use shlight_raster::render::{Background, RenderOptions, Renderer, Scene, SceneTransfer, ToneMap};
use shlight_raster::transfer::Transfer;
use shlight_raster::{Mesh, Vec3};
use std::sync::{Mutex, MutexGuard};

/// Held by each test while it switches the process-wide path (the tests run concurrently).
static PATH: Mutex<()> = Mutex::new(());

/// The right to switch the path for the test's duration, or `None` (said on stderr) when
/// this CPU has only the baseline path, with nothing to compare.
fn both_paths() -> Option<MutexGuard<'static, ()>> {
    if !shlight_dispatch::avx2_available() {
        eprintln!("this CPU has no AVX2: only the baseline path exists here, nothing to compare");
        return None;
    }
    Some(
        PATH.lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
    )
}

/// The fused frame, and the phased one, with the linear image of each.
fn frames(scene: &Scene<'_>, o: RenderOptions) -> (Vec<u8>, Vec<u8>, Vec<[u32; 3]>) {
    let mut r = Renderer::new(o).unwrap();
    let fused = r.render(scene).unwrap().data().to_vec();
    let mut lin = Vec::new();
    r.resolve_linear(scene, &mut lin).unwrap();
    let mut p = Renderer::new(o).unwrap();
    p.relight(scene).unwrap();
    p.rasterize(scene).unwrap();
    let phased = p.resolve(scene).unwrap().data().to_vec();
    let bits = lin.iter().map(|c| c.map(f32::to_bits)).collect();
    (fused, phased, bits)
}

#[test]
fn baseline_and_avx2_paths_render_the_same_bits() {
    let Some(_path) = both_paths() else {
        return;
    };
    let l = light();
    let meshes = [Mesh::bunny(), scenes::uv_sphere(24, 48)];
    let mut compared = 0usize;
    for mesh in &meshes {
        let t3: Transfer<16> = du_transfer(mesh);
        let scene = Scene {
            mesh,
            transfer: SceneTransfer::Order3(&t3),
            light: &l,
            albedo: [0.8, 0.7, 0.6],
        };
        for shading in SHADINGS {
            for tonemap in [ToneMap::Aces, ToneMap::Reinhard, ToneMap::None] {
                for (ssaa, (w, h)) in [(1, (1283, 723)), (2, (301, 171))] {
                    for threads in [1, 2] {
                        let mut o = RenderOptions::framing(mesh, w, h).unwrap();
                        o.shading = shading;
                        o.tonemap = tonemap;
                        o.ssaa = ssaa;
                        o.threads = threads;
                        o.cull = if threads == 2 { Cull::None } else { Cull::Back };
                        o.background = if ssaa == 1 {
                            Background::Color([0.05, 0.1, 0.2])
                        } else {
                            Background::Environment
                        };
                        force_baseline(false);
                        assert_eq!(path(), Path::Avx2);
                        let fast = frames(&scene, o);
                        force_baseline(true);
                        assert_eq!(path(), Path::Baseline);
                        let slow = frames(&scene, o);
                        force_baseline(false);
                        let what = format!("{shading:?} {tonemap:?} ssaa {ssaa} threads {threads}");
                        assert!(fast.0 == slow.0, "fused frames differ: {what}");
                        assert!(fast.1 == slow.1, "phased frames differ: {what}");
                        assert!(fast.2 == slow.2, "linear images differ: {what}");
                        compared += 1;
                    }
                }
            }
        }
    }
    assert_eq!(compared, 2 * 5 * 3 * 2 * 2);
}

/// Occlusion and closest-hit batches through both paths, on rays leaving every vertex of the
/// bunny (16 each, uniform over the sphere, so both toward and away from the surface), and
/// the single-ray answers: all the same, bit for bit (`t`, barycentrics, triangle).
#[test]
fn baseline_and_avx2_batches_give_the_same_hits() {
    let Some(_path) = both_paths() else {
        return;
    };
    let mesh = Mesh::bunny();
    let bvh = Bvh::new(&mesh);
    let mut r = Pcg32::from_seed(7);
    let mut rays = Vec::new();
    for (&p, &n) in mesh.positions().iter().zip(mesh.normals()) {
        for _ in 0..16 {
            let d: Vec3 = uniform_sphere(r.next_f32(), r.next_f32());
            rays.push(spawn_ray(p, n, d, bvh.offset_scale()));
        }
    }
    let bits = |h: &[Option<Hit>]| -> Vec<Option<[u32; 4]>> {
        h.iter()
            .map(|h| h.map(|h| [h.t.to_bits(), h.u.to_bits(), h.v.to_bits(), h.triangle]))
            .collect()
    };
    let run = |baseline: bool| {
        force_baseline(baseline);
        assert_eq!(path() == Path::Baseline, baseline);
        let mut occluded = vec![false; rays.len()];
        let mut hits = vec![None; rays.len()];
        bvh.occluded_batch(&rays, &mut occluded);
        bvh.closest_hit_batch(&rays, &mut hits);
        force_baseline(false);
        (occluded, bits(&hits))
    };
    let fast = run(false);
    let slow = run(true);
    let single_occluded: Vec<bool> = rays.iter().map(|ray| bvh.occluded(ray)).collect();
    let single_hits: Vec<Option<Hit>> = rays.iter().map(|ray| bvh.closest_hit(ray)).collect();
    let hit_count = fast.0.iter().filter(|&&o| o).count();
    assert!(
        hit_count > rays.len() / 4 && hit_count < rays.len(),
        "{hit_count} of {} rays occluded: a poor comparison",
        rays.len()
    );
    assert!(
        fast.0 == slow.0,
        "occlusion batches differ between the paths"
    );
    assert!(
        fast.1 == slow.1,
        "closest-hit batches differ between the paths"
    );
    assert!(
        fast.0 == single_occluded,
        "occlusion batch differs from single rays"
    );
    assert!(
        fast.1 == bits(&single_hits),
        "closest-hit batch differs from single rays"
    );
}

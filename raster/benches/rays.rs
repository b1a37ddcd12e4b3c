//! Ray casting throughput on `dragon_vrip_res2` (100,250 vertices, 202,520 triangles):
//! cosine-distributed hemisphere rays from every vertex about its normal (8 per vertex, fixed
//! seed, origins offset by `spawn_ray`), occlusion and closest hit, 1 and 2 threads. Reports
//! rays/s as criterion throughput (`elem/s`).
//!
//! The same rays, the mesh's triangles and our answers are written as `.npy` files to
//! `$TMPDIR/shlight-rays/` for `benches/peers/embree_bench.py` and `open3d_bench.py`, which
//! time embreex (Embree 2.17) and Open3D's Embree 4 on them.
//!
//! ```text
//! SHLIGHT_DATA_DIR=/work/shared/data cargo bench -p shlight-raster --bench rays -- \
//!     --warm-up-time 1 --measurement-time 5
//! python3 raster/benches/peers/embree_bench.py
//! python3 raster/benches/peers/open3d_bench.py
//! ```
//! Without the data (`$SHLIGHT_DATA_DIR`, else `../shared/data` beside the workspace) the
//! bench prints a message and does nothing.

use criterion::{BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use shlight_core::sampling::{Pcg32, cosine_hemisphere};
use shlight_raster::bvh::Bvh;
use shlight_raster::load::{LoadOptions, load};
use shlight_raster::ray::{Ray, RayCaster, spawn_ray};
use shlight_raster::{Mesh, Vec3};
use std::hint::black_box;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const RAYS_PER_VERTEX: usize = 8;
const SEED: u64 = 0x5eed_1a7e;

fn data_dir() -> PathBuf {
    match std::env::var_os("SHLIGHT_DATA_DIR") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"),
    }
}

/// An orthonormal frame `(t, b)` completing the unit normal `n` (Duff et al. 2017).
fn frame(n: Vec3) -> (Vec3, Vec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        Vec3::new(b, s + n.y * n.y * a, -n.y),
    )
}

/// `RAYS_PER_VERTEX` cosine-distributed rays about each vertex normal, spawned off the surface.
fn hemisphere_rays(mesh: &Mesh, scale: f32) -> Vec<Ray> {
    let mut rng = Pcg32::from_seed(SEED);
    let mut rays = Vec::with_capacity(mesh.vertex_count() * RAYS_PER_VERTEX);
    for (&p, &n) in mesh.positions().iter().zip(mesh.normals()) {
        let (t, b) = frame(n);
        for _ in 0..RAYS_PER_VERTEX {
            let l = cosine_hemisphere(rng.next_f32(), rng.next_f32());
            let d = t * l.x + b * l.y + n * l.z;
            rays.push(spawn_ray(p, n, d, scale));
        }
    }
    rays
}

fn write_npy(path: &Path, descr: &str, shape: &[usize], data: &[u8]) -> std::io::Result<()> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6) + version (2) + length (2) + header + '\n', padded to a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    f.write_all(b"\x93NUMPY\x01\x00")?;
    f.write_all(&(header.len() as u16).to_le_bytes())?;
    f.write_all(header.as_bytes())?;
    f.write_all(data)?;
    f.flush()
}

fn f32_bytes(v: impl IntoIterator<Item = f32>) -> Vec<u8> {
    v.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// Writes the mesh triangles, the rays and our answers for the embreex comparison.
fn dump(mesh: &Mesh, rays: &[Ray], bvh: &Bvh) -> std::io::Result<PathBuf> {
    let dir = std::env::temp_dir().join("shlight-rays");
    std::fs::create_dir_all(&dir)?;
    let tris = mesh
        .triangles()
        .iter()
        .flat_map(|t| t.map(|i| mesh.positions()[i as usize]))
        .flat_map(|p| p.to_array());
    let n_tri = mesh.triangle_count();
    write_npy(
        &dir.join("triangles.npy"),
        "<f4",
        &[n_tri, 3, 3],
        &f32_bytes(tris),
    )?;
    let n = rays.len();
    let o = f32_bytes(rays.iter().flat_map(|r| r.origin.to_array()));
    write_npy(&dir.join("origins.npy"), "<f4", &[n, 3], &o)?;
    let d = f32_bytes(rays.iter().flat_map(|r| r.dir.to_array()));
    write_npy(&dir.join("dirs.npy"), "<f4", &[n, 3], &d)?;
    let occ: Vec<u8> = rays.par_iter().map(|r| u8::from(bvh.occluded(r))).collect();
    write_npy(&dir.join("occluded.npy"), "|u1", &[n], &occ)?;
    let hits: Vec<_> = rays.par_iter().map(|r| bvh.closest_hit(r)).collect();
    let t = f32_bytes(hits.iter().map(|h| h.map_or(f32::INFINITY, |h| h.t)));
    write_npy(&dir.join("hit_t.npy"), "<f4", &[n], &t)?;
    let tri: Vec<u8> = hits
        .iter()
        .flat_map(|h| h.map_or(-1, |h| h.triangle as i32).to_le_bytes())
        .collect();
    write_npy(&dir.join("hit_tri.npy"), "<i4", &[n], &tri)?;
    let occluded = occ.iter().filter(|&&o| o == 1).count();
    println!(
        "rays: {n} ({:.1} % occluded) and {n_tri} triangles written to {}",
        100.0 * occluded as f64 / n as f64,
        dir.display()
    );
    Ok(dir)
}

fn count_occluded(bvh: &Bvh, rays: &[Ray]) -> usize {
    rays.iter().filter(|r| bvh.occluded(r)).count()
}

fn count_hits(bvh: &Bvh, rays: &[Ray]) -> usize {
    rays.iter().filter(|r| bvh.closest_hit(r).is_some()).count()
}

/// Rays per batch call: the rays of 32 vertices.
const BATCH: usize = 256;

fn count_occluded_batch(bvh: &Bvh, rays: &[Ray]) -> usize {
    let mut out = [false; BATCH];
    rays.chunks(BATCH)
        .map(|c| {
            bvh.occluded_batch(c, &mut out);
            out[..c.len()].iter().filter(|&&o| o).count()
        })
        .sum()
}

fn count_hits_batch(bvh: &Bvh, rays: &[Ray]) -> usize {
    let mut out = [None; BATCH];
    rays.chunks(BATCH)
        .map(|c| {
            bvh.closest_hit_batch(c, &mut out);
            out[..c.len()].iter().filter(|h| h.is_some()).count()
        })
        .sum()
}

fn par_count(bvh: &Bvh, rays: &[Ray], f: fn(&Bvh, &[Ray]) -> usize) -> usize {
    rays.par_chunks(4096).map(|c| f(bvh, c)).sum()
}

fn main() {
    let path = data_dir().join("dragon_vrip_res2.ply.gz");
    if !path.exists() {
        println!(
            "rays bench skipped: {} not found (set SHLIGHT_DATA_DIR)",
            path.display()
        );
        return;
    }
    let mesh = match load(&path, &LoadOptions::default()) {
        Ok(l) => l.mesh,
        Err(e) => {
            println!("rays bench skipped: {e}");
            return;
        }
    };
    let t0 = Instant::now();
    let bvh = Bvh::new(&mesh);
    println!(
        "dragon_vrip_res2: {} triangles, BVH built in {:.1} ms: {} nodes, depth {}, {:.1} MiB",
        bvh.triangle_count(),
        t0.elapsed().as_secs_f64() * 1e3,
        bvh.node_count(),
        bvh.depth(),
        bvh.memory_bytes() as f64 / (1 << 20) as f64
    );
    let rays = hemisphere_rays(&mesh, bvh.offset_scale());
    if let Err(e) = dump(&mesh, &rays, &bvh) {
        println!("could not write the rays for the embreex comparison: {e}");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a 2-thread pool");

    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .configure_from_args();
    c.bench_function("bvh_build/dragon_res2", |b| {
        b.iter(|| black_box(Bvh::new(black_box(&mesh))))
    });
    let mut g = c.benchmark_group("rays/dragon_res2");
    g.throughput(Throughput::Elements(rays.len() as u64));
    type Query = fn(&Bvh, &[Ray]) -> usize;
    for (name, f) in [
        ("occluded", count_occluded as Query),
        ("occluded_batch", count_occluded_batch as Query),
        ("closest_hit", count_hits as Query),
        ("closest_hit_batch", count_hits_batch as Query),
    ] {
        g.bench_function(BenchmarkId::new(name, "1-thread"), |b| {
            b.iter(|| black_box(f(&bvh, black_box(&rays))))
        });
        g.bench_function(BenchmarkId::new(name, "2-threads"), |b| {
            b.iter(|| pool.install(|| black_box(par_count(&bvh, black_box(&rays), f))))
        });
    }
    g.finish();
    c.final_summary();
}

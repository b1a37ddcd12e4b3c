//! Any small mesh and precompute settings: the transfer (DU, DS or IR) is the same, bit for
//! bit, on one thread and on two, and whatever the chunking — the precompute's determinism
//! claim — or both runs fail with the same error.
#![no_main]

mod bytes;

use bytes::Bytes;
use libfuzzer_sys::fuzz_target;
use shlight_raster::bvh::Bvh;
use shlight_raster::transfer::{Control, TransferOptions, precompute};
use std::sync::OnceLock;

fn pool(threads: usize) -> &'static rayon::ThreadPool {
    static POOLS: OnceLock<[rayon::ThreadPool; 2]> = OnceLock::new();
    let p = POOLS.get_or_init(|| {
        [1, 2].map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("a thread pool")
        })
    });
    &p[threads - 1]
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let Some(mesh) = b.mesh(25, 24, 16) else {
        return;
    };
    let samples = 4 + u32::from(b.u8() % 60);
    let options = match b.u8() % 3 {
        0 => TransferOptions::unshadowed(),
        1 => TransferOptions::shadowed(),
        _ => TransferOptions::interreflected(1 + u32::from(b.u8() % 3)),
    }
    .with_samples(samples);
    let chunks = [1 + u32::from(b.u8() % 8), 1 + u32::from(b.u8() % 8)];
    let waves = [u32::from(b.u8() % 4), u32::from(b.u8() % 4)];
    let bvh = Bvh::new(&mesh);
    let run = |threads: usize, chunk_vertices: u32, wave_chunks: u32| {
        pool(threads).install(|| {
            let control = Control {
                chunk_vertices,
                wave_chunks,
                ..Control::default()
            };
            precompute::<16, _>(&mesh, &bvh, &options, control).map(|(t, _)| t.to_bytes())
        })
    };
    let one = run(1, chunks[0], waves[0]);
    let two = run(2, chunks[1], waves[1]);
    match (one, two) {
        (Ok(a), Ok(b)) => assert!(a == b, "1 and 2 threads differ: {options:?} {chunks:?}"),
        (Err(e), Err(f)) => assert_eq!(e.to_string(), f.to_string()),
        (a, b) => panic!("one run failed: {:?} vs {:?}", a.err(), b.err()),
    }
});

//! How the renderer's loops share the threads: a [`Par`] names the thread count and the
//! pool, and the loops split their work into chunks or bands whose results do not depend on
//! the split (the same bits for every thread count).

use crate::raster::RasterStats;
#[cfg(feature = "parallel")]
use alloc::vec::Vec;

/// The pool of a renderer without `parallel`: none.
#[cfg(not(feature = "parallel"))]
#[derive(Clone, Copy)]
pub(super) struct NoPool;

/// The threads of `pool` / `threads` (as `Renderer::bands`), borrowing only the pool.
#[cfg(feature = "parallel")]
pub(super) fn par_of(pool: Option<&rayon::ThreadPool>, threads: usize) -> Par<'_> {
    let threads = match (pool, threads) {
        (Some(p), _) => p.current_num_threads().max(1),
        (None, 0) => rayon::current_num_threads().max(1),
        _ => 1,
    };
    Par { threads, pool }
}

/// The threads of a renderer without `parallel`: one.
#[cfg(not(feature = "parallel"))]
pub(super) fn par_of<'p>(_pool: NoPool, _threads: usize) -> Par<'p> {
    Par {
        threads: 1,
        pool: core::marker::PhantomData,
    }
}

/// Run `job(first, chunk)` over consecutive chunks of `out` of `chunk` items (`first` the
/// index of the chunk's first item): in parallel on `pool` (rayon's current pool when `None`)
/// when `threads > 1`, else in order on this thread. Each item is computed by the same code
/// whatever the chunking, so the result does not depend on the thread count.
pub(super) fn for_chunks<T, J>(par: Par<'_>, out: &mut [T], chunk: usize, job: J)
where
    T: Send,
    J: Fn(usize, &mut [T]) + Sync + Send,
{
    let chunk = chunk.max(1);
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        if par.threads > 1 && out.len() > chunk {
            let mut run = || {
                out.par_chunks_mut(chunk)
                    .enumerate()
                    .for_each(|(k, o)| job(k * chunk, o));
            };
            match par.pool {
                Some(p) => p.install(run),
                None => run(),
            }
            return;
        }
    }
    let _ = (par.threads, par.pool);
    for (k, o) in out.chunks_mut(chunk).enumerate() {
        job(k * chunk, o);
    }
}

/// The threads of a parallel loop: how many, and the pool (none: rayon's current one).
#[derive(Clone, Copy)]
pub(super) struct Par<'p> {
    pub(super) threads: usize,
    #[cfg(feature = "parallel")]
    pub(super) pool: Option<&'p rayon::ThreadPool>,
    #[cfg(not(feature = "parallel"))]
    pub(super) pool: core::marker::PhantomData<&'p ()>,
}

/// Run `job(band, depth, tri, bary)` over bands of `n` samples; the stats of band 0 (every
/// band counts every triangle the same way). Band 0 runs even when the buffers are empty
/// (no row can be reached): its counts are the frame's.
pub(super) fn run_bands<J>(
    par: Par<'_>,
    depth: &mut [f32],
    tri: &mut [u32],
    bary: &mut [[f32; 2]],
    n: usize,
    job: J,
) -> RasterStats
where
    J: Fn(usize, &mut [f32], &mut [u32], &mut [[f32; 2]]) -> RasterStats + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        let n = n.max(1);
        use rayon::prelude::*;
        if par.threads > 1 && !depth.is_empty() {
            let mut run = move || {
                depth
                    .par_chunks_mut(n)
                    .zip(tri.par_chunks_mut(n))
                    .zip(bary.par_chunks_mut(n))
                    .enumerate()
                    .map(|(b, ((d, t), w))| job(b, d, t, w))
                    .collect::<Vec<_>>()
            };
            let all = match par.pool {
                Some(p) => p.install(run),
                None => run(),
            };
            return all.first().copied().unwrap_or_default();
        }
    }
    let _ = (par.threads, par.pool, n);
    job(0, depth, tri, bary)
}

/// Rows per band: `height / bands` rounded up to a multiple of `align`.
pub(super) fn band_rows(height: u32, bands: usize, align: u32) -> u32 {
    let b = u32::try_from(bands).unwrap_or(u32::MAX).max(1);
    let r = height.div_ceil(b).max(1);
    r.div_ceil(align).saturating_mul(align).max(1)
}

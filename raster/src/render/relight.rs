//! Per-vertex exit radiance for [`Shading::Vertex`](super::Shading::Vertex): the same values
//! as [`Transfer::exit_radiance_into`], bit for bit, computed with the three colour channels
//! side by side (so that the dot products vectorise) and, with `parallel`, in chunks of
//! vertices on the renderer's threads.

use crate::transfer::Transfer;
use core::f32::consts::FRAC_1_PI;
use shlight_core::{Sh, ShRgb};

/// Vertices per parallel job.
pub(super) const RELIGHT_CHUNK: usize = 4096;

/// `⟨light_c, t⟩` for c = r, g, b: per lane the same products and sums, in the same order,
/// as [`Sh::dot`] of each channel.
#[inline(always)]
fn dot_mono<const N: usize>(l: &[[f32; 4]; N], t: &Sh<N>) -> [f32; 4] {
    let mut s = [0.0f32; 4];
    for (li, &ti) in l.iter().zip(&t.coeffs) {
        for c in 0..4 {
            s[c] += li[c] * ti;
        }
    }
    s
}

/// `⟨light_c, t_c⟩` per channel, as [`ShRgb::dot`].
#[inline(always)]
fn dot_rgb<const N: usize>(l: &[[f32; 4]; N], t: &ShRgb<N>) -> [f32; 4] {
    let mut s = [0.0f32; 4];
    for (i, li) in l.iter().enumerate() {
        let ti = [t.r.coeffs[i], t.g.coeffs[i], t.b.coeffs[i], 0.0];
        for c in 0..4 {
            s[c] += li[c] * ti[c];
        }
    }
    s
}

/// The light's coefficients interleaved by channel, `[r_i, g_i, b_i, 0]`.
fn interleave<const N: usize>(light: &ShRgb<N>) -> [[f32; 4]; N] {
    let mut l = [[0.0f32; 4]; N];
    for (i, li) in l.iter_mut().enumerate() {
        *li = [light.r.coeffs[i], light.g.coeffs[i], light.b.coeffs[i], 0.0];
    }
    l
}

/// Exit radiance of vertices `first..first + out.len()` (as
/// [`Transfer::vertex_radiance`]; vertices past the transfer's end are left alone).
pub(super) fn exit_radiance_chunk<const N: usize>(
    t: &Transfer<N>,
    light: &ShRgb<N>,
    albedo: Option<&[[f32; 3]]>,
    first: usize,
    out: &mut [[f32; 3]],
) {
    let l = interleave(light);
    let end = first.saturating_add(out.len());
    if let Some(tr) = t.mono() {
        let tr = tr.get(first..end.min(tr.len())).unwrap_or(&[]);
        match albedo.and_then(|a| a.get(first..end.min(a.len()))) {
            Some(a) => {
                for ((o, t), a) in out.iter_mut().zip(tr).zip(a) {
                    let d = dot_mono(&l, t);
                    *o = [0, 1, 2].map(|c| a[c] * FRAC_1_PI * d[c]);
                }
            }
            None => {
                for (o, t) in out.iter_mut().zip(tr) {
                    let d = dot_mono(&l, t);
                    *o = [0, 1, 2].map(|c| 1.0 * FRAC_1_PI * d[c]);
                }
            }
        }
    } else if let Some(tr) = t.rgb() {
        let tr = tr.get(first..end.min(tr.len())).unwrap_or(&[]);
        for (o, t) in out.iter_mut().zip(tr) {
            let d = dot_rgb(&l, t);
            *o = [d[0] * FRAC_1_PI, d[1] * FRAC_1_PI, d[2] * FRAC_1_PI];
        }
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

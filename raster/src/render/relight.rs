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

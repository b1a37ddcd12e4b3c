//! Display encoding: exposure, tone maps and the exact sRGB transfer curve.

use super::ToneMap;
use alloc::boxed::Box;
use wide::f32x4;

/// Exposed linear values from this on map to exactly 1 (every curve is within `1e-6` of 1
/// there; it keeps `x²` finite).
const TONE_INPUT_MAX: f32 = 1.0e6;

/// The IEC 61966-2-1 sRGB encoding `[0, 1] → [0, 1]` in `f64`: `12.92 x` up to `0.0031308`,
/// `1.055 x^(1/2.4) − 0.055` above.
#[must_use]
pub fn srgb_encode_f64(x: f64) -> f64 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * libm::pow(x, 1.0 / 2.4) - 0.055
    }
}

/// The IEC 61966-2-1 sRGB decoding (inverse of [`srgb_encode_f64`]): `v / 12.92` up to
/// `0.04045`, `((v + 0.055) / 1.055)^2.4` above.
#[must_use]
pub fn srgb_decode_f64(v: f64) -> f64 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        libm::pow((v + 0.055) / 1.055, 2.4)
    }
}

/// The reference 8-bit sRGB code of a display-linear value: `x` clamped to `[0, 1]` (NaN → 0),
/// encoded in `f64` by [`srgb_encode_f64`], times 255, rounded half up. Slow (one `pow`); the
/// [`SrgbEncoder`] gives the same code for every `f32` input, fast.
#[must_use]
pub fn srgb_u8_reference(x: f32) -> u8 {
    if x.is_nan() || x <= 0.0 {
        return 0;
    }
    if x >= 1.0 {
        return 255;
    }
    let v = srgb_encode_f64(f64::from(x)) * 255.0;
    libm::floor(v + 0.5).clamp(0.0, 255.0) as u8
}

/// Buckets of the fast encoder's first-guess table over `[0, 1]`.
const BUCKETS: usize = 4096;

/// An exact, table-driven sRGB encoder: [`SrgbEncoder::encode`] equals [`srgb_u8_reference`]
/// for every `f32`. It keeps `thresholds[k]`, the smallest `f32` whose reference code is at
/// least `k`, and a 4 097-entry table of the code at each `j/4096`; a value's code is the
/// table's guess advanced past the thresholds it reaches (at most one: consecutive
/// thresholds are at least `1/(255·12.92) ≈ 3.0e-4` apart — the curve's steepest slope is the
/// linear segment's `12.92` — more than a bucket's `1/4096 ≈ 2.4e-4`).
#[derive(Clone, Debug)]
pub struct SrgbEncoder {
    /// `thresholds[k]` for `k = 0..=255`, then `+∞`.
    thresholds: Box<[f32; 257]>,
    /// Code at `j / 4096`, `j = 0..=4096`.
    guess: Box<[u8; BUCKETS + 1]>,
    /// Per bucket `j`, the guess `g = guess[j]` and the one threshold `th =
    /// thresholds[g + 1]` the bucket may hold (`+∞` after 255) packed for the chunked
    /// encoder as `g·2³² + (2³² − bits(th))`: adding a value's bits carries into the guess
    /// exactly when `bits(x) ≥ bits(th)`, which for non-negative floats is `x ≥ th`. Past
    /// `j = 4096` the entry of 255 (so that the chunked encoder indexes it with a mask, not
    /// a clamp).
    next: Box<[u64; 2 * BUCKETS]>,
}

impl Default for SrgbEncoder {
    fn default() -> Self {
        Self::new()
    }
}

impl SrgbEncoder {
    /// Builds the tables from [`srgb_u8_reference`] (about a thousand `pow` calls: the
    /// inverse curve gives each threshold to within a few ulps, which are then stepped).
    #[must_use]
    pub fn new() -> Self {
        let mut t = Box::new([0.0f32; 257]);
        t[256] = f32::INFINITY;
        for (k, slot) in t.iter_mut().enumerate().take(256).skip(1) {
            let y = (k as f64 - 0.5) / 255.0;
            let mut c = srgb_decode_f64(y) as f32;
            let code = |c: f32| usize::from(srgb_u8_reference(c));
            // Step down while still at least k, then up until at least k.
            while c > 0.0 && code(c) >= k {
                c = next_down(c);
            }
            while code(c) < k {
                c = next_up(c);
            }
            *slot = c;
        }
        let mut guess = Box::new([0u8; BUCKETS + 1]);
        for (j, g) in guess.iter_mut().enumerate() {
            *g = srgb_u8_reference(j as f32 / BUCKETS as f32);
        }
        // Every threshold is positive (bits ≥ 1), so `2³² − bits` fits in 32 bits.
        let pack = |g: u8, th: f32| (u64::from(g) << 32) + ((1u64 << 32) - u64::from(th.to_bits()));
        let mut next = Box::new([pack(255, f32::INFINITY); 2 * BUCKETS]);
        for (n, &g) in next.iter_mut().zip(guess.iter()) {
            let th = t.get(usize::from(g) + 1).copied().unwrap_or(f32::INFINITY);
            *n = pack(g, th);
        }
        Self {
            thresholds: t,
            guess,
            next,
        }
    }

    /// The 8-bit sRGB code of display-linear `x` (see [`srgb_u8_reference`]: clamped to
    /// `[0, 1]`, NaN → 0), exactly.
    #[inline]
    #[must_use]
    pub fn encode(&self, x: f32) -> u8 {
        // NaN is neither greater nor less: treated as 0.
        if x.is_nan() || x <= 0.0 {
            return 0;
        }
        if x >= 1.0 {
            return 255;
        }
        // x·4096 is exact (a power of two), so the bucket is exact too; a bucket holds at
        // most one threshold, so one comparison finishes the code (branch-free).
        let j = ((x * BUCKETS as f32) as u32 as usize).min(BUCKETS);
        let g = usize::from(self.guess.get(j).copied().unwrap_or(255));
        let t = self.thresholds.get(g + 1).copied().unwrap_or(f32::INFINITY);
        (g + usize::from(x >= t)).min(255) as u8
    }

    /// The buckets `⌊x·4096⌋` of a chunk of values in `[0, 1]` for [`SrgbEncoder::pixels`]
    /// (`x·4096` is exact, a power of two, and in `[0, 4096]`: truncation is the floor), four
    /// lanes at a time.
    #[inline(always)]
    fn buckets(v: &[f32; CHUNK]) -> [i32; CHUNK] {
        let mut j = [0i32; CHUNK];
        for (j, x) in j.chunks_exact_mut(4).zip(v.chunks_exact(4)) {
            let x: [f32; 4] = x.try_into().unwrap_or([0.0; 4]);
            let t = (f32x4::from(x) * f32x4::splat(BUCKETS as f32)).fast_trunc_int();
            j.copy_from_slice(&t.to_array());
        }
        j
    }

    /// The opaque pixels of the first `out.len()` (at most [`CHUNK`]) values of three
    /// channels: per value
    /// [`SrgbEncoder::encode`] without its range checks, for values already in `[0, 1]` and
    /// not `−0` (a tone map's output) — the same codes there (`0` at `0`, whose bucket's
    /// guess is 0 and the first threshold positive; `255` at `1`, whose guess is 255 and the
    /// next threshold `+∞`); outside that range the codes are unspecified (the index is
    /// masked, never out of bounds). Each bucket's guess `g` and next threshold `th` are
    /// packed as `g·2³² + (2³² − bits(th))`, so that adding a value's bits carries exactly
    /// when `x ≥ th`; each pixel (`r | g << 8 | b << 16 | 255 << 24`, the bytes of a
    /// [`PremultipliedColorU8`](tiny_skia::PremultipliedColorU8) as a little-endian `u32`)
    /// is put together in registers (codes stored byte by byte and read back as a vector
    /// stall on store forwarding), four at a time — in SIMD lanes where the target has the
    /// integer vector instructions for it (AVX2) — and each four stored at once.
    #[inline(always)]
    pub(crate) fn pixels(
        &self,
        [r, g, b]: [&[f32; CHUNK]; 3],
        out: &mut [tiny_skia::PremultipliedColorU8],
    ) {
        let (jr, jg, jb) = (Self::buckets(r), Self::buckets(g), Self::buckets(b));
        let next: &[u64; 2 * BUCKETS] = &self.next;
        let code = |x: f32, j: i32| {
            ((next[j as usize & (2 * BUCKETS - 1)] + u64::from(x.to_bits())) >> 32) as u32
        };
        let quad = |q: usize| -> [u32; 4] {
            let mut px = [0u32; 4];
            for (l, p) in px.iter_mut().enumerate() {
                let i = (4 * q + l) % CHUNK;
                let c = code(r[i], jr[i]) | code(g[i], jg[i]) << 8 | code(b[i], jb[i]) << 16;
                *p = c | 0xFF00_0000;
            }
            px
        };
        // Four pixels at a time, each four put together before they are stored (so the
        // compiler can build them in SIMD lanes without checking `out` against the inputs).
        let n = out.len().min(CHUNK);
        let (whole, rest) = out.split_at_mut(n / 4 * 4);
        for (q, o) in whole.chunks_exact_mut(4).enumerate() {
            let px: [tiny_skia::PremultipliedColorU8; 4] = bytemuck::cast(quad(q));
            o.copy_from_slice(&px);
        }
        let rest = rest.get_mut(..n % 4).unwrap_or(&mut []);
        if !rest.is_empty() {
            let px: [tiny_skia::PremultipliedColorU8; 4] = bytemuck::cast(quad(n / 4));
            rest.copy_from_slice(px.get(..rest.len()).unwrap_or(&[]));
        }
    }

    /// The thresholds: entry `k` is the smallest `f32` with code `k` or more (`k = 1..=255`).
    #[must_use]
    pub fn thresholds(&self) -> &[f32] {
        self.thresholds.get(1..256).unwrap_or(&[])
    }
}

fn next_up(x: f32) -> f32 {
    if x < 0.0 {
        return 0.0;
    }
    f32::from_bits(x.to_bits() + 1)
}

fn next_down(x: f32) -> f32 {
    if x <= 0.0 {
        return 0.0;
    }
    f32::from_bits(x.to_bits() - 1)
}

impl ToneMap {
    /// The display-linear value `[0, 1]` of exposed linear radiance `x`: NaN and negative
    /// values give 0, values from `1e6` on (and +∞) give 1. [`ToneMap::Aces`] is Krzysztof
    /// Narkowicz's 2015 fit of the ACES RRT+ODT, `x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)`,
    /// without his `0.6` pre-scale; [`ToneMap::Reinhard`] is `x / (1 + x)`.
    #[inline]
    #[must_use]
    pub fn apply(self, x: f32) -> f32 {
        if x.is_nan() || x <= 0.0 {
            return 0.0;
        }
        if x >= TONE_INPUT_MAX {
            return 1.0;
        }
        let y = match self {
            Self::None => x,
            Self::Reinhard => x / (1.0 + x),
            Self::Aces => (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14),
        };
        y.clamp(0.0, 1.0)
    }
}

/// Pixels the resolve tone maps and encodes at a time (in plain arrays, so that the tone map
/// vectorises).
pub(crate) const CHUNK: usize = 16;

impl ToneMap {
    /// [`ToneMap::apply`] of `x · scale` for every value of `v`, in place: the same values,
    /// bit for bit, with fewer selects where a curve cannot reach an end on its own:
    /// - every curve is positive for `x > 0` (so only `x > 0` picks between it and 0, which
    ///   also sends NaN to 0);
    /// - ACES exceeds 1 from `x ≈ 3.3` on and tends to `2.51 / 2.43`, or is NaN once `x²`
    ///   overflows, so `min(y, 1)` (`y < 1 ? y : 1`, which takes 1 for NaN) also gives the
    ///   1 that `apply` returns from `TONE_INPUT_MAX` on; the identity likewise;
    /// - Reinhard stays at or below 1 (`fl(1 + x) ≥ x`), so only the `TONE_INPUT_MAX` end
    ///   needs a select (and catches `∞ / ∞`).
    ///
    /// Checked against [`ToneMap::apply`] bit for bit (`chunks_equal_the_scalar_path`).
    #[inline(always)]
    pub(crate) fn apply_chunk(self, scale: f32, v: &mut [f32; CHUNK]) {
        #[inline(always)]
        fn below_one(y: f32) -> f32 {
            if y < 1.0 { y } else { 1.0 }
        }
        #[inline(always)]
        fn positive(x: f32, y: f32) -> f32 {
            if x > 0.0 { y } else { 0.0 }
        }
        match self {
            Self::None => {
                for c in v.iter_mut() {
                    let x = *c * scale;
                    *c = positive(x, below_one(x));
                }
            }
            Self::Reinhard => {
                for c in v.iter_mut() {
                    let x = *c * scale;
                    let y = x / (1.0 + x);
                    *c = positive(x, if x >= TONE_INPUT_MAX { 1.0 } else { y });
                }
            }
            Self::Aces => {
                for c in v.iter_mut() {
                    let x = *c * scale;
                    let y = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
                    *c = positive(x, below_one(y));
                }
            }
        }
    }

    /// [`ToneMap::apply_chunk`] of three chunks (a pixel chunk's channels): one call, one
    /// choice of curve.
    #[inline(always)]
    pub(crate) fn apply_chunks(self, scale: f32, v: [&mut [f32; CHUNK]; 3]) {
        let [r, g, b] = v;
        // One arm per curve, so that each inlined `apply_chunk` is that curve's loop alone.
        // (Plain calls: array `map`s and iterators over arrays are not always inlined.)
        match self {
            Self::None => {
                Self::None.apply_chunk(scale, r);
                Self::None.apply_chunk(scale, g);
                Self::None.apply_chunk(scale, b);
            }
            Self::Reinhard => {
                Self::Reinhard.apply_chunk(scale, r);
                Self::Reinhard.apply_chunk(scale, g);
                Self::Reinhard.apply_chunk(scale, b);
            }
            Self::Aces => {
                Self::Aces.apply_chunk(scale, r);
                Self::Aces.apply_chunk(scale, g);
                Self::Aces.apply_chunk(scale, b);
            }
        }
    }
}

/// Exposure, tone map and encoding of one frame.
#[derive(Clone, Debug)]
pub(crate) struct Display {
    pub(crate) scale: f32,
    pub(crate) tonemap: ToneMap,
    pub(crate) srgb: SrgbEncoder,
    /// sRGB code → display-linear value.
    pub(crate) decode: [f32; 256],
}

impl Display {
    pub(crate) fn new(exposure: f32, tonemap: ToneMap) -> Self {
        let mut decode = [0.0f32; 256];
        for (k, d) in decode.iter_mut().enumerate() {
            *d = srgb_decode_f64(k as f64 / 255.0) as f32;
        }
        Self {
            scale: libm::exp2f(exposure),
            tonemap,
            srgb: SrgbEncoder::new(),
            decode,
        }
    }

    /// Linear radiance → display-linear `[0, 1]`.
    #[inline]
    pub(crate) fn tone(&self, rgb: [f32; 3]) -> [f32; 3] {
        let t = |c: f32| self.tonemap.apply(c * self.scale);
        [t(rgb[0]), t(rgb[1]), t(rgb[2])]
    }

    /// Display-linear → 8-bit sRGB.
    #[inline]
    pub(crate) fn encode(&self, d: [f32; 3]) -> [u8; 3] {
        [
            self.srgb.encode(d[0]),
            self.srgb.encode(d[1]),
            self.srgb.encode(d[2]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate(t: &[f32; CHUNK], k: usize) -> [f32; CHUNK] {
        core::array::from_fn(|i| t[(i + k) % CHUNK])
    }

    /// The chunked tone map and encoder against the scalar ones, bit for bit, over values
    /// spread across every octave and the special ones.
    #[test]
    fn chunks_equal_the_scalar_path() {
        let enc = SrgbEncoder::new();
        let mut vals: alloc::vec::Vec<f32> = alloc::vec![
            0.0,
            -0.0,
            -1.0,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1.0,
            TONE_INPUT_MAX,
            f32::MIN_POSITIVE,
            f32::MAX,
            f32::from_bits(1),
            f32::from_bits(0x0000_ffff),
            -f32::from_bits(1),
            next_down(TONE_INPUT_MAX),
            next_up(TONE_INPUT_MAX),
            f32::from_bits(0x7fc0_0001),
        ];
        let mut s: u32 = 0x9e37_79b9;
        for _ in 0..200_000 {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            // Positive floats from 2^-40 to 2^40, uniform in the bits.
            vals.push(f32::from_bits(0x2b80_0000 + s % 0x2800_0000));
            // And every other positive float, subnormals to `f32::MAX` (where `x²`
            // overflows), either sign.
            let any = s.rotate_left(7) % 0x7f80_0000;
            vals.push(f32::from_bits(any));
            vals.push(-f32::from_bits(any));
        }
        for tm in [ToneMap::None, ToneMap::Reinhard, ToneMap::Aces] {
            for scale in [1.0f32, 0.37, 4.0] {
                for c in vals.chunks(CHUNK) {
                    let mut v = [0.5f32; CHUNK];
                    v.iter_mut().zip(c).for_each(|(v, c)| *v = *c);
                    let mut t = v;
                    tm.apply_chunk(scale, &mut t);
                    let mut px = [tiny_skia::PremultipliedColorU8::TRANSPARENT; CHUNK];
                    // Each channel coded in a different lane of the pixels.
                    let (t1, t2) = (rotate(&t, 5), rotate(&t, 11));
                    enc.pixels([&t, &t1, &t2], &mut px);
                    for (i, p) in px.iter().enumerate() {
                        let code = |t: &[f32; CHUNK], k: usize| enc.encode(t[(i + k) % CHUNK]);
                        assert_eq!(
                            [p.red(), p.green(), p.blue(), p.alpha()],
                            [code(&t, 0), code(&t, 5), code(&t, 11), 255]
                        );
                    }
                    for i in 0..CHUNK {
                        let want = tm.apply(v[i] * scale);
                        assert_eq!(
                            t[i].to_bits(),
                            want.to_bits(),
                            "{tm:?} × {scale} of {}: chunk {} scalar {want}",
                            v[i],
                            t[i]
                        );
                    }
                }
            }
        }
    }
}

//! # shlight-dispatch
//!
//! One job: run a closure compiled for AVX2 when the CPU running it has AVX2, and compiled for
//! the target's baseline otherwise — so that `unsafe`-free crates (`shlight-raster` forbids
//! `unsafe`) get VEX-encoded code on the machines that have it and still run everywhere.
//!
//! ```
//! let xs = [1.0f32, 2.0, 3.0, 4.0];
//! // Compiled twice: for the baseline and with `avx,avx2` enabled; one of them runs.
//! let sum = shlight_dispatch::run(#[inline(always)] |_isa| xs.iter().sum::<f32>());
//! assert_eq!(sum, 10.0);
//! ```
//!
//! The closure gets an [`Isa`]: a token that is a constant in each copy, so that what it
//! chooses costs nothing after inlining. It offers the few instructions the compiler does not
//! produce by itself from `wide`-style bit operations ([`Isa::blendv`], [`Isa::compact8`],
//! [`Isa::sign_mask8`]).
//!
//! ## What it changes, and what it does not
//! Only instruction selection: the AVX2 copy may use VEX encodings, 256-bit registers and the
//! AVX2 integer instructions. It enables neither FMA (Rust never contracts `a * b + c` into a
//! fused multiply-add by itself, and with the `fma` feature off, [`f32::mul_add`] is the same
//! correctly rounded call on both paths) nor anything else that rounds differently, so both
//! copies compute **the same bits** — `shlight-raster` tests its frames bit for bit on both.
//! ([`Isa::blendv`] selects exactly what a bit select does for comparison masks.)
//!
//! ## What gets the AVX2 code
//! Target features reach code only by inlining: the closure's body and whatever it inlines.
//! A function the body calls without inlining runs its one (baseline) copy. Mark the closure
//! `#[inline(always)]` (it is called from both copies, so the compiler would otherwise keep it
//! out of line) and the hot functions under it `#[inline(always)]` too: inside the AVX2 copy
//! the compiler no longer inlines plain `#[inline]` functions (or array iterators' `fold`,
//! `array::map`, `array::from_fn`) as readily as in the baseline build, and each one it keeps
//! out of line is baseline code. Also, what the closure captures are references behind the
//! closure's own pointer, which carry no "does not alias" information: a loop writing
//! through a captured slice while reading others may not vectorise (its overlap checks can
//! fail to form) where the same loop behind a function's `&mut` parameter did — build a few
//! values at a time in registers and store each group (a whole local array copied out with
//! wider loads than its stores stalls on store forwarding).
//!
//! ## When the AVX2 path is taken
//! On `x86_64` with the `std` feature (default) when `std::is_x86_feature_detected!` reports
//! `avx` and `avx2` (which includes the operating system saving the `ymm` registers), unless
//! [`force_baseline`] turned it off. Everywhere else — other architectures, `no_std` builds —
//! [`run`] just calls the closure.
//!
//! Besides, [`prefetch`]: a cache hint for loads coming up (`prefetcht0`, on both paths).
//!
//! ## Safety
//! Eight small `unsafe` blocks (and one in its tests, behind the same check): [`run`] calls
//! the `#[target_feature(enable = "avx,avx2")]` trampoline, which is sound exactly when the
//! CPU has those features — checked right before the call, every call; [`Isa::blendv`],
//! [`Isa::compact8`] and [`Isa::sign_mask8`] call their AVX helpers only through an [`Isa`]
//! that says AVX2, which only that trampoline makes (its field is private), and the helpers
//! reinterpret `[f32; 4]` as `__m128` and `[u32; 8]` as `__m256i` or `__m256`, and back (16
//! or 32 bytes of plain data either way); [`prefetch`] issues `prefetcht0`, part of every
//! `x86_64`, which reads no value and cannot fault. Everything else is safe code.
#![no_std]

#[cfg(feature = "std")]
extern crate std;

use core::sync::atomic::{AtomicBool, Ordering};

/// Which copy of the code [`run`] executes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Path {
    /// Compiled for the target's baseline (SSE2 on `x86_64`).
    Baseline,
    /// Compiled with `avx` and `avx2` enabled.
    Avx2,
}

static BASELINE_FORCED: AtomicBool = AtomicBool::new(false);

/// Makes [`run`] take the baseline path from now on (`true`), or the best the CPU has again
/// (`false`, the default), process-wide. Both paths compute the same bits; this is for
/// measuring one against the other and for testing that they agree.
pub fn force_baseline(on: bool) {
    BASELINE_FORCED.store(on, Ordering::Relaxed);
}

/// The path [`run`] takes now: [`Path::Avx2`] when the CPU has AVX2, the `std` feature is on
/// and [`force_baseline`] is off; [`Path::Baseline`] otherwise.
#[inline]
pub fn path() -> Path {
    if avx2_available() && !BASELINE_FORCED.load(Ordering::Relaxed) {
        Path::Avx2
    } else {
        Path::Baseline
    }
}

/// Whether the CPU (and operating system) support the AVX2 path, whatever [`force_baseline`]
/// says. Always `false` without the `std` feature and off `x86_64`.
#[inline]
pub fn avx2_available() -> bool {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        std::is_x86_feature_detected!("avx") && std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
    {
        false
    }
}

/// Which copy of the code is running, for the closure [`run`] calls: a constant in each copy
/// once inlined, so that choices made on it fold away. Only [`run`] makes one that says AVX2;
/// [`Isa::BASELINE`] is always valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Isa {
    avx2: bool,
}

impl Isa {
    /// The baseline copy's token (valid on every CPU).
    pub const BASELINE: Self = Self { avx2: false };

    /// The path this token stands for.
    #[inline(always)]
    #[must_use]
    pub fn path(self) -> Path {
        if self.avx2 {
            Path::Avx2
        } else {
            Path::Baseline
        }
    }

    /// Lane by lane `mask ? t : f`, by each mask lane's sign bit, as one `blendvps` — on the
    /// AVX2 copy; `None` on the baseline one, where the caller's own bit select (`(t & m) |
    /// (f & !m)`, e.g. `wide`'s `blend`, which is what the baseline has) is the same for the
    /// masks comparisons give, all ones or all zeros per lane. (`wide` compiles `blend` to
    /// `blendvps` only when the whole build enables SSE4.1.)
    #[inline(always)]
    #[must_use]
    pub fn blendv(self, mask: [f32; 4], t: [f32; 4], f: [f32; 4]) -> Option<[f32; 4]> {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: an `Isa` with `avx2` set is made only by `run` after
            // `is_x86_feature_detected!` found AVX (which includes SSE4.1's `blendvps`).
            #[allow(unsafe_code)]
            return Some(unsafe { blendv_avx(mask, t, f) });
        }
        let _ = (mask, t, f);
        None
    }

    /// The entries of `v` whose bit is set in `mask` (bit `i` for `v[i]`; bits past 7 are
    /// ignored), moved to the front in their order, followed by the others in theirs, and
    /// how many were selected: e.g. mask `0b1010` gives `[v[1], v[3], v[0], v[2], v[4], …]`
    /// and 2. One `vpermd` with a control from a 256-entry table (`vpmovzxbd`) on the AVX2
    /// copy; eight table-indexed loads on the baseline one. The same result on both.
    #[inline(always)]
    #[must_use]
    pub fn compact8(self, mask: u32, v: [u32; 8]) -> ([u32; 8], usize) {
        let row = &COMPACT8[(mask & 0xFF) as usize];
        let count = usize::from(row.count);
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: an `Isa` with `avx2` set is made only by `run` after
            // `is_x86_feature_detected!` found AVX2 (`vpermd`, `vpmovzxbd`).
            #[allow(unsafe_code)]
            return (unsafe { compact8_avx2(v, row.order) }, count);
        }
        (
            core::array::from_fn(|j| v[usize::from(row.order[j] & 7)]),
            count,
        )
    }

    /// Bit `i` set when lane `i` of `v` has its sign bit (bit 31) set: one `vmovmskps` on
    /// the AVX2 copy, shifts and ors on the baseline one. E.g. the lanes of a comparison
    /// mask (all ones or all zeros) to a bit mask.
    #[inline(always)]
    #[must_use]
    pub fn sign_mask8(self, v: [u32; 8]) -> u32 {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: as for `compact8` (AVX's `vmovmskps`).
            #[allow(unsafe_code)]
            return unsafe { sign_mask8_avx(v) };
        }
        let mut m = 0;
        for (i, x) in v.iter().enumerate() {
            m |= (x >> 31) << i;
        }
        m
    }
}

/// A row of [`COMPACT8`]: lane order and how many lanes are selected.
struct Compact {
    order: [u8; 8],
    count: u8,
}

/// Row `m`: the lanes whose bit is set in `m`, in order, then the others (see
/// [`Isa::compact8`]), and their number.
const COMPACT8: [Compact; 256] = {
    let mut t = [const {
        Compact {
            order: [0; 8],
            count: 0,
        }
    }; 256];
    let mut m = 0;
    while m < 256 {
        let mut k = 0;
        let mut pass = 0;
        while pass < 2 {
            let mut i = 0;
            while i < 8 {
                if ((m >> i) & 1 == 1) == (pass == 0) {
                    t[m].order[k] = i as u8;
                    k += 1;
                }
                i += 1;
            }
            if pass == 0 {
                t[m].count = k as u8;
            }
            pass += 1;
        }
        m += 1;
    }
    t
};

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx,avx2")]
#[inline]
fn compact8_avx2(v: [u32; 8], order: [u8; 8]) -> [u32; 8] {
    use core::arch::x86_64::{
        __m256i, _mm_cvtsi64_si128, _mm256_cvtepu8_epi32, _mm256_permutevar8x32_epi32,
    };
    let control = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(i64::from_le_bytes(order)));
    // SAFETY: `[u32; 8]` and `__m256i` are both 32 bytes of plain data, any bit pattern valid.
    #[allow(unsafe_code)]
    unsafe {
        let x = core::mem::transmute::<[u32; 8], __m256i>(v);
        core::mem::transmute::<__m256i, [u32; 8]>(_mm256_permutevar8x32_epi32(x, control))
    }
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx")]
#[inline]
fn sign_mask8_avx(v: [u32; 8]) -> u32 {
    use core::arch::x86_64::{__m256, _mm256_movemask_ps};
    // SAFETY: `[u32; 8]` and `__m256` are both 32 bytes of plain data, any bit pattern valid.
    #[allow(unsafe_code)]
    let x = unsafe { core::mem::transmute::<[u32; 8], __m256>(v) };
    _mm256_movemask_ps(x).cast_unsigned()
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx")]
#[inline]
fn blendv_avx(mask: [f32; 4], t: [f32; 4], f: [f32; 4]) -> [f32; 4] {
    use core::arch::x86_64::{__m128, _mm_blendv_ps};
    // SAFETY: `[f32; 4]` and `__m128` are both 16 bytes of plain data, any bit pattern valid.
    #[allow(unsafe_code)]
    unsafe {
        let v = |a: [f32; 4]| core::mem::transmute::<[f32; 4], __m128>(a);
        core::mem::transmute::<__m128, [f32; 4]>(_mm_blendv_ps(v(f), v(t), v(mask)))
    }
}

/// Asks the processor to bring the cache lines of `*r` into its caches ahead of a load
/// (`prefetcht0` on `x86_64`, on both paths; nothing elsewhere). Only a hint: it changes
/// no value and never faults.
#[inline(always)]
pub fn prefetch<T>(r: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let p = (r as *const T).cast::<i8>();
        let mut off = 0;
        while off < size_of::<T>().max(1) {
            // SAFETY: `prefetcht0` is SSE, part of every `x86_64`; it reads no value and
            // cannot fault, whatever the address (and `wrapping_add` keeps the arithmetic
            // defined).
            #[allow(unsafe_code)]
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(off));
            }
            off += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = r;
}

/// Runs `f` through the copy compiled for [`path`], handing it that copy's [`Isa`]: the same
/// result on either path (see the crate docs for why, and for what gets compiled twice). Each
/// path's copy is one function of its own, never inlined into the caller (so that what was
/// one out-of-line function before stays one, whichever path runs). Costs three relaxed atomic
/// loads (the feature cache and the override), a branch and a call.
#[inline(always)]
pub fn run<R, F: FnOnce(Isa) -> R>(f: F) -> R {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if path() == Path::Avx2 {
        // SAFETY: `path()` returned `Avx2` only because `is_x86_feature_detected!` found
        // `avx` and `avx2` on this CPU, the features the trampoline is compiled with.
        #[allow(unsafe_code)]
        return unsafe { avx2(f) };
    }
    baseline(f)
}

#[inline(never)]
fn baseline<R, F: FnOnce(Isa) -> R>(f: F) -> R {
    f(Isa::BASELINE)
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx,avx2")]
#[inline(never)]
fn avx2<R, F: FnOnce(Isa) -> R>(f: F) -> R {
    f(Isa { avx2: true })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[inline(always)]
    fn work(xs: &[f32]) -> [u32; 8] {
        let mut acc = [0.0f32; 8];
        for (k, &x) in xs.iter().enumerate() {
            let a = &mut acc[k % 8];
            *a = *a * 0.999 + x / (x + 1.5);
        }
        acc.map(f32::to_bits)
    }

    #[test]
    fn both_paths_give_the_same_bits() {
        let xs: [f32; 37] = core::array::from_fn(|i| 1.0 / (i as f32 + 0.37));
        let fast = run(
            #[inline(always)]
            |isa| (work(&xs), isa.path()),
        );
        force_baseline(true);
        assert_eq!(path(), Path::Baseline);
        let slow = run(
            #[inline(always)]
            |isa| (work(&xs), isa.path()),
        );
        force_baseline(false);
        assert_eq!(fast.0, slow.0);
        assert_eq!(slow.1, Path::Baseline);
        assert_eq!(fast.1 == Path::Avx2, avx2_available());
        assert_eq!(path() == Path::Avx2, avx2_available());
    }

    #[test]
    fn prefetch_changes_nothing() {
        let big = [7u8; 300];
        prefetch(&big);
        prefetch(&());
        assert!(big.iter().all(|&b| b == 7));
    }

    /// `f` run straight through the AVX2 trampoline, `None` when the CPU lacks AVX2 (`run`
    /// may be forced to the baseline by another test meanwhile).
    fn on_avx2<R>(f: impl FnOnce(Isa) -> R) -> Option<R> {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if avx2_available() {
            // SAFETY: the CPU has AVX and AVX2 (checked just above).
            #[allow(unsafe_code)]
            return Some(unsafe { avx2(f) });
        }
        let _ = f;
        None
    }

    #[test]
    fn blendv_picks_by_the_sign_bit_like_a_bit_select() {
        let m = [f32::from_bits(u32::MAX), 0.0, f32::from_bits(u32::MAX), 0.0];
        let (t, f) = ([1.0, 2.0, 3.0, 4.0], [-1.0, -2.0, -3.0, -4.0]);
        assert_eq!(Isa::BASELINE.blendv(m, t, f), None);
        if let Some(got) = on_avx2(|isa| isa.blendv(m, t, f)) {
            assert_eq!(got, Some([1.0, -2.0, 3.0, -4.0]));
        }
    }

    /// Every mask (and bits past the eighth ignored), on both paths, against the definition:
    /// the selected entries in order, then the others in order, and their count.
    #[test]
    fn compact8_moves_the_selected_entries_to_the_front() {
        let v = [10, 11, 12, 13, 14, 15, 16, 17];
        for mask in 0..1024u32 {
            let mut want = [0u32; 8];
            let mut k = 0;
            for selected in [true, false] {
                for (i, &x) in v.iter().enumerate() {
                    if (mask >> i & 1 == 1) == selected {
                        want[k] = x;
                        k += 1;
                    }
                }
            }
            let count = (mask & 0xFF).count_ones() as usize;
            assert_eq!(
                Isa::BASELINE.compact8(mask, v),
                (want, count),
                "mask {mask:#b}"
            );
            if let Some(got) = on_avx2(|isa| isa.compact8(mask, v)) {
                assert_eq!(got, (want, count), "mask {mask:#b}, AVX2");
            }
        }
        let (front, n) = Isa::BASELINE.compact8(0b1010, v);
        assert_eq!((&front[..3], n), (&[11, 13, 10][..], 2));
    }

    /// Every single-bit and a spread of mixed lanes, on both paths.
    #[test]
    fn sign_mask8_collects_the_sign_bits() {
        for bits in (0..256u32).chain([0x1234, 0xFFFF_FF00]) {
            let v: [u32; 8] = core::array::from_fn(|i| {
                let low = 0x7FFF_FFFF ^ (bits.wrapping_mul(2_654_435_761) >> i);
                if bits >> i & 1 == 1 {
                    low | 1 << 31
                } else {
                    low & !(1 << 31)
                }
            });
            assert_eq!(Isa::BASELINE.sign_mask8(v), bits & 0xFF, "{bits:#x}");
            if let Some(got) = on_avx2(|isa| isa.sign_mask8(v)) {
                assert_eq!(got, bits & 0xFF, "{bits:#x}, AVX2");
            }
        }
    }
}

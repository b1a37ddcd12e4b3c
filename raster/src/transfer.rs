//! PRT transfer: the precompute of diffuse unshadowed, shadowed and interreflected transfer
//! per vertex (seed §6.2, eqs. 48–61), its application to a light, and the transfer file.
//!
//! ## What is computed
//! For a vertex at `x` with unit normal `n` (all three in the real SH basis of
//! `CONVENTIONS.md`, order 2 = 9 or order 3 = 16 coefficients, `N` of [`Sh<N>`]):
//!
//! - **Unshadowed** (DU, eq. 55): `T = ∫ max(n·ω, 0) y(ω) dω`, one channel.
//! - **Shadowed** (DS, eq. 57): `T = ∫ max(n·ω, 0) V(x, ω) y(ω) dω`, one channel, with
//!   `V = 1` when the ray from `x` toward `ω` escapes the mesh.
//! - **Interreflected** (IR, eqs. 58–61 with the erratum of `CONVENTIONS.md`), three channels
//!   with the albedo `ρ` baked in: `T₀ = ρ(x) T_DS(x)` and, per bounce,
//!   `T_{k+1}(x) = T₀(x) + ρ(x)/π ∫ max(n·ω, 0) (1 − V(x, ω)) T_k(x_ω) dω`, where `x_ω` is the
//!   first point the blocked ray hits and `T_k(x_ω)` is interpolated barycentrically from the
//!   hit triangle's vertices. After `B` bounces `T = T₀ + K T₀ + … + K^B T₀`: each bounce is
//!   counted once. `T_k` already carries the albedo of the point it belongs to, so the hit
//!   point's `ρ(x_ω)/π` is inside the interpolated `T_k(x_ω)/π` (interpolating `ρT` rather
//!   than multiplying interpolants: the radiance is what is interpolated).
//!
//! ## Applying a light (radiance and π)
//! With an RGB light `L` (radiance, expanded in the same basis), the exit radiance of a vertex
//! is [`Transfer::exit_radiance`]:
//!
//! - DU, DS: `ρ/π · ⟨L, T⟩` per channel (`ρ` given at apply time, so it can change);
//! - IR: `⟨L_c, T_c⟩/π` per channel `c` (`ρ` is baked in).
//!
//! The white furnace holds: `L = 1` is `L₀₀ = √(4π)`, so `⟨L, T⟩ = √(4π) T₀₀ = π` for an
//! unoccluded vertex and the radiance is `ρ`; with `ρ = 1` and every bounce, IR gives 1
//! everywhere (the exact solution), and after `B` bounces `1 − β^{B+1}` or better, `β` the
//! largest blocked fraction of any vertex.
//!
//! ## Sampling
//! All vertices share one [`SampleSet`]: `S = k²` stratified cosine-weighted directions about
//! `+z` with their basis rows evaluated once, each turned into the vertex's frame (its normal
//! as `+z`, a per-vertex pseudo-random azimuth — see [`SampleSet`] for why and how the
//! local-frame sum is rotated exactly). A ray starts at the vertex moved along its normal by
//! [`TransferOptions::ray_offset`] times the bounding-box diagonal and goes out into the normal's
//! hemisphere. So a precompute depends only on the mesh, the caster, and the options: the same
//! bits for any thread count, chunk size, interruption and resumption, and on every run.
//!
//! For the interreflected kind, the ray pass stores for every vertex which vertices its
//! blocked rays landed next to and with what barycentric weight, merged per vertex (8 bytes an
//! entry), so that bounces need no more rays: each bounce is a sparse matrix–vector product.
//! Measured on the bunny at 1 024 samples: 5.6 % of the 1.88 M rays are blocked, their 105 779
//! hits merge into 71 327 entries (0.57 MB), and three bounces take 3 ms — where retracing
//! would cost a closest-hit ray pass per bounce. For `dragon_vrip_res2` at 256 samples (25.7 M
//! rays; not measured yet): if a quarter of the rays are blocked and their hits merge as the
//! bunny's do at 256 samples (1.4 entries a hit), about 70 MB. Storing wins by far.
//!
//! ## Running it
//! [`precompute()`] (no `std` needed, single-threaded without the `parallel` feature) traces
//! against any [`RayCaster`](crate::ray::RayCaster) that is `Sync`, in parallel over chunks of
//! vertices with `parallel` (rayon's current pool), with a progress callback and cancellation
//! in [`Control`]. With `std`, [`precompute_to_file`] also checkpoints every completed chunk
//! to `<output>.ckpt`, resumes from it when called again with the same inputs, and writes the
//! [transfer file](mod@file) atomically at the end.

mod apply;
#[cfg(feature = "std")]
mod checkpoint;
pub mod file;
mod precompute;
mod samples;

pub use file::{FileHeader, FormatError};
pub use precompute::precompute;
#[cfg(feature = "std")]
pub use precompute::precompute_to_file;
pub use samples::SampleSet;

use alloc::vec::Vec;
use core::fmt;
use core::ops::ControlFlow;
use core::sync::atomic::AtomicBool;
use shlight_core::{Sh, ShRgb};

/// Which transfer function is computed (seed §6.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TransferKind {
    /// Diffuse unshadowed, eq. 55: the clamped cosine about the normal. One channel.
    Unshadowed,
    /// Diffuse shadowed, eq. 57: the clamped cosine times visibility. One channel.
    Shadowed,
    /// Diffuse interreflected, eqs. 58–61: shadowed plus bounced light, albedo baked in.
    /// Three channels (RGB).
    Interreflected,
}

impl TransferKind {
    /// The kind's code in the transfer file: 0, 1, 2.
    #[inline]
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            Self::Unshadowed => 0,
            Self::Shadowed => 1,
            Self::Interreflected => 2,
        }
    }

    /// The kind with file code `code`, or `None`.
    #[inline]
    #[must_use]
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Unshadowed),
            1 => Some(Self::Shadowed),
            2 => Some(Self::Interreflected),
            _ => None,
        }
    }

    /// Channels of this kind's transfer: 1 (DU, DS) or 3 (IR).
    #[inline]
    #[must_use]
    pub const fn channels(self) -> u8 {
        match self {
            Self::Interreflected => 3,
            _ => 1,
        }
    }
}

/// What to compute. Plain data; start from a named constructor or [`Default`] (shadowed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransferOptions {
    /// The transfer function.
    pub kind: TransferKind,
    /// Samples (rays) per vertex: a perfect square `k²`. Default
    /// [`TransferOptions::DEFAULT_SAMPLES`].
    pub samples: u32,
    /// Interreflection bounces `B` (IR only; must be 0 for DU and DS). At most
    /// [`TransferOptions::MAX_BOUNCES`].
    pub bounces: u32,
    /// Seed of the sample jitter and the per-vertex azimuths.
    pub seed: u64,
    /// Ray origins are moved off the surface along the vertex normal by this fraction of the
    /// mesh's bounding-box diagonal (so the transfer does not change when the mesh is scaled).
    /// Default [`TransferOptions::DEFAULT_RAY_OFFSET`]; finite and in `[0, 0.01]`.
    pub ray_offset: f32,
}

impl TransferOptions {
    /// 1 024 samples per vertex (32 × 32 strata).
    pub const DEFAULT_SAMPLES: u32 = 1_024;
    /// 3 bounces.
    pub const DEFAULT_BOUNCES: u32 = 3;
    /// The most bounces accepted: 256 (with `ρ ≤ 1` the series has long converged).
    pub const MAX_BOUNCES: u32 = 256;
    /// `1e-5` of the bounding-box diagonal: about a hundred `f32` ulps of the largest
    /// coordinate (well clear of the rounding of positions and intersections), and orders of
    /// magnitude below the thickness of the thin parts of a scanned model, so nothing leaks
    /// through them.
    pub const DEFAULT_RAY_OFFSET: f32 = 1e-5;
    /// The default seed.
    pub const DEFAULT_SEED: u64 = 0x5348_4c49_4748_5421;

    /// Unshadowed (DU) with the defaults.
    #[must_use]
    pub const fn unshadowed() -> Self {
        Self {
            kind: TransferKind::Unshadowed,
            samples: Self::DEFAULT_SAMPLES,
            bounces: 0,
            seed: Self::DEFAULT_SEED,
            ray_offset: Self::DEFAULT_RAY_OFFSET,
        }
    }

    /// Shadowed (DS) with the defaults.
    #[must_use]
    pub const fn shadowed() -> Self {
        Self {
            kind: TransferKind::Shadowed,
            ..Self::unshadowed()
        }
    }

    /// Interreflected (IR) with `bounces` bounces and the other defaults.
    #[must_use]
    pub const fn interreflected(bounces: u32) -> Self {
        Self {
            kind: TransferKind::Interreflected,
            bounces,
            ..Self::unshadowed()
        }
    }

    /// The same options with `samples` samples per vertex.
    #[must_use]
    pub const fn with_samples(self, samples: u32) -> Self {
        Self { samples, ..self }
    }

    /// Checks every field; see [`TransferError::InvalidOption`].
    ///
    /// # Errors
    /// The first bad field: samples not a perfect square, bounces on a non-IR kind or above
    /// [`TransferOptions::MAX_BOUNCES`], a ray offset that is NaN, negative or above `0.01`.
    pub fn validate(&self) -> Result<(), TransferError> {
        let bad = |option, reason| Err(TransferError::InvalidOption { option, reason });
        if self.kind != TransferKind::Interreflected && self.bounces != 0 {
            return bad("bounces", "only the interreflected kind has bounces");
        }
        if self.bounces > Self::MAX_BOUNCES {
            return bad("bounces", "at most TransferOptions::MAX_BOUNCES (256)");
        }
        if !(self.ray_offset.is_finite() && (0.0..=0.01).contains(&self.ray_offset)) {
            return bad("ray_offset", "must be finite and in [0, 0.01]");
        }
        match samples::exact_sqrt(self.samples) {
            Some(k) if (1..=shlight_core::sampling::MAX_K).contains(&k) => Ok(()),
            _ => bad(
                "samples",
                "must be a perfect square k² (k = 1..=65535), e.g. 256, 1024, 4096",
            ),
        }
    }

    /// Stages of the precompute: 1 (the direct pass) plus one per bounce.
    #[must_use]
    pub const fn stages(&self) -> u32 {
        1 + match self.kind {
            TransferKind::Interreflected => self.bounces,
            _ => 0,
        }
    }
}

impl Default for TransferOptions {
    fn default() -> Self {
        Self::shadowed()
    }
}

/// How a precompute reports progress and is cancelled, and how it splits the work. Start from
/// [`Default`] (no callback, default chunking).
pub struct Control<'a> {
    /// Called on the calling thread after every wave of chunks, with `done` increasing;
    /// returning [`ControlFlow::Break`] cancels. (`Send` so that the whole call can be moved
    /// into `rayon::ThreadPool::install`.)
    pub progress: Option<&'a mut (dyn FnMut(Progress) -> ControlFlow<()> + Send)>,
    /// Polled by the workers before every vertex: set it (from any thread) to cancel.
    pub cancel: Option<&'a AtomicBool>,
    /// Vertices per chunk, the unit of parallel work and of checkpointing (default 32; `0` is
    /// taken as 1). The result does not depend on it; a checkpoint is only resumed with the
    /// same value.
    pub chunk_vertices: u32,
    /// Chunks per wave: workers run a wave in parallel, then the calling thread records it and
    /// reports progress. `0` (the default) picks 8 per worker thread.
    pub wave_chunks: u32,
}

impl Control<'_> {
    /// The default chunk size, 32 vertices.
    pub const DEFAULT_CHUNK_VERTICES: u32 = 32;
}

impl Default for Control<'_> {
    fn default() -> Self {
        Self {
            progress: None,
            cancel: None,
            chunk_vertices: Self::DEFAULT_CHUNK_VERTICES,
            wave_chunks: 0,
        }
    }
}

impl fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Control")
            .field("progress", &self.progress.as_ref().map(|_| "callback"))
            .field("cancel", &self.cancel)
            .field("chunk_vertices", &self.chunk_vertices)
            .field("wave_chunks", &self.wave_chunks)
            .finish()
    }
}

/// Progress of a precompute, in vertex-stages: every vertex is done once per stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// The stage running: 0 is the direct pass (DU/DS, and the ray pass of IR), `k ≥ 1` is
    /// bounce `k`.
    pub stage: u32,
    /// Number of stages, [`TransferOptions::stages`].
    pub stages: u32,
    /// Vertex-stages done (including any restored from a checkpoint).
    pub done: u64,
    /// Vertex-stages in all, `vertices × stages`.
    pub total: u64,
}

/// What a precompute did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PrecomputeReport {
    /// Rays traced by this call (0 for DU; fewer than `vertices × samples` when resumed).
    pub rays: u64,
    /// Of those, rays that hit the mesh.
    pub blocked: u64,
    /// Interreflection gather entries (vertex, weight) kept for the bounces, 8 bytes each.
    pub gather_entries: u64,
    /// Vertex-stages restored from a checkpoint instead of computed.
    pub resumed: u64,
    /// Whether a checkpoint was found but belonged to other inputs and was discarded.
    pub discarded_checkpoint: bool,
}

/// Transfer coefficients, one entry per vertex.
#[derive(Clone, Debug, PartialEq)]
pub enum TransferData<const N: usize> {
    /// One channel (DU, DS).
    Mono(Vec<Sh<N>>),
    /// Three channels (IR).
    Rgb(Vec<ShRgb<N>>),
}

impl<const N: usize> TransferData<N> {
    /// Number of vertices.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::Mono(v) => v.len(),
            Self::Rgb(v) => v.len(),
        }
    }

    /// Whether there are no vertices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Channels: 1 or 3.
    #[must_use]
    pub fn channels(&self) -> u8 {
        match self {
            Self::Mono(_) => 1,
            Self::Rgb(_) => 3,
        }
    }
}

/// Where a transfer came from: everything that determines it besides the caster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransferInfo {
    /// The transfer function.
    pub kind: TransferKind,
    /// Bounces (0 unless IR).
    pub bounces: u32,
    /// Samples per vertex.
    pub samples: u32,
    /// Seed of the samples.
    pub seed: u64,
    /// Ray offset, relative to the bounding-box diagonal.
    pub ray_offset: f32,
    /// [`Mesh::content_hash`](crate::Mesh::content_hash) of the mesh it was computed for.
    pub mesh_hash: u64,
}

/// A per-vertex transfer of order 2 (`N = 9`) or 3 (`N = 16`), with where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Transfer<const N: usize> {
    info: TransferInfo,
    data: TransferData<N>,
}

impl<const N: usize> Transfer<N> {
    /// Pairs data with its description.
    ///
    /// # Errors
    /// [`TransferError::InvalidOption`] when the channels do not match the kind (1 for DU and
    /// DS, 3 for IR) or a non-IR kind has bounces.
    pub fn from_parts(info: TransferInfo, data: TransferData<N>) -> Result<Self, TransferError> {
        if data.channels() != info.kind.channels() {
            return Err(TransferError::InvalidOption {
                option: "data",
                reason: "1 channel for unshadowed and shadowed, 3 for interreflected",
            });
        }
        if info.kind != TransferKind::Interreflected && info.bounces != 0 {
            return Err(TransferError::InvalidOption {
                option: "bounces",
                reason: "only the interreflected kind has bounces",
            });
        }
        Ok(Self { info, data })
    }

    /// Where it came from.
    #[inline]
    #[must_use]
    pub fn info(&self) -> &TransferInfo {
        &self.info
    }

    /// The coefficients.
    #[inline]
    #[must_use]
    pub fn data(&self) -> &TransferData<N> {
        &self.data
    }

    /// The coefficients, by value.
    #[must_use]
    pub fn into_data(self) -> TransferData<N> {
        self.data
    }

    /// The transfer function.
    #[inline]
    #[must_use]
    pub fn kind(&self) -> TransferKind {
        self.info.kind
    }

    /// Number of vertices.
    #[inline]
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.data.len()
    }

    /// One-channel coefficients (DU, DS), or `None` for IR.
    #[must_use]
    pub fn mono(&self) -> Option<&[Sh<N>]> {
        match &self.data {
            TransferData::Mono(v) => Some(v),
            TransferData::Rgb(_) => None,
        }
    }

    /// Three-channel coefficients (IR), or `None` for DU and DS.
    #[must_use]
    pub fn rgb(&self) -> Option<&[ShRgb<N>]> {
        match &self.data {
            TransferData::Rgb(v) => Some(v),
            TransferData::Mono(_) => None,
        }
    }
}

/// Why a precompute, an application or a transfer file operation failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum TransferError {
    /// An option is out of range.
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// What it must be.
        reason: &'static str,
    },
    /// Cancelled through [`Control`]; no result (a checkpoint, if any, keeps the work done).
    Cancelled,
    /// The ray caster answered with a triangle the mesh does not have, or non-finite
    /// barycentrics: it was built for another mesh.
    InvalidHit {
        /// The vertex whose ray it was.
        vertex: usize,
        /// The triangle index returned.
        triangle: u32,
    },
    /// A vertex normal does not span an orthonormal frame (it is not unit length to within
    /// the rotation tolerance of `shlight_core::rotate`); a validated [`Mesh`](crate::Mesh)
    /// never has one.
    BadNormal {
        /// The vertex.
        vertex: usize,
    },
    /// A per-vertex array has the wrong length.
    LengthMismatch {
        /// What the array is.
        what: &'static str,
        /// Vertices of the transfer.
        expected: usize,
        /// The array's length.
        found: usize,
    },
    /// A transfer file (or checkpoint) is malformed or belongs to something else.
    Format(FormatError),
    /// Reading or writing a file failed.
    #[cfg(feature = "std")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What was being done to it: "read", "write", "append to the checkpoint", …
        action: &'static str,
        /// The error.
        source: std::io::Error,
    },
}

impl From<FormatError> for TransferError {
    fn from(e: FormatError) -> Self {
        Self::Format(e)
    }
}

impl fmt::Display for TransferError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidOption { option, reason } => write!(f, "invalid {option}: {reason}"),
            Self::Cancelled => write!(f, "the precompute was cancelled"),
            Self::InvalidHit { vertex, triangle } => write!(
                f,
                "a ray from vertex {vertex} hit triangle {triangle}, which the mesh does not \
                 have (or with non-finite barycentrics): the ray caster was built for another mesh"
            ),
            Self::BadNormal { vertex } => write!(
                f,
                "the normal of vertex {vertex} is not a unit vector, so it spans no frame"
            ),
            Self::LengthMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what} has {found} entries, the transfer {expected} vertices"
            ),
            Self::Format(e) => write!(f, "{e}"),
            #[cfg(feature = "std")]
            Self::Io {
                path,
                action,
                source,
            } => write!(f, "cannot {action} {}: {source}", path.display()),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for TransferError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Format(e) => Some(e),
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

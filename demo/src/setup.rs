//! What every mesh command shares: the order, the mesh source, the transfer and light settings
//! ([`Common`]), loading the mesh, and the thread pool.

use crate::CliError;
use crate::light_spec::LightSpec;
use shlight_core::window::WindowKind;
use shlight_raster::Mesh;
use shlight_raster::load::{LoadOptions, load};
use shlight_raster::transfer::{TransferKind, TransferOptions};
use std::path::PathBuf;

/// The SH order: the highest band.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Order {
    /// Order 2: bands 0..2, 9 coefficients.
    Two,
    /// Order 3: bands 0..3, 16 coefficients.
    #[default]
    Three,
}

impl Order {
    /// 2 or 3.
    #[must_use]
    pub fn number(self) -> u8 {
        match self {
            Self::Two => 2,
            Self::Three => 3,
        }
    }

    /// Coefficients per channel: 9 or 16.
    #[must_use]
    pub fn coefficients(self) -> usize {
        match self {
            Self::Two => 9,
            Self::Three => 16,
        }
    }
}

/// Where the mesh comes from.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum MeshSource {
    /// The Stanford bunny embedded in `shlight-raster` ([`Mesh::bunny`]).
    #[default]
    Bunny,
    /// A file for [`shlight_raster::load`]: `.obj`, `.ply`, optionally `.gz`.
    File(PathBuf),
}

impl MeshSource {
    /// A short name for messages: `the embedded bunny` or the path.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::Bunny => "the embedded bunny".into(),
            Self::File(p) => p.display().to_string(),
        }
    }
}

/// Settings shared by `render` and `export`: the mesh, its transfer and the light.
#[derive(Clone, Debug, PartialEq)]
pub struct Common {
    /// `--mesh`.
    pub mesh: MeshSource,
    /// `--transfer du|ds|ir` (default `ds`).
    pub transfer: TransferKind,
    /// `--order 2|3` (default 3).
    pub order: Order,
    /// `--samples N` (default 1024, a perfect square).
    pub samples: u32,
    /// `--bounces N` (default 3; used by `ir` only).
    pub bounces: u32,
    /// `--light SPEC` (default [`crate::light_spec::DEFAULT_SPEC`]).
    pub light: LightSpec,
    /// `--light-window laplacian|hanning|lanczos|none` (default Laplacian).
    pub window: Option<WindowKind>,
    /// `--albedo r,g,b` (default `0.8,0.8,0.8`), each in `[0, 1]`.
    pub albedo: [f32; 3],
    /// `--threads N` (`None`: rayon's default, one per core or `RAYON_NUM_THREADS`).
    pub threads: Option<usize>,
}

/// The default albedo, `0.8` grey.
pub const DEFAULT_ALBEDO: [f32; 3] = [0.8; 3];

impl Common {
    /// The precompute options: the kind, samples, bounces for `ir` (0 otherwise), and the
    /// transfer defaults for the seed and ray offset.
    #[must_use]
    pub fn transfer_options(&self) -> TransferOptions {
        TransferOptions {
            kind: self.transfer,
            samples: self.samples,
            bounces: if self.transfer == TransferKind::Interreflected {
                self.bounces
            } else {
                0
            },
            ..TransferOptions::default()
        }
    }
}

/// A loaded mesh, prepared for the transfer kind, and the albedo the shading applies.
#[derive(Debug)]
pub struct Prepared {
    /// The mesh. For `ir` its per-vertex albedo is the file's (white if none) times
    /// `--albedo`, because the interreflected transfer bakes the albedo in.
    pub mesh: Mesh,
    /// The albedo multiplying the mesh's at shading time: `--albedo` for `du`/`ds`, white for
    /// `ir` (already in the transfer).
    pub shading_albedo: [f32; 3],
    /// How long loading took, in seconds.
    pub load_seconds: f64,
    /// Degenerate triangles the loader dropped (0 for the embedded bunny).
    pub dropped_triangles: usize,
    /// Kept triangles repeating an earlier one's vertices, either winding (0 for the bunny).
    pub duplicate_triangles: usize,
}

/// Loads the mesh of `common` and prepares it for its transfer kind (see [`Prepared`]).
///
/// # Errors
/// [`CliError::Failure`] with the loader's message (path and problem) for a file that cannot
/// be read or is not a valid mesh.
pub fn prepare_mesh(common: &Common) -> Result<Prepared, CliError> {
    let t0 = std::time::Instant::now();
    let (mesh, dropped_triangles, duplicate_triangles) = match &common.mesh {
        MeshSource::Bunny => (Mesh::bunny(), 0, 0),
        MeshSource::File(p) => {
            let loaded = load(p, &LoadOptions::default()).map_err(CliError::failure)?;
            let b = &loaded.report.build;
            let duplicates = b.duplicate_triangles + b.back_to_back_triangles;
            (loaded.mesh, b.dropped_triangles(), duplicates)
        }
    };
    let (mesh, shading_albedo) = if common.transfer == TransferKind::Interreflected {
        let a = common.albedo;
        let baked: Vec<[f32; 3]> = match mesh.albedo() {
            Some(v) => v
                .iter()
                .map(|c| [c[0] * a[0], c[1] * a[1], c[2] * a[2]])
                .collect(),
            None => vec![a; mesh.vertex_count()],
        };
        let mesh = mesh.with_albedo(baked).map_err(CliError::failure)?;
        (mesh, [1.0; 3])
    } else {
        (mesh, common.albedo)
    };
    Ok(Prepared {
        mesh,
        shading_albedo,
        load_seconds: t0.elapsed().as_secs_f64(),
        dropped_triangles,
        duplicate_triangles,
    })
}

/// A rayon pool of `threads` threads (`None`: rayon's default count). The commands run inside
/// it, so the precompute and the renderer use exactly these threads.
///
/// # Errors
/// [`CliError::Failure`] when the operating system refuses to start the threads.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| CliError::failure(format!("cannot start the thread pool: {e}")))
}

/// `"N what"` for each count of `counts` that is not zero, in order.
pub(crate) fn nonzero_counts(counts: &[(u64, &str)]) -> Vec<String> {
    counts
        .iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, what)| format!("{n} {what}"))
        .collect()
}

/// Prints what was loaded: `mesh: <source>: V vertices, T triangles`, and how many
/// degenerate triangles the loader dropped and how many repeated ones it kept, if any.
pub fn print_mesh(common: &Common, prepared: &Prepared) {
    let notes = nonzero_counts(&[
        (
            prepared.dropped_triangles as u64,
            "degenerate triangles dropped",
        ),
        (
            prepared.duplicate_triangles as u64,
            "repeated triangles kept",
        ),
    ]);
    let dropped = if notes.is_empty() {
        String::new()
    } else {
        format!(" ({})", notes.join(", "))
    };
    say!(
        "mesh: {}: {} vertices, {} triangles{dropped}",
        common.mesh.describe(),
        prepared.mesh.vertex_count(),
        prepared.mesh.triangle_count()
    );
}

/// The light of `common` as world radiance at its order, printed as
/// `light: <spec> (order N, <window>)`.
///
/// # Errors
/// [`CliError::Failure`] if the window search fails (see
/// [`LightSpec::radiance`](crate::light_spec::LightSpec::radiance); not expected for parsed
/// specs).
pub fn light_radiance(common: &Common) -> Result<crate::light_spec::Radiance, CliError> {
    let r = common
        .light
        .radiance(common.order, common.window)
        .map_err(|e| CliError::failure(format!("--light: {e}")))?;
    let window = match r.window {
        None => "unwindowed".to_string(),
        Some(nn) if nn.strength == 0.0 => format!("{:?} window not needed", nn.kind),
        Some(nn) => format!("{:?} window strength {:.3}", nn.kind, nn.strength),
    };
    say!(
        "light: {} (order {}, {window})",
        common.light.text(),
        common.order.number()
    );
    Ok(r)
}

/// The transfer of the prepared mesh from the cache or the precompute, printed as
/// `transfer: ds, order 3, 1024 samples: cached <path>` or `… computed in … → <path>`.
///
/// # Errors
/// As [`crate::cache::obtain`].
pub fn transfer(common: &Common, prepared: &Prepared) -> Result<crate::cache::Obtained, CliError> {
    use std::io::IsTerminal;
    let options = common.transfer_options();
    let dir = crate::cache::cache_dir();
    let progress = std::io::stderr().is_terminal();
    let got = crate::cache::obtain(&prepared.mesh, common.order, &options, &dir, progress)?;
    let kind = match options.kind {
        TransferKind::Unshadowed => "du".to_string(),
        TransferKind::Shadowed => "ds".to_string(),
        TransferKind::Interreflected => format!("ir with {} bounces", options.bounces),
    };
    let what = format!(
        "transfer: {kind}, order {}, {} samples",
        common.order.number(),
        options.samples
    );
    match &got.origin {
        crate::cache::Origin::Cached => {
            say!("{what}: cached {}", got.path.display());
        }
        crate::cache::Origin::Computed { saved: false, .. } => {
            say!("{what}: computed in {:.3} s, not cached", got.seconds);
        }
        crate::cache::Origin::Computed { resumed, .. } => {
            let resumed = if *resumed > 0 {
                format!(" (resumed {resumed} vertex-stages from a checkpoint)")
            } else {
                String::new()
            };
            say!(
                "{what}: computed in {:.3} s{resumed}, saved {}",
                got.seconds,
                got.path.display()
            );
        }
    }
    Ok(got)
}

//! # shlight-raster
//!
//! Meshes, ray casting, the PRT transfer precompute and a CPU scanline rasterizer, built on
//! [`shlight_core`]:
//! - the triangle mesh ([`Mesh`]: validation, degenerate-triangle handling, angle-weighted
//!   normals, welding, a content hash), a PLY parser over bytes ([`ply`]), the embedded
//!   Stanford bunny ([`Mesh::bunny`]), and with `std` file loading ([`load`]: OBJ, PLY, gzip);
//! - ray casting ([`ray`]: the [`RayCaster`] interface, a watertight brute-force reference;
//!   [`bvh`]: a binned-SAH 8-wide BVH, leaf triangles in packets of eight tested at once, with
//!   any-hit and closest-hit queries, single and batched — like the tile kernels below, also
//!   compiled with AVX2);
//! - the PRT transfer precompute ([`transfer`]: diffuse unshadowed, shadowed and
//!   interreflected transfer of order 2 or 3, deterministic for any thread count, with
//!   progress, cancellation, checkpoint/resume and a documented file format,
//!   `TRANSFER_FORMAT.md`);
//! - a scanline rasterizer ([`raster`]: look-at/perspective camera, near-plane and guard-band
//!   clipping, culling, 8-bit sub-pixel top-left fill rule, depth test, perspective-correct
//!   attributes, a visibility buffer, scissor bands bit-identical to one pass; the hot loops
//!   of the tiled frame in SIMD lanes through `wide`'s safe vector types — SSE2 on x86-64,
//!   NEON, `simd128` where enabled, plain arrays elsewhere — so the crate stays
//!   `#![forbid(unsafe_code)]`; the tile kernels — span drawing, the shaded-plane resolve,
//!   the tone map and sRGB step — compiled a second time with AVX2 and chosen at run time by
//!   [`shlight_dispatch`], which holds the `unsafe` that takes: the same bits on either path);
//! - PRT rendering ([`render`]: vertex, pixel and irradiance shading plus normal and depth
//!   views; exposure, Reinhard and ACES tone maps and exact sRGB into a `tiny_skia::Pixmap`;
//!   colour, gradient or environment background; 1/2/4× supersampling in linear light; row
//!   bands bit-identical for any thread count);
//! - environment maps ([`mod@env`]: lat-long and cube maps, exact solid-angle projection,
//!   irradiance maps, HDR/EXR/PNG loading with `std`).
//!
//! ## Features
//! - `std` (default): file loading ([`load`]: Wavefront OBJ through `tobj`, PLY ASCII and
//!   binary, either gzip-compressed through `flate2`) and `std::error::Error` for the error
//!   types.
//! - `parallel` (default, needs `std`): the transfer precompute runs over vertices and the
//!   renderer over row bands with rayon; results are bit-identical to a single-threaded run.
//!
//! Without `std` the crate is `#![no_std]` + `alloc`: the mesh type, its construction, the
//! PLY parser over an in-memory byte slice ([`ply::parse`]), the embedded bunny, the BVH and
//! the (single-threaded) transfer precompute and its application all work, for example in
//! `wasm32-unknown-unknown`.
//!
//! ## Frames and units
//! - Meshes are in whatever units their file uses; every tolerance in this crate (degenerate
//!   area, weld distance) is **relative to the mesh's bounding box**, so the same mesh scaled
//!   by `1e-3` or `1e3` is processed identically (up to `f32` rounding of the scaled input).
//! - The data shipped with the project is **+Y up** (OBJ/PLY habit); the world frame is
//!   right-handed. Nothing in the mesh code depends on "up" except the documented fallback
//!   normal of an isolated vertex.
//! - Triangles are wound **counter-clockwise seen from the front**: the geometric normal of
//!   `[a, b, c]` is `(b − a) × (c − a)`, and computed vertex normals point to that side.
//!
//! ## MSRV
//! Rust 1.88.
//!
//! ## Example
//! ```
//! use shlight_raster::Mesh;
//! let bunny = Mesh::bunny();
//! assert_eq!(bunny.vertex_count(), 1_839);
//! assert_eq!(bunny.triangle_count(), 3_674);
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

extern crate alloc;
#[cfg(any(test, feature = "std"))]
extern crate std;

mod math;

pub mod aabb;
pub mod bvh;
pub mod env;
#[cfg(feature = "std")]
pub mod fsio;
pub mod hash;
#[cfg(feature = "std")]
pub mod load;
pub mod mesh;
pub mod ply;
pub mod raster;
pub mod ray;
pub mod render;
pub mod transfer;

pub use aabb::Aabb;
pub use bvh::Bvh;
pub use env::{CubeMap, EnvError, EnvProjection, Face, LatLong, RgbImage, TexelReport};
pub use mesh::{BUNNY_OBJ, BuildOptions, BuildReport, Mesh, MeshData, MeshError, NormalSource};
pub use ray::{Hit, Ray, RayCaster};
pub use shlight_core as core_sh;
pub use shlight_core::Vec3;

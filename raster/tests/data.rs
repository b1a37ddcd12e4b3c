//! The real data in `../shared/data` (see its README.md). Ignored by default; CI runs them
//! with `--ignored`. The directory is `$SHLIGHT_DATA_DIR` if set, else
//! `$CARGO_MANIFEST_DIR/../../shared/data`.
#![cfg(feature = "std")]

mod common;

use common::{binary_ply, data_dir};
use shlight_raster::load::{LoadErrorKind, LoadOptions, load};
use shlight_raster::ply::{self, PlyFormat};
use shlight_raster::{BuildOptions, Mesh};

/// (resolution, vertices, faces) as listed in the data README.
const DRAGONS: [(u32, usize, usize); 4] = [
    (4, 5_205, 11_102),
    (3, 22_998, 47_794),
    (2, 100_250, 202_520),
    (1, 437_645, 871_414),
];

/// (resolution, duplicate triangles, back-to-back triangles): the decimated dragons repeat
/// some faces, mostly as back-to-back pairs (zero-thickness fins left by the decimation);
/// the full-resolution scan has none. Counted by `Mesh::from_data`, checked against a brute
/// force in tests/mesh.rs.
const DRAGON_DUPLICATES: [(u32, usize, usize); 4] =
    [(4, 122, 380), (3, 202, 1_052), (2, 86, 1_403), (1, 0, 0)];

#[test]
#[ignore = "needs ../shared/data"]
fn shared_bunny_is_the_embedded_bunny() {
    let l = load(data_dir().join("bunny.obj"), &LoadOptions::default()).unwrap();
    assert_eq!(l.report.build.input_vertices, 1_839);
    assert_eq!(l.report.build.input_triangles, 3_674);
    assert_eq!(l.report.build.dropped_triangles(), 0);
    assert_eq!(l.mesh.content_hash(), Mesh::bunny().content_hash());
}

#[test]
#[ignore = "needs ../shared/data"]
fn dragons_load_with_the_listed_counts() {
    for (res, vertices, faces) in DRAGONS {
        let path = data_dir().join(format!("dragon_vrip_res{res}.ply.gz"));
        let l = load(&path, &LoadOptions::default()).unwrap();
        let r = &l.report;
        eprintln!("res{res}: {r:?}");
        assert!(r.gzip);
        assert_eq!(r.ply_format, Some(PlyFormat::Ascii));
        assert_eq!(r.build.input_vertices, vertices, "res{res}");
        assert_eq!(
            r.build.input_triangles, faces,
            "res{res}: all faces are triangles"
        );
        assert_eq!((r.polygons_fanned, r.short_faces), (0, 0));
        let dups = DRAGON_DUPLICATES
            .iter()
            .find(|d| d.0 == res)
            .map(|d| (d.1, d.2));
        assert_eq!(
            Some((r.build.duplicate_triangles, r.build.back_to_back_triangles)),
            dups,
            "res{res}"
        );
        assert_eq!(l.mesh.vertex_count(), vertices);
        assert_eq!(l.mesh.triangle_count(), faces - r.build.dropped_triangles());
        // Slivers are rare: well under 0.1 % of the faces.
        assert!(
            r.build.dropped_triangles() * 1000 < faces,
            "res{res}: {r:?}"
        );
        assert!(
            l.mesh.signed_volume() > 0.0,
            "res{res}: faces point outward"
        );
        assert!(
            l.mesh
                .normals()
                .iter()
                .all(|n| (n.length_squared() - 1.0).abs() < 1e-6)
        );
    }
}

/// The full-resolution dragon, welded: 2,100 positions occur twice in the file exactly.
#[test]
#[ignore = "needs ../shared/data"]
fn dragon_res1_welds_its_duplicate_positions() {
    let path = data_dir().join("dragon_vrip_res1.ply.gz");
    let exact = LoadOptions {
        build: BuildOptions {
            weld: Some(0.0),
            ..BuildOptions::DEFAULT
        },
        ..LoadOptions::default()
    };
    let l = load(&path, &exact).unwrap();
    assert_eq!(l.report.build.welded_vertices, 437_645 - 435_545);
    let l = load(
        &path,
        &LoadOptions {
            build: BuildOptions::WELDED,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert!(l.report.build.welded_vertices >= 437_645 - 435_545);
    assert!(l.mesh.signed_volume() > 0.0);
}

/// The ASCII dragon re-encoded as binary LE and BE parses to the same arrays.
#[test]
#[ignore = "needs ../shared/data"]
fn dragon_res3_binary_round_trip() {
    let bytes = std::fs::read(data_dir().join("dragon_vrip_res3.ply.gz")).unwrap();
    let mut text = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&bytes[..]), &mut text).unwrap();
    let ascii = ply::parse(&text).unwrap();
    for big in [false, true] {
        let bin = ply::parse(&binary_ply(&ascii.data, big, true)).unwrap();
        assert_eq!(bin.data, ascii.data, "big endian: {big}");
    }
}

#[test]
#[ignore = "needs ../shared/data"]
fn truncated_real_gzip_is_a_gzip_error() {
    let bytes = std::fs::read(data_dir().join("dragon_vrip_res4.ply.gz")).unwrap();
    let p = common::temp_file("dragon_cut.ply.gz", &bytes[..bytes.len() / 2]);
    let e = load(&p, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e.kind, LoadErrorKind::Gzip(_)), "{e}");
}

//! Mesh construction: validation errors, degenerate triangles, normals, welding, scale
//! invariance, the content hash, the embedded bunny.

use shlight_raster::hash::fnv1a64;
use shlight_raster::mesh::ISOLATED_NORMAL;
use shlight_raster::{BuildOptions, Mesh, MeshData, MeshError, NormalSource, Vec3};

/// Normals are computed in f64 and rounded to f32 once: components agree to this.
const NORMAL_TOL: f32 = 1e-6;

fn tri_data() -> MeshData {
    MeshData {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        triangles: vec![[0, 1, 2]],
        ..MeshData::default()
    }
}

fn build(data: MeshData) -> Result<Mesh, MeshError> {
    Mesh::from_data(data, &BuildOptions::DEFAULT).map(|(m, _)| m)
}

fn max_diff(a: Vec3, b: Vec3) -> f32 {
    (a.x - b.x)
        .abs()
        .max((a.y - b.y).abs())
        .max((a.z - b.z).abs())
}

fn scaled(data: &MeshData, s: f32) -> MeshData {
    MeshData {
        positions: data
            .positions
            .iter()
            .map(|p| Vec3::new(p.x * s, p.y * s, p.z * s))
            .collect(),
        ..data.clone()
    }
}

/// A closed cube with 24 vertices (4 per face, as a file with per-face normals has them).
fn split_cube() -> MeshData {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut albedo = Vec::new();
    // (normal axis, sign)
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let base = positions.len() as u32;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0f32; 3];
                p[axis] = sign;
                p[u] = a;
                p[v] = b;
                positions.push(Vec3::new(p[0], p[1], p[2]));
                albedo.push([if sign > 0.0 { 1.0 } else { 0.0 }, 0.5, 0.25]);
            }
            // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
            if sign > 0.0 {
                triangles.push([base, base + 1, base + 2]);
                triangles.push([base, base + 2, base + 3]);
            } else {
                triangles.push([base, base + 2, base + 1]);
                triangles.push([base, base + 3, base + 2]);
            }
        }
    }
    MeshData {
        positions,
        albedo: Some(albedo),
        triangles,
        ..MeshData::default()
    }
}

#[test]
fn no_triangles_is_an_error() {
    let data = MeshData {
        triangles: vec![],
        ..tri_data()
    };
    assert_eq!(build(data), Err(MeshError::NoTriangles));
    assert_eq!(build(MeshData::default()), Err(MeshError::NoTriangles));
}

#[test]
fn index_out_of_range_names_triangle_and_corner() {
    let mut data = tri_data();
    data.triangles.push([0, 1, 3]);
    let e = build(data).unwrap_err();
    assert_eq!(
        e,
        MeshError::IndexOutOfRange {
            triangle: 1,
            corner: 2,
            index: 3,
            vertex_count: 3
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("triangle 1") && msg.contains("index 3"),
        "{msg}"
    );
}

#[test]
fn non_finite_positions_and_normals_are_errors() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut data = tri_data();
        data.positions[2].y = bad;
        match build(data) {
            Err(MeshError::NonFinitePosition { vertex: 2, .. }) => {}
            other => panic!("{bad}: {other:?}"),
        }
        let mut data = tri_data();
        data.normals = Some(vec![Vec3::Z, Vec3::new(0.0, bad, 1.0), Vec3::Z]);
        match build(data) {
            Err(MeshError::NonFiniteNormal { vertex: 1, .. }) => {}
            other => panic!("{bad}: {other:?}"),
        }
    }
    let mut data = tri_data();
    data.positions[1].x = f32::NAN;
    let msg = build(data).unwrap_err().to_string();
    assert!(msg.contains("vertex 1") && msg.contains("NaN"), "{msg}");
}

#[test]
fn albedo_must_be_within_unit_range() {
    for bad in [-0.01, 1.01, f32::NAN] {
        let mut data = tri_data();
        data.albedo = Some(vec![[0.5; 3], [0.5; 3], [0.5, bad, 0.5]]);
        match build(data) {
            Err(MeshError::AlbedoOutOfRange { vertex: 2, .. }) => {}
            other => panic!("{bad}: {other:?}"),
        }
    }
    let mesh = build(tri_data()).unwrap();
    assert!(matches!(
        mesh.clone().with_uniform_albedo([0.5, 2.0, 0.5]),
        Err(MeshError::AlbedoOutOfRange { vertex: 0, .. })
    ));
    let grey = mesh.with_uniform_albedo([0.5; 3]).unwrap();
    assert_eq!(grey.albedo(), Some(&[[0.5; 3]; 3][..]));
}

#[test]
fn attribute_lengths_must_match() {
    let mut data = tri_data();
    data.normals = Some(vec![Vec3::Z; 2]);
    assert_eq!(
        build(data),
        Err(MeshError::LengthMismatch {
            attribute: "normals",
            expected: 3,
            found: 2
        })
    );
    let mut data = tri_data();
    data.albedo = Some(vec![[0.5; 3]; 4]);
    assert_eq!(
        build(data),
        Err(MeshError::LengthMismatch {
            attribute: "albedo",
            expected: 3,
            found: 4
        })
    );
}

#[test]
fn invalid_options_are_errors() {
    for bad in [-1e-6, f32::NAN, f32::INFINITY] {
        let o = BuildOptions {
            weld: Some(bad),
            ..BuildOptions::DEFAULT
        };
        assert!(matches!(
            Mesh::from_data(tri_data(), &o),
            Err(MeshError::InvalidOption { option: "weld", .. })
        ));
        let o = BuildOptions {
            degenerate_height: bad,
            ..BuildOptions::DEFAULT
        };
        assert!(matches!(
            Mesh::from_data(tri_data(), &o),
            Err(MeshError::InvalidOption {
                option: "degenerate_height",
                ..
            })
        ));
    }
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let data = MeshData {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(0.5, 0.0, 0.0), // on the edge 0–1: [0, 3, 1] is collinear
            Vec3::new(0.5, 1e-9, 0.0), // 1e-9 off that edge: zero to f32 precision
            Vec3::new(0.5, 1e-3, 0.0), // a genuine sliver
            Vec3::new(7.0, 7.0, 7.0), // used by dropped triangles only
        ],
        triangles: vec![
            [0, 1, 2],
            [0, 0, 1], // repeated
            [1, 2, 1], // repeated
            [0, 3, 1], // collinear
            [0, 4, 1], // height 1e-9 of a diagonal of ~12: below 1e-7
            [0, 1, 5], // kept
            [6, 6, 0], // repeated
        ],
        ..MeshData::default()
    };
    let (mesh, report) = Mesh::from_data(data.clone(), &BuildOptions::DEFAULT).unwrap();
    assert_eq!(report.repeated_index, 3, "{report:?}");
    assert_eq!(report.zero_area, 2, "{report:?}");
    assert_eq!(report.dropped_triangles(), 5);
    assert_eq!(mesh.triangles(), &[[0, 1, 2], [0, 1, 5]]);
    // The vertices stay; those no kept triangle uses are isolated, with the fallback normal.
    assert_eq!(mesh.vertex_count(), 7);
    assert_eq!(report.isolated_vertices, 3, "{report:?}");
    assert_eq!(mesh.normals()[6], ISOLATED_NORMAL);
    assert_eq!(report.normal_fallbacks, 3);

    // With the threshold at 0 only the exactly collinear one goes.
    let exact = BuildOptions {
        degenerate_height: 0.0,
        ..BuildOptions::DEFAULT
    };
    let (_, report) = Mesh::from_data(data, &exact).unwrap();
    assert_eq!(report.zero_area, 1, "{report:?}");
}

/// The obviously-right count: for each triangle, look at every earlier one.
fn duplicates_by_brute_force(tris: &[[u32; 3]]) -> (usize, usize) {
    let rotations = |t: [u32; 3]| [t, [t[1], t[2], t[0]], [t[2], t[0], t[1]]];
    let (mut same, mut opposite) = (0, 0);
    for (i, &t) in tris.iter().enumerate() {
        let flipped = [t[0], t[2], t[1]];
        let earlier = &tris[..i];
        if earlier.iter().any(|e| rotations(t).contains(e)) {
            same += 1;
        } else if earlier.iter().any(|e| rotations(flipped).contains(e)) {
            opposite += 1;
        }
    }
    (same, opposite)
}

#[test]
fn duplicate_and_back_to_back_triangles_are_kept_and_counted() {
    let data = MeshData {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        triangles: vec![
            [0, 1, 2],
            [1, 2, 0], // the same, rotated: a duplicate
            [0, 2, 1], // back to back with the first
            [2, 1, 0], // back to back again: a duplicate of the previous one
            [0, 1, 3], // new
            [3, 1, 0], // back to back with it
        ],
        ..MeshData::default()
    };
    let tris = data.triangles.clone();
    let (mesh, report) = Mesh::from_data(data, &BuildOptions::DEFAULT).unwrap();
    assert_eq!(mesh.triangles(), &tris[..], "kept, in order");
    assert_eq!(
        (report.duplicate_triangles, report.back_to_back_triangles),
        (2, 2),
        "{report:?}"
    );
    assert_eq!(duplicates_by_brute_force(&tris), (2, 2));
    assert_eq!(report.dropped_triangles(), 0);

    // Random index triples over a few vertices (many repeats) against the brute force.
    let mut seed = 0x9e37_79b9_u32;
    let mut next = |n: u32| {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed % n
    };
    let positions: Vec<Vec3> = (0..6)
        .map(|i| {
            let a = i as f32 * 1.1;
            Vec3::new(a.cos(), a.sin(), (i % 3) as f32 * 0.7)
        })
        .collect();
    for round in 0..20 {
        let tris: Vec<[u32; 3]> = (0..200)
            .map(|_| [next(6), next(6), next(6)])
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
            .collect();
        let data = MeshData {
            positions: positions.clone(),
            triangles: tris,
            ..MeshData::default()
        };
        let (mesh, report) = Mesh::from_data(data, &BuildOptions::DEFAULT).unwrap();
        assert_eq!(
            (report.duplicate_triangles, report.back_to_back_triangles),
            duplicates_by_brute_force(mesh.triangles()),
            "round {round}"
        );
    }
}

#[test]
fn all_degenerate_is_an_error_with_counts() {
    let data = MeshData {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)],
        triangles: vec![[0, 1, 2], [0, 0, 1]],
        ..MeshData::default()
    };
    let e = build(data).unwrap_err();
    assert_eq!(
        e,
        MeshError::AllDegenerate {
            repeated_index: 1,
            zero_area: 1
        }
    );
    // All positions equal: the box has no diagonal, every triangle has zero area.
    let data = MeshData {
        positions: vec![Vec3::X; 3],
        triangles: vec![[0, 1, 2]],
        ..MeshData::default()
    };
    assert!(matches!(build(data), Err(MeshError::AllDegenerate { .. })));
}

#[test]
fn given_normals_are_normalised_and_zero_ones_repaired() {
    let mut data = tri_data();
    data.normals = Some(vec![
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::new(0.0, 3.0, 4.0),
    ]);
    let (mesh, report) = Mesh::from_data(data.clone(), &BuildOptions::DEFAULT).unwrap();
    assert_eq!(report.normals, NormalSource::Input);
    assert_eq!(report.normals_repaired, 1);
    assert_eq!(mesh.normals()[0], Vec3::Z);
    assert_eq!(mesh.normals()[1], Vec3::Z); // computed
    assert!(max_diff(mesh.normals()[2], Vec3::new(0.0, 0.6, 0.8)) < NORMAL_TOL);

    let recompute = BuildOptions {
        recompute_normals: true,
        ..BuildOptions::DEFAULT
    };
    let (mesh, report) = Mesh::from_data(data, &recompute).unwrap();
    assert_eq!(report.normals, NormalSource::Computed);
    assert!(mesh.normals().iter().all(|&n| n == Vec3::Z));
}

/// The worst component error between the angle-weighted normals of an `n_phi × n_theta`
/// UV sphere and the exact radial directions.
fn uv_sphere_normal_error(n_phi: u32, n_theta: u32) -> f32 {
    let mut positions = vec![Vec3::Z, -Vec3::Z];
    for i in 1..n_theta {
        for j in 0..n_phi {
            let theta = std::f32::consts::PI * i as f32 / n_theta as f32;
            let phi = 2.0 * std::f32::consts::PI * j as f32 / n_phi as f32;
            positions.push(Vec3::from_spherical(theta, phi));
        }
    }
    let at = |i: u32, j: u32| 2 + (i - 1) * n_phi + (j % n_phi);
    let mut triangles = Vec::new();
    for j in 0..n_phi {
        triangles.push([0, at(1, j), at(1, j + 1)]);
        triangles.push([1, at(n_theta - 1, j + 1), at(n_theta - 1, j)]);
        for i in 1..n_theta - 1 {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    let mesh = Mesh::new(positions, triangles).unwrap();
    assert!(mesh.signed_volume() > 0.0, "outward winding");
    mesh.positions()
        .iter()
        .zip(mesh.normals())
        .map(|(&p, &n)| max_diff(p, n))
        .fold(0.0f32, f32::max)
}

/// On a UV sphere the angle-weighted normals converge to the radial direction. A vertex's
/// rows above and below differ in width, so the error is of order h² for the latitude step
/// h = π / n_theta (measured 1.5e-3 ≈ h²/6.4 at 64 × 32); bound it by h²/4, and check that
/// halving h divides it by more than 3.
#[test]
fn sphere_normals_converge_to_radial() {
    let h = std::f32::consts::PI / 32.0;
    let coarse = uv_sphere_normal_error(64, 32);
    assert!(
        coarse < h * h / 4.0,
        "64x32: worst normal error {coarse}, bound {}",
        h * h / 4.0
    );
    let fine = uv_sphere_normal_error(128, 64);
    assert!(
        fine < coarse / 3.0,
        "128x64: {fine} vs 64x32: {coarse}: not O(h²)"
    );
}

#[test]
fn welding_joins_a_split_cube() {
    let data = split_cube();
    let (mesh, report) = Mesh::from_data(data.clone(), &BuildOptions::DEFAULT).unwrap();
    assert_eq!(mesh.vertex_count(), 24);
    assert_eq!(report.welded_vertices, 0);
    // Unwelded, every vertex has its face's normal.
    assert!(
        mesh.normals()
            .iter()
            .all(|n| n.x.abs() + n.y.abs() + n.z.abs() == 1.0)
    );

    let (welded, report) = Mesh::from_data(data, &BuildOptions::WELDED).unwrap();
    assert_eq!(welded.vertex_count(), 8);
    assert_eq!(report.welded_vertices, 16);
    assert_eq!(report.dropped_triangles(), 0);
    assert_eq!(report.normals, NormalSource::Computed);
    assert_eq!(welded.triangle_count(), 12);
    assert!(welded.signed_volume() > 0.0);
    let s = 1.0 / 3f32.sqrt();
    for (p, n) in welded.positions().iter().zip(welded.normals()) {
        // Angle weighting: each corner sees three faces at equal angles → the diagonal.
        let expect = Vec3::new(p.x.signum() * s, p.y.signum() * s, p.z.signum() * s);
        assert!(max_diff(*n, expect) < NORMAL_TOL, "{p:?}: {n:?}");
    }
    // Albedo is averaged over the merged vertices: each corner is on three faces, and the
    // red channel is 1 on the + faces, 0 on the − faces.
    let albedo = welded.albedo().unwrap();
    for (p, a) in welded.positions().iter().zip(albedo) {
        let plus = [p.x, p.y, p.z].iter().filter(|&&c| c > 0.0).count() as f32;
        assert!((a[0] - plus / 3.0).abs() < 1e-6, "{p:?}: {a:?}");
        assert!((a[1] - 0.5).abs() < 1e-6 && (a[2] - 0.25).abs() < 1e-6);
    }
}

#[test]
fn weld_distance_is_relative_to_the_box() {
    // Two triangles; vertex 4 is 1e-8 diagonals from vertex 1 (welded at the default 1e-6),
    // vertex 5 is 1e-4 diagonals from vertex 2 (not welded).
    let d = 3f32.sqrt(); // diagonal of the unit box
    let data = MeshData {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, 1e-8 * d, 0.0),
            Vec3::new(0.0, 1.0 - 1e-4 * d, 0.0),
        ],
        triangles: vec![[0, 1, 2], [4, 3, 5]],
        ..MeshData::default()
    };
    for s in [1e-3, 1.0, 1e3] {
        let (m, r) = Mesh::from_data(scaled(&data, s), &BuildOptions::WELDED).unwrap();
        assert_eq!(r.welded_vertices, 1, "scale {s}");
        assert_eq!(m.triangles(), &[[0, 1, 2], [1, 3, 4]], "scale {s}");
    }
}

/// The same mesh scaled by 1e-3 or 1e3 gives the same mesh: same counts, drops, welds,
/// indices; normals equal to rounding.
#[test]
fn build_is_scale_invariant() {
    let mut data = Mesh::bunny().into_data();
    data.normals = None;
    // Add trouble: a duplicated vertex (welded), a collinear sliver (dropped), and a
    // triangle with a repeated index.
    let n = data.positions.len() as u32;
    let p0 = data.positions[0];
    let p1 = data.positions[1];
    data.positions.push(p0); // n: duplicate of 0
    data.positions.push(Vec3::new(
        (p0.x + p1.x) * 0.5,
        (p0.y + p1.y) * 0.5,
        (p0.z + p1.z) * 0.5,
    )); // n + 1: on the edge 0–1
    data.triangles.push([0, n + 1, 1]);
    data.triangles.push([n, 1, n]);
    let (ref_mesh, ref_report) = Mesh::from_data(data.clone(), &BuildOptions::WELDED).unwrap();
    // Scaling rounds each coordinate by up to 2^-24 of itself, which turns an edge by up to
    // that much relative to the edge's length: normals may move by a few times
    // 2^-24 · (largest coordinate / shortest edge).
    let largest = ref_mesh
        .positions()
        .iter()
        .map(|p| p.x.abs().max(p.y.abs()).max(p.z.abs()))
        .fold(0.0f32, f32::max);
    let shortest = ref_mesh
        .triangles()
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| {
            (ref_mesh.positions()[a as usize] - ref_mesh.positions()[b as usize]).length()
        })
        .fold(f32::INFINITY, f32::min);
    let scale_tol = 8.0 * f32::EPSILON / 2.0 * largest / shortest;
    eprintln!(
        "normal tolerance under scaling: {scale_tol:e} (largest {largest}, shortest edge {shortest})"
    );
    assert!(ref_report.welded_vertices >= 1 && ref_report.dropped_triangles() >= 2);
    for s in [1e-3f32, 1e3] {
        let (m, r) = Mesh::from_data(scaled(&data, s), &BuildOptions::WELDED).unwrap();
        assert_eq!(r, ref_report, "scale {s}");
        assert_eq!(m.triangles(), ref_mesh.triangles(), "scale {s}");
        let worst = m
            .normals()
            .iter()
            .zip(ref_mesh.normals())
            .map(|(&a, &b)| max_diff(a, b))
            .fold(0.0f32, f32::max);
        assert!(
            worst < scale_tol,
            "scale {s}: worst normal difference {worst}, bound {scale_tol}"
        );
        let ratio = m.surface_area() / ref_mesh.surface_area() / f64::from(s) / f64::from(s);
        assert!((ratio - 1.0).abs() < 1e-5, "scale {s}: area ratio {ratio}");
    }
}

/// The hash is FNV-1a over exactly the documented byte layout.
#[test]
fn content_hash_is_fnv1a_of_the_documented_bytes() {
    let mesh = build(tri_data())
        .unwrap()
        .with_uniform_albedo([0.25; 3])
        .unwrap();
    let mut bytes = b"shlight-mesh-v1".to_vec();
    bytes.extend(3u64.to_le_bytes());
    bytes.extend(1u64.to_le_bytes());
    bytes.push(1);
    for v in mesh.positions().iter().chain(mesh.normals()) {
        for c in [v.x, v.y, v.z] {
            bytes.extend(c.to_le_bytes());
        }
    }
    for a in mesh.albedo().unwrap() {
        for c in a {
            bytes.extend(c.to_le_bytes());
        }
    }
    for t in mesh.triangles() {
        for i in t {
            bytes.extend(i.to_le_bytes());
        }
    }
    assert_eq!(mesh.content_hash(), fnv1a64(&bytes));
}

#[test]
fn content_hash_sees_every_change() {
    let base = Mesh::bunny();
    let h = base.content_hash();
    assert_eq!(base.clone().content_hash(), h);
    let mut moved = base.clone().into_data();
    moved.positions[100].x = f32::from_bits(moved.positions[100].x.to_bits() ^ 1);
    assert_ne!(build(moved).unwrap().content_hash(), h);
    let mut flipped = base.clone().into_data();
    flipped.triangles[7].swap(1, 2);
    flipped.normals = None;
    assert_ne!(build(flipped).unwrap().content_hash(), h);
    let grey = base.clone().with_uniform_albedo([0.5; 3]).unwrap();
    assert_ne!(grey.content_hash(), h);
    assert_ne!(
        grey.content_hash(),
        base.with_uniform_albedo([0.5, 0.5, 0.25])
            .unwrap()
            .content_hash()
    );
}

/// Guards the hash (and the bunny's normals) against accidental change: transfer files on
/// disk are keyed by it. Update only together with a transfer-format version bump.
#[test]
fn bunny_hash_is_stable() {
    assert_eq!(Mesh::bunny().content_hash(), BUNNY_HASH);
}
const BUNNY_HASH: u64 = 0x6ad1e005b742b245;

#[test]
fn bunny_is_closed_outward_and_y_up() {
    let b = Mesh::bunny();
    assert_eq!((b.vertex_count(), b.triangle_count()), (1_839, 3_674));
    assert!(b.signed_volume() > 0.0, "faces point outward");
    let c = b.bounds().center();
    let outward = b
        .positions()
        .iter()
        .zip(b.normals())
        .filter(|&(&p, &n)| (p - c).dot(n) > 0.0)
        .count();
    assert!(
        outward * 10 > b.vertex_count() * 9,
        "{outward} of 1839 face away from the centre"
    );
    // Every edge is shared by exactly two triangles, in opposite directions: closed, manifold
    // and consistently wound.
    let mut edges = std::collections::HashMap::new();
    for t in b.triangles() {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    assert!(
        edges
            .iter()
            .all(|(&(a, c), &n)| n == 1 && edges.get(&(c, a)) == Some(&1))
    );
    assert!(
        b.normals()
            .iter()
            .all(|n| (n.length_squared() - 1.0).abs() < 1e-6)
    );
}

#[test]
fn into_data_round_trips() {
    let b = Mesh::bunny();
    let (again, report) = Mesh::from_data(b.clone().into_data(), &BuildOptions::DEFAULT).unwrap();
    assert_eq!(report.normals, NormalSource::Input);
    assert_eq!(again, b);
}

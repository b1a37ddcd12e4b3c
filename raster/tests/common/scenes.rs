//! Small test meshes for the transfer and render tests: a UV sphere with poles, a tessellated
//! cube, a floor with a box standing on it; and the exact unshadowed transfer of a mesh.
#![allow(dead_code)] // each test file uses a different subset

use shlight_core::light::{GRACE_CATHEDRAL, Light};
use shlight_core::{Basis, Sh, ShRgb, Zh};
use shlight_raster::render::Shading;
use shlight_raster::transfer::{Transfer, TransferData, TransferInfo, TransferKind};
use shlight_raster::{BuildOptions, Mesh, MeshData, Vec3};

/// The render tests' light: a sun plus the Grace Cathedral probe.
pub fn light() -> ShRgb<16> {
    let sun = Light::directional(Vec3::new(0.4, 1.0, 0.6), [1.0, 0.95, 0.9], 2.5).unwrap();
    let mut l: ShRgb<16> = sun.sh();
    l += GRACE_CATHEDRAL.pad();
    l
}

/// Every shading mode.
pub const SHADINGS: [Shading; 5] = [
    Shading::Vertex,
    Shading::Pixel,
    Shading::Irradiance,
    Shading::Normals,
    Shading::Depth,
];

/// A unit UV sphere: `stacks` bands of latitude, `slices` of longitude, one vertex at each pole
/// (so the poles' normals are `±z` exactly: the frame construction's edge case). Normals
/// computed (angle-weighted); triangles face outward.
pub fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
    let mut positions = vec![Vec3::Z];
    for i in 1..stacks {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(stacks);
        for j in 0..slices {
            let phi = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(slices);
            positions.push(Vec3::new(
                (theta.sin() * phi.cos()) as f32,
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
            ));
        }
    }
    positions.push(-Vec3::Z);
    let south = positions.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
    let mut triangles = Vec::new();
    for j in 0..slices {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
        triangles.push([south, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
    }
    for i in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    let m = Mesh::new(positions, triangles).unwrap();
    assert!(m.signed_volume() > 0.0, "sphere faces outward");
    m
}

/// Triangles of a `g × g` grid on the quad `origin + s·u + t·v`, `s, t ∈ [0, 1]`, facing
/// `u × v`, appended with their own vertices.
fn grid(
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    origin: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    g: u32,
) {
    let base = positions.len() as u32;
    for i in 0..=g {
        for j in 0..=g {
            let (s, t) = (f64::from(i) / f64::from(g), f64::from(j) / f64::from(g));
            let p = [0, 1, 2].map(|k| (origin[k] + s * u[k] + t * v[k]) as f32);
            positions.push(Vec3::from(p));
        }
    }
    let id = |i: u32, j: u32| base + i * (g + 1) + j;
    for i in 0..g {
        for j in 0..g {
            // (s, t) counter-clockwise: normal u × v.
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
}

/// The six outward faces of the box `[lo, hi]`, each a `g × g` grid.
fn box_faces(
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    lo: [f64; 3],
    hi: [f64; 3],
    g: u32,
) {
    let [x0, y0, z0] = lo;
    let [x1, y1, z1] = hi;
    let (dx, dy, dz) = (x1 - x0, y1 - y0, z1 - z0);
    // (origin, u, v) with u × v outward.
    let faces = [
        ([x0, y0, z0], [0.0, dy, 0.0], [0.0, 0.0, dz]), // −x: (0,dy,0)×(0,0,dz) = +x·dydz… flipped below
        ([x1, y0, z0], [0.0, dy, 0.0], [0.0, 0.0, dz]),
        ([x0, y0, z0], [0.0, 0.0, dz], [dx, 0.0, 0.0]),
        ([x0, y1, z0], [0.0, 0.0, dz], [dx, 0.0, 0.0]),
        ([x0, y0, z0], [dx, 0.0, 0.0], [0.0, dy, 0.0]),
        ([x0, y0, z1], [dx, 0.0, 0.0], [0.0, dy, 0.0]),
    ];
    for (k, (o, u, v)) in faces.into_iter().enumerate() {
        // u × v points to +axis; the first face of each pair is the −axis side: swap u, v.
        if k % 2 == 0 {
            grid(positions, triangles, o, v, u, g);
        } else {
            grid(positions, triangles, o, u, v, g);
        }
    }
}

/// The cube `[−1, 1]³`, each face a `g × g` grid, welded (edge and corner vertices shared,
/// normals averaged over the faces that meet there).
pub fn cube(g: u32) -> Mesh {
    let (mut positions, mut triangles) = (Vec::new(), Vec::new());
    box_faces(&mut positions, &mut triangles, [-1.0; 3], [1.0; 3], g);
    let data = MeshData {
        positions,
        triangles,
        ..MeshData::default()
    };
    let (m, _) = Mesh::from_data(data, &BuildOptions::WELDED).unwrap();
    assert!(m.signed_volume() > 0.0, "cube faces outward");
    m
}

/// The box that stands on the floor of [`floor_and_box`].
pub const BOX_LO: [f64; 3] = [0.5, 0.0, -0.5];
/// Its far corner.
pub const BOX_HI: [f64; 3] = [1.5, 1.0, 0.5];

/// A floor `[−2, 2]²` in the `xz` plane (normal `+y`, a `g × g` grid, so with `g` a multiple of
/// 4 there is a vertex at the origin), and the closed box `[BOX_LO, BOX_HI]` standing on it
/// (separate vertices, faces `gb × gb`). Vertex 0.. of the floor come first.
pub fn floor_and_box(g: u32, gb: u32) -> Mesh {
    let (mut positions, mut triangles) = (Vec::new(), Vec::new());
    // u = +z, v = +x: u × v = +y.
    grid(
        &mut positions,
        &mut triangles,
        [-2.0, 0.0, -2.0],
        [0.0, 0.0, 4.0],
        [4.0, 0.0, 0.0],
        g,
    );
    box_faces(&mut positions, &mut triangles, BOX_LO, BOX_HI, gb);
    let m = Mesh::new(positions, triangles).unwrap();
    for (i, n) in m
        .normals()
        .iter()
        .enumerate()
        .take(((g + 1) * (g + 1)) as usize)
    {
        assert_eq!(*n, Vec3::Y, "floor vertex {i}");
    }
    m
}

/// The index of the vertex at `p` exactly.
pub fn vertex_at(mesh: &Mesh, p: Vec3) -> usize {
    mesh.positions().iter().position(|&q| q == p).unwrap()
}

/// `mesh` with every position multiplied by `s` (triangles, albedo kept; normals recomputed).
pub fn scaled(mesh: &Mesh, s: f32) -> Mesh {
    let mut data = mesh.clone().into_data();
    for p in &mut data.positions {
        *p = *p * s;
    }
    data.normals = None;
    Mesh::from_data(data, &BuildOptions::DEFAULT).unwrap().0
}

/// The 1-ring neighbours of every vertex.
pub fn neighbours(mesh: &Mesh) -> Vec<Vec<u32>> {
    let mut n = vec![Vec::new(); mesh.vertex_count()];
    for t in mesh.triangles() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            n[a as usize].push(b);
            n[b as usize].push(a);
        }
    }
    for v in &mut n {
        v.sort_unstable();
        v.dedup();
    }
    n
}

/// The exact unshadowed transfer of every vertex of `mesh` (its clamped cosine, rotated to the
/// normal), without tracing a ray.
pub fn du_transfer<const N: usize>(mesh: &Mesh) -> Transfer<N>
where
    Sh<N>: Basis,
{
    let t = mesh
        .normals()
        .iter()
        .map(|&n| Zh::clamped_cosine().rotate_to(n).unwrap())
        .collect();
    Transfer::from_parts(info(mesh, TransferKind::Unshadowed), TransferData::Mono(t)).unwrap()
}

/// The header of a transfer of `kind` for `mesh` made without tracing (no bounces, samples,
/// seed or ray offset).
pub fn info(mesh: &Mesh, kind: TransferKind) -> TransferInfo {
    TransferInfo {
        kind,
        bounces: 0,
        samples: 0,
        seed: 0,
        ray_offset: 0.0,
        mesh_hash: mesh.content_hash(),
    }
}

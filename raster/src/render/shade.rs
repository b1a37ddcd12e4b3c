//! Shading of one visibility-buffer sample: what the triangle under it shows at its
//! barycentrics.

use super::{Frame, RenderError, Scene, SceneTransfer, Shading};
use crate::Vec3;
use crate::raster::pipeline::{Emit, QUAD, RowSpan, blend, row_fragments, row_quads};
use crate::transfer::Transfer;
use shlight_core::irradiance::IrradianceMatrix;
use shlight_core::{Sh, ShRgb};
use wide::f32x4;

/// `b0 x0 + b1 x1 + b2 x2` per component.
#[inline]
fn mix3(b: [f32; 3], x: [&[f32; 3]; 3]) -> [f32; 3] {
    let m = |c: usize| b[0] * x[0][c] + b[1] * x[1][c] + b[2] * x[2][c];
    [m(0), m(1), m(2)]
}

/// The three entries of `v` a triangle names; `None` when an index is out of range.
#[inline]
fn corners<'v, T>(v: &'v [T], t: &[u32; 3]) -> Option<[&'v T; 3]> {
    Some([
        v.get(t[0] as usize)?,
        v.get(t[1] as usize)?,
        v.get(t[2] as usize)?,
    ])
}

/// Per-vertex shading: the radiance of triangle `tri`'s corners interpolated at `b` (black
/// for an index out of range).
#[inline(always)]
pub(crate) fn vertex(tris: &[[u32; 3]], radiance: &[[f32; 3]], tri: u32, b: [f32; 3]) -> [f32; 3] {
    tris.get(tri as usize)
        .and_then(|t| corners(radiance, t))
        .map_or([0.0; 3], |c| mix3(b, c))
}

/// Per-vertex shading fragment by fragment, as the tiled frame draws: stores, for each
/// fragment that passes the depth test, what [`vertex`] gives for the barycentrics a
/// visibility buffer would keep there (`b1`, `b2`, and `1 − b1 − b2`), bit for bit, into
/// three planes (red, green, blue) indexed like the depth buffer. A triangle's corner
/// radiance is looked up once for its run of fragments.
pub(crate) struct VertexEmit<'a> {
    tris: &'a [[u32; 3]],
    radiance: &'a [[f32; 3]],
    planes: [&'a mut [f32]; 3],
    /// The triangle of the cached corners (`None`: nothing cached yet).
    last: Option<u32>,
    /// That triangle's corner radiance (`None`: an index out of range, shaded black).
    corners: Option<[[f32; 3]; 3]>,
    /// The same, each value in four lanes (`[corner][channel]`), for [`row_quads`]: splatted
    /// once per triangle rather than per row. Zero without corners: the radiance is then `±0`
    /// (or NaN) where [`vertex`] gives `+0`, the same pixel after any tone map.
    lanes: [[f32x4; 3]; 3],
}

impl<'a> VertexEmit<'a> {
    pub(crate) fn new(
        tris: &'a [[u32; 3]],
        radiance: &'a [[f32; 3]],
        planes: [&'a mut [f32]; 3],
    ) -> Self {
        Self {
            tris,
            radiance,
            planes,
            last: None,
            corners: None,
            lanes: [[f32x4::ZERO; 3]; 3],
        }
    }

    /// Caches triangle `tri`'s corner radiance.
    #[inline(always)]
    fn look_up(&mut self, tri: u32) {
        if self.last != Some(tri) {
            self.last = Some(tri);
            let c = self
                .tris
                .get(tri as usize)
                .and_then(|t| corners(self.radiance, t));
            self.corners = c.map(|[a, b, c]| [*a, *b, *c]);
            // Splatted from the mesh's values (a read back of `corners`, just stored piecewise,
            // would stall on store forwarding).
            let s = |v: &[f32; 3]| [f32x4::splat(v[0]), f32x4::splat(v[1]), f32x4::splat(v[2])];
            self.lanes = c.map_or([[f32x4::ZERO; 3]; 3], |[a, b, c]| [s(a), s(b), s(c)]);
        }
    }
}

impl Emit for VertexEmit<'_> {
    /// Whole quads in SIMD lanes ([`row_quads`]: the same barycentrics, then the same
    /// operations as [`vertex`] lane by lane), the rest one by one.
    #[inline(always)]
    fn row(&mut self, s: &RowSpan<'_>, depth: Option<&mut [f32]>) {
        let Some(depth) = depth else {
            return row_fragments(self, s, None);
        };
        self.look_up(s.k.id);
        let [x0, x1, x2] = &self.lanes;
        let [pr, pg, pb] = &mut self.planes;
        let done = row_quads(s, depth, |off, q| {
            let i = s.i0.wrapping_add(off);
            let range = i..i.wrapping_add(QUAD);
            let (Some(r), Some(g), Some(b)) = (
                pr.get_mut(range.clone()),
                pg.get_mut(range.clone()),
                pb.get_mut(range),
            ) else {
                return;
            };
            let b0 = f32x4::ONE - q.b1 - q.b2;
            for (c, plane) in [r, g, b].into_iter().enumerate() {
                let Ok(plane) = <&mut [f32; QUAD]>::try_from(plane) else {
                    continue;
                };
                // `b0·x0 + b1·x1 + b2·x2`, as `mix3` (zero lanes without corners).
                let v = b0 * x0[c] + q.b1 * x1[c] + q.b2 * x2[c];
                *plane = blend(s.k.isa, q.pass, v, f32x4::from(*plane)).into();
            }
        });
        row_fragments(self, &s.after(done), Some(depth));
    }

    #[inline]
    fn emit(&mut self, i: usize, _x: u32, _y: u32, tri: u32, _z: f32, b: [f32; 3]) {
        self.look_up(tri);
        // The same operations as `vertex` on the stored pair (b1, b2).
        let (b1, b2) = (b[1], b[2]);
        let v = self.corners.as_ref().map_or([0.0; 3], |[a, b, c]| {
            mix3([1.0 - b1 - b2, b1, b2], [a, b, c])
        });
        let [r, g, bl] = &mut self.planes;
        if let (Some(r), Some(g), Some(bl)) = (r.get_mut(i), g.get_mut(i), bl.get_mut(i)) {
            *r = v[0];
            *g = v[1];
            *bl = v[2];
        }
    }
}

/// Everything one frame's shading reads, per mode.
pub(crate) enum Shader<'a> {
    /// Interpolated per-vertex radiance.
    Vertex {
        tris: &'a [[u32; 3]],
        radiance: &'a [[f32; 3]],
    },
    /// Interpolated one-channel transfer, dotted per pixel.
    PixelMono9(PixelMono<'a, 9>),
    /// Order 3 of the above.
    PixelMono16(PixelMono<'a, 16>),
    /// Interpolated three-channel transfer, dotted per pixel.
    PixelRgb9(PixelRgb<'a, 9>),
    /// Order 3 of the above.
    PixelRgb16(PixelRgb<'a, 16>),
    /// Irradiance from the interpolated, renormalised world normal.
    Irradiance {
        tris: &'a [[u32; 3]],
        normals: &'a [Vec3],
        albedo: Option<&'a [[f32; 3]]>,
        matrices: &'a [IrradianceMatrix; 3],
    },
    /// The world normal as `0.5 + 0.5 n` (display values).
    Normals {
        tris: &'a [[u32; 3]],
        normals: &'a [Vec3],
    },
    /// Grey by view distance: 1 at the near plane, 0 at the far plane (display values).
    Depth {
        /// `−a` and `b` of `t = b / (d + a)`: view distance from depth `d = z/w`.
        a: f64,
        b: f64,
        near: f64,
        far: f64,
    },
}

/// Per-pixel shading of a one-channel (DU, DS) transfer.
pub(crate) struct PixelMono<'a, const N: usize> {
    pub(crate) tris: &'a [[u32; 3]],
    pub(crate) transfer: &'a [Sh<N>],
    /// The light with the scene albedo folded in.
    pub(crate) light: &'a ShRgb<N>,
    pub(crate) albedo: Option<&'a [[f32; 3]]>,
}

/// Per-pixel shading of a three-channel (IR) transfer.
pub(crate) struct PixelRgb<'a, const N: usize> {
    pub(crate) tris: &'a [[u32; 3]],
    pub(crate) transfer: &'a [ShRgb<N>],
    pub(crate) light: &'a ShRgb<N>,
}

#[inline]
fn lerp_sh<const N: usize>(b: [f32; 3], t: [&Sh<N>; 3]) -> Sh<N> {
    let mut o = Sh::<N>::ZERO;
    for (i, o) in o.coeffs.iter_mut().enumerate() {
        *o = b[0] * t[0].coeffs[i] + b[1] * t[1].coeffs[i] + b[2] * t[2].coeffs[i];
    }
    o
}

/// Interpolated albedo (white without one).
#[inline]
fn albedo(a: Option<&[[f32; 3]]>, t: &[u32; 3], b: [f32; 3]) -> [f32; 3] {
    a.and_then(|a| corners(a, t))
        .map_or([1.0; 3], |c| mix3(b, c))
}

impl<const N: usize> PixelMono<'_, N> {
    #[inline]
    fn shade(&self, tri: u32, b: [f32; 3]) -> Option<[f32; 3]> {
        let t = self.tris.get(tri as usize)?;
        let tr = lerp_sh(b, corners(self.transfer, t)?);
        let d = self.light.dot_mono(&tr);
        let a = albedo(self.albedo, t, b);
        let k = core::f32::consts::FRAC_1_PI;
        Some([a[0] * k * d[0], a[1] * k * d[1], a[2] * k * d[2]])
    }
}

impl<const N: usize> PixelRgb<'_, N> {
    #[inline]
    fn shade(&self, tri: u32, b: [f32; 3]) -> Option<[f32; 3]> {
        let t = self.tris.get(tri as usize)?;
        let c = corners(self.transfer, t)?;
        let tr = ShRgb::new(
            lerp_sh(b, [&c[0].r, &c[1].r, &c[2].r]),
            lerp_sh(b, [&c[0].g, &c[1].g, &c[2].g]),
            lerp_sh(b, [&c[0].b, &c[1].b, &c[2].b]),
        );
        Some(
            self.light
                .dot(&tr)
                .map(|d| d * core::f32::consts::FRAC_1_PI),
        )
    }
}

/// The interpolated world normal, renormalised (`None` if it vanishes).
#[inline]
fn normal(normals: &[Vec3], t: &[u32; 3], b: [f32; 3]) -> Option<Vec3> {
    let [n0, n1, n2] = corners(normals, t)?;
    (*n0 * b[0] + *n1 * b[1] + *n2 * b[2]).try_normalize()
}

impl Shader<'_> {
    /// The value of a sample showing triangle `tri` at barycentrics `b` and depth `depth`:
    /// linear radiance for the lit modes, display values for the debug ones. Black for an
    /// index out of range (which a consistent frame never has).
    #[inline]
    pub(crate) fn shade(&self, tri: u32, b: [f32; 3], depth: f32) -> [f32; 3] {
        let v = match self {
            Self::Vertex { tris, radiance } => tris
                .get(tri as usize)
                .and_then(|t| corners(radiance, t))
                .map(|c| mix3(b, c)),
            Self::PixelMono9(p) => p.shade(tri, b),
            Self::PixelMono16(p) => p.shade(tri, b),
            Self::PixelRgb9(p) => p.shade(tri, b),
            Self::PixelRgb16(p) => p.shade(tri, b),
            Self::Irradiance {
                tris,
                normals,
                albedo: al,
                matrices,
            } => tris.get(tri as usize).map(|t| {
                let a = albedo(*al, t, b);
                let k = core::f32::consts::FRAC_1_PI;
                normal(normals, t, b).map_or([0.0; 3], |n| {
                    [0, 1, 2].map(|c| a[c] * k * matrices[c].eval(n))
                })
            }),
            Self::Normals { tris, normals } => tris
                .get(tri as usize)
                .and_then(|t| normal(normals, t, b))
                .map(|n| [n.x, n.y, n.z].map(|c| 0.5 + 0.5 * c)),
            Self::Depth {
                a,
                b: bb,
                near,
                far,
            } => {
                let t = bb / (f64::from(depth) + a);
                let g = (1.0 - (t - near) / (far - near)).clamp(0.0, 1.0);
                Some([g as f32; 3])
            }
        };
        v.unwrap_or([0.0; 3])
    }

    /// Whether values are display values (debug views: no exposure or tone map).
    pub(crate) fn is_debug(&self) -> bool {
        matches!(self, Self::Normals { .. } | Self::Depth { .. })
    }
}

/// The shader of one frame.
pub(super) fn make_shader<'a>(
    f: &'a Frame,
    shading: Shading,
    scene: &Scene<'a>,
) -> Result<Shader<'a>, RenderError> {
    let tris = scene.mesh.triangles();
    let albedo = scene.mesh.albedo();
    let nv = scene.mesh.vertex_count();
    let check = |n: usize| {
        if n == nv {
            Ok(())
        } else {
            Err(RenderError::TransferVertices {
                mesh: nv,
                transfer: n,
            })
        }
    };
    let shader = match shading {
        Shading::Vertex => Shader::Vertex {
            tris,
            radiance: &f.radiance,
        },
        Shading::Pixel => match scene.transfer {
            SceneTransfer::None => return Err(RenderError::MissingTransfer(shading)),
            SceneTransfer::Order2(t) => {
                check(t.vertex_count())?;
                pixel_shader(
                    tris,
                    t,
                    &f.light9,
                    albedo,
                    Shader::PixelMono9,
                    Shader::PixelRgb9,
                )
            }
            SceneTransfer::Order3(t) => {
                check(t.vertex_count())?;
                pixel_shader(
                    tris,
                    t,
                    &f.light16,
                    albedo,
                    Shader::PixelMono16,
                    Shader::PixelRgb16,
                )
            }
        },
        Shading::Irradiance => Shader::Irradiance {
            tris,
            normals: &f.normals,
            albedo,
            matrices: &f.irradiance,
        },
        Shading::Normals => Shader::Normals {
            tris,
            normals: &f.normals,
        },
        Shading::Depth => {
            let (a, b, near, far) = f.depth_view;
            Shader::Depth { a, b, near, far }
        }
    };
    Ok(shader)
}

/// The per-pixel shader of an order-`N` transfer, mono or RGB.
fn pixel_shader<'a, const N: usize>(
    tris: &'a [[u32; 3]],
    t: &'a Transfer<N>,
    light: &'a ShRgb<N>,
    albedo: Option<&'a [[f32; 3]]>,
    mono: fn(PixelMono<'a, N>) -> Shader<'a>,
    rgb: fn(PixelRgb<'a, N>) -> Shader<'a>,
) -> Shader<'a> {
    match (t.mono(), t.rgb()) {
        (Some(transfer), _) => mono(PixelMono {
            tris,
            transfer,
            light,
            albedo,
        }),
        (None, Some(transfer)) => rgb(PixelRgb {
            tris,
            transfer,
            light,
        }),
        (None, None) => mono(PixelMono {
            tris,
            transfer: &[],
            light,
            albedo,
        }),
    }
}

//! The fuzz targets' input reader: numbers taken from the front of the input.

use shlight_raster::{Mesh, Vec3};

/// Reads the input front to back; zeros once it is used up.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        let (b, rest) = self.0.split_first().map_or((0, &[][..]), |(b, r)| (*b, r));
        self.0 = rest;
        b
    }

    pub fn f32(&mut self) -> f32 {
        f32::from_bits(u32::from_le_bytes([
            self.u8(),
            self.u8(),
            self.u8(),
            self.u8(),
        ]))
    }

    /// A coordinate: mostly halves of integers below `limit` in magnitude (so that vertices,
    /// edges, rays and the camera line up exactly), one time in four any `f32` bits.
    pub fn coord(&mut self, limit: i8) -> f32 {
        match self.u8() % 4 {
            0 => self.f32(),
            _ => f32::from((self.u8() as i8) % limit.max(1)) / 2.0,
        }
    }

    pub fn vec3(&mut self, limit: i8) -> Vec3 {
        Vec3::new(self.coord(limit), self.coord(limit), self.coord(limit))
    }

    /// A mesh of 3 to `max_vertices − 1` vertices ([`Bytes::vec3`] with `limit`) and 1 to
    /// `max_triangles` triangles of them; `None` where `Mesh::new` rejects it.
    pub fn mesh(&mut self, max_vertices: u8, max_triangles: u8, limit: i8) -> Option<Mesh> {
        let nv = 3 + usize::from(self.u8() % max_vertices.saturating_sub(3).max(1));
        let positions: Vec<Vec3> = (0..nv).map(|_| self.vec3(limit)).collect();
        let nt = 1 + usize::from(self.u8() % max_triangles.max(1));
        let tris: Vec<[u32; 3]> = (0..nt)
            .map(|_| [0; 3].map(|_| u32::from(self.u8()) % nv as u32))
            .collect();
        Mesh::new(positions, tris).ok()
    }
}

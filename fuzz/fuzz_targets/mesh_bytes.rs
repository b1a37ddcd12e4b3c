//! Any bytes, as PLY and as OBJ (gzip-compressed or not): a mesh or a typed error, never a
//! panic; a mesh that loads is valid (finite, indices in range, at least one triangle).
#![no_main]

use libfuzzer_sys::fuzz_target;
use shlight_raster::load::{Format, LoadOptions, load_bytes};

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions {
        max_bytes: 1 << 22,
        ..LoadOptions::default()
    };
    for format in [Format::Ply, Format::Obj] {
        if let Ok(l) = load_bytes(data, format, &options) {
            let m = &l.mesh;
            assert!(m.triangle_count() > 0);
            let n = m.vertex_count();
            assert!(m.triangles().iter().flatten().all(|&i| (i as usize) < n));
            assert!(
                m.positions()
                    .iter()
                    .all(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite())
            );
        }
    }
});

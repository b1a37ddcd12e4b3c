//! Any bytes as a transfer file, order 2 and 3: a transfer or a typed error, never a panic.
//! Each input is also tried with its last 8 bytes replaced by the right checksum, so that
//! mutations reach the checks after it (the mesh, the coefficients).
#![no_main]

use libfuzzer_sys::fuzz_target;
use shlight_raster::transfer::Transfer;
use shlight_raster::transfer::file::read_header;

/// FNV-1a 64, the format's checksum.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn check(data: &[u8]) {
    let _ = read_header(data);
    let _ = Transfer::<9>::from_bytes_any_mesh(data);
    let _ = Transfer::<16>::from_bytes_any_mesh(data);
}

fuzz_target!(|data: &[u8]| {
    check(data);
    if data.len() >= 8 {
        let mut fixed = data.to_vec();
        let n = fixed.len() - 8;
        let sum = fnv1a64(&fixed[..n]);
        fixed[n..].copy_from_slice(&sum.to_le_bytes());
        check(&fixed);
    }
});

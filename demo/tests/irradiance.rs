//! Environment maps in the `shlight` program (issue 5): the `env:PATH[,rotate=DEG,intensity=K]`
//! light term (white furnace, rotation sense, intensity, `+` sums, clamped-texel report, bad
//! specs and their exit codes) and the `shlight irradiance` command (furnace, bright texel,
//! files written, bad arguments), on small synthetic maps written into a temporary directory.
//! Ignored (needs `../shared/data`): the real maps' clamped-texel counts.

use shlight_core::{Mat3, Sh, ShRgb, Vec3};
use shlight_demo::irradiance_cmd::{FILES, GAP};
use shlight_demo::light_spec::clamp_summary;
use shlight_demo::setup::Order;
use shlight_raster::TexelReport;
use shlight_raster::env::{LatLong, RgbImage, latlong, load_latlong, save_hdr};
use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{TempDir, assert_ok, max_diff, shlight_in as shlight, stderr, stdout};

fn spec_radiance(spec: &str) -> ShRgb<16> {
    common::radiance(spec, Order::Three, None)
}

/// The projection's midpoint error bound for a map of `height` rows whose values and basis
/// functions are at most 1 in size (`|y_lm| ≤ 0.75` for `l ≤ 3`), plus `f32` rounding of the
/// sums: the env furnace against `ambient:1,1,1`, per coefficient (bound `6.4e-4` at 128 rows;
/// measured `1.7e-4`).
fn furnace_coeff_tol(height: u32) -> f32 {
    latlong::projection_error_bound(height, 1.0) as f32 + 1e-5
}

/// `irradiance.hdr` / `reconstruction.hdr` of a furnace read back: two RGBE steps (`2 · 2⁻⁸`,
/// the 8-bit mantissa just below 1) plus the projection's midpoint error at 64 × 32 (≈ `5e-4`).
/// Measured: `3.9e-3` (one RGBE step: `1 − 3e-5` is stored as `255/256`).
const HDR_FURNACE_TOL: f32 = 2.0 / 256.0 + 5e-4;
/// The irradiance peak of a bright texel, read back from the 8-bit-mantissa `.hdr`, lies within
/// this many output texel pitches (`π/H`) of the texel: RGBE rounding flattens the top of the
/// broad order-2 lobe (a one-texel step lowers it by only ≈ 0.7 %, about one RGBE step).
/// Measured: 0.86 pitches.
const PEAK_TEXELS: f64 = 2.0;
/// The first moment `Σ E(n) n ΔΩ` of the irradiance map points at the bright texel within
/// this angle (radians): symmetric lobe, RGBE rounding averaged over the map. Measured `4.9e-4`.
const MOMENT_TOL: f64 = 5e-3;
/// Band-1 direction of a projected single bright texel against its direction (radians): `f32`
/// rounding of the sums and of the SH rotation (~`1e-6` per coefficient). Measured: below the
/// `f64` resolution of the angle (`≈ 1e-8`).
const DIRECTION_TOL: f64 = 1e-4;

/// `reconstruction.hdr` of a band-limited map against its coefficients evaluated at the output
/// texel centres, relative to the map's peak: one RGBE step of the output and one of the
/// source (the 8-bit mantissa spans `[128, 255]`, so a step is up to `2⁻⁷` of the value), the
/// projection's midpoint error being small beside them (a furnace's is `3e-5` at 128 rows,
/// `∝ 1/rows²`, so `≈ 1e-4` at the source's 64; env module docs). Measured:
/// `8.7e-3` (order 3), `8.2e-3` (order 2).
const RECON_REL_TOL: f32 = 2.0 / 128.0;

/// Exit code `code` and one stderr line containing every needle.
fn assert_fails(o: &Output, code: i32, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

/// A `w × h` map, black but for `bright` at texel `(bx, by)`, written as `.hdr` in `dir`.
fn bright_texel_map(dir: &TempDir, name: &str, w: u32, h: u32, at: (u32, u32)) -> PathBuf {
    let img = RgbImage::from_fn(w, h, |x, y| {
        if (x, y) == at {
            [1000.0, 500.0, 250.0]
        } else {
            [0.0; 3]
        }
    })
    .expect("image");
    let p = dir.join(name);
    save_hdr(&p, &img).expect("save");
    p
}

fn furnace_map(dir: &TempDir, name: &str, w: u32, h: u32) -> PathBuf {
    let p = dir.join(name);
    save_hdr(&p, &RgbImage::new(w, h, [1.0; 3]).expect("image")).expect("save");
    p
}

/// The angle between two non-zero vectors, in `f64`.
fn angle(a: Vec3, b: Vec3) -> f64 {
    let a = [f64::from(a.x), f64::from(a.y), f64::from(a.z)];
    let b = [f64::from(b.x), f64::from(b.y), f64::from(b.z)];
    let dot: f64 = a.iter().zip(&b).map(|(p, q)| p * q).sum();
    let len = |v: &[f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
    (dot / (len(&a) * len(&b))).clamp(-1.0, 1.0).acos()
}

/// The direction band 1 of the red channel points at (`y1-1, y10, y11 ∝ y, z, x`): for one
/// bright texel, exactly its direction.
fn band1_direction(sh: &ShRgb<16>) -> Vec3 {
    let c = &sh.r.coeffs;
    Vec3::new(c[3], c[1], c[2])
}

// ---------------------------------------------------------------------------------------
// The env: light term

#[test]
fn env_furnace_equals_ambient_one() {
    let dir = TempDir::new("furnace-spec");
    let p = furnace_map(&dir, "white.hdr", 256, 128);
    let env = spec_radiance(&format!("env:{}", p.display()));
    let ambient = spec_radiance("ambient:1,1,1");
    let d = max_diff(&env, &ambient);
    let tol = furnace_coeff_tol(128);
    assert!(
        d <= tol,
        "env furnace vs ambient:1,1,1: max coefficient difference {d:e} > {tol:e}"
    );
}

#[test]
fn env_terms_add_with_plus_and_intensity_scales() {
    let dir = TempDir::new("plus");
    let p = bright_texel_map(&dir, "spot.hdr", 64, 32, (20, 9));
    let path = p.display().to_string();
    let one = spec_radiance(&format!("env:{path}"));
    // × 2 is exact in binary floating point: the coefficients double bit for bit.
    let two = spec_radiance(&format!("env:{path},intensity=2"));
    for (a, b) in one.channels().into_iter().zip(two.channels()) {
        for (x, y) in a.coeffs.iter().zip(&b.coeffs) {
            assert_eq!(2.0 * x, *y, "intensity=2 does not double");
        }
    }
    assert_eq!(
        spec_radiance(&format!("env:{path},intensity=0")),
        ShRgb::ZERO
    );
    // `+` sums the terms.
    let mut sum = one;
    sum += spec_radiance("ambient:0.5,0.5,0.5");
    let both = spec_radiance(&format!("env:{path} + ambient:0.5,0.5,0.5"));
    let d = max_diff(&sum, &both);
    assert!(d <= 1e-6, "env + ambient vs the sum: {d:e}");
}

#[test]
fn env_bright_texel_direction_and_rotate_sense() {
    let dir = TempDir::new("rotate");
    // A texel near +X (u ≈ 3/4), just above the horizon.
    let (w, h, at) = (64, 32, (48, 14));
    let p = bright_texel_map(&dir, "spot.hdr", w, h, at);
    let d = latlong::texel_direction(w, h, at.0, at.1);
    assert!(d.x > 0.95, "the test texel should look along +X: {d:?}");
    let path = p.display().to_string();

    let plain = spec_radiance(&format!("env:{path}"));
    let a = angle(band1_direction(&plain), d);
    assert!(a <= DIRECTION_TOL, "unrotated: {a:e} rad from the texel");

    // rotate=90: right-handed about +Y, counter-clockwise seen from above (looking down −Y):
    // (x, y, z) → (z, y, −x), so +X goes to −Z. Written out here, independent of the library.
    let rotated = spec_radiance(&format!("env:{path},rotate=90"));
    let want = Vec3::new(d.z, d.y, -d.x);
    assert!(want.z < -0.95, "+X should go to −Z: {want:?}");
    let r = Mat3::rotation_y(90f32.to_radians()).mul_vec(d);
    assert!(angle(r, want) <= DIRECTION_TOL, "Mat3::rotation_y sense");
    let got = band1_direction(&rotated);
    let a = angle(got, want);
    assert!(
        a <= DIRECTION_TOL,
        "rotate=90: {a:e} rad from R·d = {want:?} (got {got:?})"
    );
    // The light's peak moved there: the reconstruction is brighter at R·d than at d.
    assert!(rotated.eval(want)[0] > rotated.eval(d)[0] + 1.0);
    // Rotation about +Y keeps band 0 and each band's energy.
    for l in 0..=3 {
        let (e0, e1) = (plain.r.band_energy(l), rotated.r.band_energy(l));
        assert!(
            (e0 - e1).abs() <= 1e-5 * e0.max(1.0),
            "band {l} energy {e0} → {e1}"
        );
    }
    // rotate=-90 goes the other way, to +Z.
    let back = spec_radiance(&format!("env:{path},rotate=-90"));
    let want = Vec3::new(-d.z, d.y, d.x);
    assert!(want.z > 0.95);
    let a = angle(band1_direction(&back), want);
    assert!(a <= DIRECTION_TOL, "rotate=-90: {a:e} rad");
}

#[test]
fn clamp_summary_wording() {
    let r = |negative, nan, infinite| TexelReport {
        texels: 1000,
        negative,
        nan,
        infinite,
    };
    assert_eq!(clamp_summary(&r(0, 0, 0)), "no bad texels");
    assert_eq!(clamp_summary(&r(1, 0, 0)), "1 negative texel clamped to 0");
    assert_eq!(
        clamp_summary(&r(11, 0, 0)),
        "11 negative texels clamped to 0"
    );
    assert_eq!(
        clamp_summary(&r(3, 2, 1)),
        "6 texels clamped to 0 (3 negative, 2 NaN, 1 infinite)"
    );
}

/// An OpenEXR map with 3 negative, 2 NaN and 1 infinite texel (RGBE cannot store them).
fn bad_texel_exr(dir: &TempDir) -> PathBuf {
    let (w, h) = (16u32, 8u32);
    let mut data = vec![0.5f32; (w * h * 3) as usize];
    for (i, v) in [
        (0, -1.0),
        (7, -0.5),
        (40, -2.0),
        (50, f32::NAN),
        (60, f32::NAN),
    ] {
        data[i * 3] = v;
    }
    data[70 * 3 + 1] = f32::INFINITY;
    let img = image::Rgb32FImage::from_raw(w, h, data).expect("buffer size");
    let p = dir.join("bad.exr");
    image::DynamicImage::ImageRgb32F(img)
        .save(&p)
        .expect("write exr");
    p
}

#[test]
fn env_reports_clamped_texels_on_stderr() {
    let dir = TempDir::new("clamped");
    let p = bad_texel_exr(&dir);
    let spec = format!("env:{}", p.display());
    let o = shlight(&dir, &["irradiance-table", "--light", &spec]);
    assert_ok(&o);
    let err = stderr(&o);
    let line = format!(
        "env {}: 16×8, 6 texels clamped to 0 (3 negative, 2 NaN, 1 infinite)",
        p.display()
    );
    assert_eq!(err.trim_end(), line);
    // The same count from the command.
    let o = shlight(
        &dir,
        &["irradiance", "bad.exr", "--out", "o", "--width", "16"],
    );
    assert_ok(&o);
    assert!(
        stdout(&o).contains("6 texels clamped to 0 (3 negative, 2 NaN, 1 infinite)"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn bad_env_specs_exit_codes_and_messages() {
    let dir = TempDir::new("bad-spec");
    let map = furnace_map(&dir, "ok.hdr", 16, 8);
    std::fs::write(dir.join("notes.txt"), "not an image").expect("write");
    let m = map.display().to_string();
    let table = |spec: &str| shlight(&dir, &["irradiance-table", "--light", spec]);
    // Syntax: exit 2, at parse time, naming the term and the bad part.
    for (spec, needles) in [
        (
            format!("env:{m},gain=2"),
            &["unknown key `gain`", "env:"][..],
        ),
        (
            format!("env:{m},rotate=ninety"),
            &["`ninety`", "not a finite number"],
        ),
        (
            format!("env:{m},intensity=nan"),
            &["`nan`", "not a finite number"],
        ),
        (
            format!("env:{m},intensity=-1"),
            &["intensity `-1` is negative"],
        ),
        (
            format!("env:{m},intensity=1e31"),
            &["intensity `1e31` is too large"],
        ),
        (
            format!("env:{m},rotate=1,rotate=2"),
            &["`rotate` is given twice"],
        ),
        (format!("env:{m},rotate"), &["`rotate` is not key=value"]),
        ("env:,rotate=3".to_string(), &["the path is empty"]),
        ("env".to_string(), &["expected env:PATH"]),
    ] {
        let o = table(&spec);
        assert_fails(&o, 2, needles);
        assert!(stderr(&o).contains("--light"), "{}", stderr(&o));
    }
    // Files: exit 1, like an unreadable mesh, with the loader's message naming the file.
    assert_fails(
        &table("env:missing.hdr"),
        1,
        &["env:missing.hdr", "missing.hdr: cannot read"],
    );
    assert_fails(
        &table("env:notes.txt+ambient:1,1,1"),
        1,
        &["notes.txt: not an image"],
    );
    // A good file with good parameters works.
    assert_ok(&table(&format!("env:{m},rotate=45,intensity=0.5")));
}

// ---------------------------------------------------------------------------------------
// shlight irradiance

fn read_hdr(p: &Path) -> LatLong {
    load_latlong(p).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn irradiance_of_a_furnace_is_one() {
    let dir = TempDir::new("furnace-cmd");
    furnace_map(&dir, "white.hdr", 64, 32);
    let o = shlight(
        &dir,
        &[
            "irradiance",
            "white.hdr",
            "--out",
            "out/fig",
            "--width",
            "32",
        ],
    );
    assert_ok(&o);
    let out = stdout(&o);
    assert!(out.contains("no bad texels"), "{out}");
    for f in FILES {
        let p = dir.join("out/fig").join(f);
        assert!(p.is_file(), "{} missing", p.display());
        assert!(
            out.contains(
                &p.strip_prefix(dir.path())
                    .unwrap_or(&p)
                    .display()
                    .to_string()
            )
        );
    }
    let names: Vec<String> = std::fs::read_dir(dir.join("out/fig"))
        .expect("read dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names.len(),
        FILES.len(),
        "extra or temporary files: {names:?}"
    );
    for f in ["irradiance.hdr", "reconstruction.hdr", "source.hdr"] {
        let map = read_hdr(&dir.join("out/fig").join(f));
        assert_eq!((map.width(), map.height()), (32, 16));
        let worst = map
            .image()
            .texels()
            .iter()
            .flatten()
            .map(|v| (v - 1.0).abs())
            .fold(0.0f32, f32::max);
        assert!(worst <= HDR_FURNACE_TOL, "{f}: |E/π − 1| up to {worst:e}");
    }
    let fig = image::open(dir.join("out/fig/side-by-side.png")).expect("png");
    assert_eq!((fig.width(), fig.height()), (3 * 32 + 2 * GAP, 16));
}

#[test]
fn irradiance_peak_of_a_bright_texel_is_at_its_direction() {
    let dir = TempDir::new("peak");
    let (w, h, at) = (64, 32, (21, 10));
    bright_texel_map(&dir, "spot.hdr", w, h, at);
    let o = shlight(
        &dir,
        &["irradiance", "spot.hdr", "--out", "o", "--width", "64"],
    );
    assert_ok(&o);
    let irr = read_hdr(&dir.join("o/irradiance.hdr"));
    let want = latlong::texel_direction(w, h, at.0, at.1);
    let (mut best, mut best_at) = (f32::MIN, (0, 0));
    let mut moment = [0.0f64; 3];
    for y in 0..irr.height() {
        let dw = irr.texel_solid_angle(y);
        for x in 0..irr.width() {
            let v = irr.image().get(x, y).map_or(0.0, |t| t[0]);
            if v > best {
                (best, best_at) = (v, (x, y));
            }
            let n = irr.direction(x, y);
            for (m, c) in moment.iter_mut().zip([n.x, n.y, n.z]) {
                *m += f64::from(v) * f64::from(c) * dw;
            }
        }
    }
    let peak = irr.direction(best_at.0, best_at.1);
    let a = angle(peak, want);
    let pitch = std::f64::consts::PI / f64::from(irr.height());
    assert!(
        a <= PEAK_TEXELS * pitch,
        "peak at texel {best_at:?}, {:.2} texel pitches from the bright texel {at:?}",
        a / pitch
    );
    let m = Vec3::new(moment[0] as f32, moment[1] as f32, moment[2] as f32);
    let a = angle(m, want);
    assert!(
        a <= MOMENT_TOL,
        "first moment {a:e} rad from the bright texel"
    );
}

#[test]
fn reconstruction_of_a_band_limited_map_at_order_2_and_3() {
    let dir = TempDir::new("recon");
    // Bands 0, 1 and 3: the order-2 reconstruction must drop exactly the band-3 part.
    let mut c = [0.0f32; 16];
    c[0] = 6.0; // ≈ 1.7 · √(4π): keeps the map positive
    c[1] = 1.0; // y1-1 ∝ y
    c[3] = -0.5; // y11 ∝ x
    c[9] = 0.8; // y3-3
    c[12] = 0.6; // y30
    let sh3 = Sh::<16>::new(c);
    let mut sh2 = sh3;
    sh2.coeffs[9..].fill(0.0);
    let src = LatLong::from_fn(128, 64, |d: Vec3| [sh3.eval(d); 3]).expect("map");
    let peak = src
        .image()
        .texels()
        .iter()
        .map(|t| t[0])
        .fold(0.0f32, f32::max);
    save_hdr(dir.join("bl.hdr"), src.image()).expect("save");
    for (order, want, other) in [("3", &sh3, &sh2), ("2", &sh2, &sh3)] {
        let out = format!("o{order}");
        let args = [
            "irradiance",
            "bl.hdr",
            "--out",
            &out,
            "--width",
            "64",
            "--order",
            order,
        ];
        assert_ok(&shlight(&dir, &args));
        let rec = read_hdr(&dir.join(&out).join("reconstruction.hdr"));
        let (mut worst, mut apart) = (0.0f32, 0.0f32);
        for y in 0..rec.height() {
            for x in 0..rec.width() {
                let got = rec.image().get(x, y).map_or(f32::NAN, |t| t[0]);
                let d = rec.direction(x, y);
                worst = worst.max((got - want.eval(d)).abs() / peak);
                apart = apart.max((got - other.eval(d)).abs() / peak);
            }
        }
        assert!(
            worst <= RECON_REL_TOL,
            "order {order}: relative error up to {worst:e}"
        );
        // Band 3 is visible: the other order's expansion is far off.
        assert!(
            apart > 10.0 * RECON_REL_TOL,
            "order {order}: band 3 not told apart ({apart:e})"
        );
    }
}

#[test]
fn irradiance_bad_arguments_and_files() {
    let dir = TempDir::new("bad-args");
    furnace_map(&dir, "ok.hdr", 16, 8);
    std::fs::write(dir.join("notes.txt"), "not an image").expect("write");
    std::fs::write(dir.join("a-file"), "").expect("write");
    for (args, needles) in [
        (
            &["irradiance", "--out", "o"][..],
            &["needs an environment map"][..],
        ),
        (&["irradiance", "ok.hdr"], &["needs --out DIR"]),
        (
            &["irradiance", "ok.hdr", "x.hdr", "--out", "o"],
            &["unexpected argument `x.hdr`"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "o", "--width", "9"],
            &["--width", "`9`", "even"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "o", "--width", "4"],
            &["--width", "8..=8192"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "o", "--order", "4"],
            &["--order", "`4`"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "o", "--exposure", "x"],
            &["--exposure", "`x`"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "o", "--size", "3"],
            &["unknown flag `--size`"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "o", "--out", "p"],
            &["`--out` is given twice"],
        ),
        (
            &["irradiance", "ok.hdr", "--out"],
            &["`--out` needs a value"],
        ),
        (
            &["irradiance", "ok.hdr", "-x", "--out", "o"],
            &["unexpected argument `-x`"],
        ),
    ] {
        assert_fails(&shlight(&dir, args), 2, needles);
    }
    assert!(!dir.join("o").exists(), "a usage error wrote output");
    for (args, needles) in [
        (
            &["irradiance", "missing.exr", "--out", "o"][..],
            &["missing.exr: cannot read"][..],
        ),
        (
            &["irradiance", "notes.txt", "--out", "o"],
            &["notes.txt: not an image"],
        ),
        (
            &["irradiance", "ok.hdr", "--out", "a-file", "--width", "8"],
            &["a-file"],
        ),
    ] {
        assert_fails(&shlight(&dir, args), 1, needles);
    }
    assert!(!dir.join("o").exists(), "a failed load wrote output");
    for args in [
        &["irradiance", "--help"][..],
        &["help", "irradiance"],
        &["irradiance", "x", "-h"],
    ] {
        let o = shlight(&dir, args);
        assert_ok(&o);
        assert!(
            stdout(&o).contains("shlight irradiance ENV --out DIR"),
            "{}",
            stdout(&o)
        );
    }
    let o = shlight(&dir, &["--help"]);
    assert!(stdout(&o).contains("env:PATH[,rotate=DEG,intensity=K]"));
    assert!(stdout(&o).contains("shlight irradiance ENV"));
}

// ---------------------------------------------------------------------------------------
// Real data

fn data_dir() -> PathBuf {
    match std::env::var_os("SHLIGHT_DATA_DIR") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"),
    }
}

#[test]
#[ignore = "needs ../shared/data"]
fn real_maps_report_their_clamped_texels() {
    let dir = TempDir::new("real");
    for (name, count) in [("sky.exr", 11), ("studio.exr", 798), ("sky.hdr", 0)] {
        let p = data_dir().join(name);
        let path = p.display().to_string();
        let o = shlight(
            &dir,
            &["irradiance", &path, "--out", name, "--width", "128"],
        );
        assert_ok(&o);
        let want = if count == 0 {
            "no bad texels".to_string()
        } else {
            format!("{count} negative texels clamped to 0")
        };
        assert!(stdout(&o).contains(&want), "{name}: {}", stdout(&o));
        for f in FILES {
            assert!(dir.join(name).join(f).is_file(), "{name}/{f}");
        }
        let o = shlight(
            &dir,
            &["irradiance-table", "--light", &format!("env:{path}")],
        );
        assert_ok(&o);
        assert!(stderr(&o).contains(&want), "{name}: {}", stderr(&o));
    }
}

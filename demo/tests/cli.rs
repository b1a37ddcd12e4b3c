//! The `shlight` binary as a user runs it: help, bad arguments, bad files, export, the
//! transfer cache, atomic writes, rendering. (The library alone: `tests/library.rs`.)
//!
//! Every test that runs the binary works in its own temporary directory with its own
//! `SHLIGHT_CACHE_DIR`, so tests never share a cache or an output file.

use shlight_raster::Mesh;
use shlight_raster::transfer::Transfer;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Exported radiance against `ρ c √(4π) T₀₀ / π` recomputed here from the cached transfer.
const RADIANCE_TOL: f32 = 1e-6;

mod common;
use common::{TempDir, assert_ok, shlight_in, stderr, stdout};

/// Every file under `dir`, recursively.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// Leftovers of a non-atomic or failed write: temporary files or checkpoints.
fn assert_no_temp_files(dir: &Path) {
    let left: Vec<_> = files(dir)
        .into_iter()
        .filter(|p| {
            let n = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            n.contains(".tmp-") || n.ends_with(".ckpt")
        })
        .collect();
    assert!(left.is_empty(), "temporary files left behind: {left:?}");
}

fn cache_files(dir: &TempDir) -> Vec<PathBuf> {
    files(&dir.cache())
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "sht"))
        .collect()
}

// ---------------------------------------------------------------------------------------
// Help and bad arguments

#[test]
fn help_for_every_command() {
    let dir = TempDir::new("help");
    for (args, needle) in [
        (&["--help"][..], "USAGE"),
        (&["-h"], "USAGE"),
        (&["help"], "USAGE"),
        (&["help", "render"], "shlight render"),
        (&["render", "--help"], "--shading"),
        (&["render", "--size", "64x48", "--help"], "--shading"),
        (&["help", "export"], "--format"),
        (&["export", "--help"], "--format"),
        (&["irradiance-table", "--help"], "quadratic form"),
        (&["help", "irradiance-table"], "quadratic form"),
    ] {
        let o = shlight_in(&dir, args);
        assert_ok(&o);
        assert!(stdout(&o).contains(needle), "{args:?}: {}", stdout(&o));
    }
    // Flags documented in every command's help.
    let render = stdout(&shlight_in(&dir, &["render", "--help"]));
    for flag in [
        "--mesh",
        "--transfer",
        "--order",
        "--samples",
        "--bounces",
        "--light",
        "--eye",
        "--target",
        "--up",
        "--fov",
        "--size",
        "--ssaa",
        "--albedo",
        "--exposure",
        "--tonemap",
        "--shading",
        "--background",
        "--out",
        "--threads",
    ] {
        assert!(render.contains(flag), "render --help lacks {flag}");
    }
    let v = shlight_in(&dir, &["--version"]);
    assert_ok(&v);
    assert!(stdout(&v).starts_with("shlight "));
    assert!(files(dir.path()).is_empty(), "help wrote files");
}

#[test]
fn bad_arguments_exit_2_with_one_line_naming_the_problem() {
    let dir = TempDir::new("badargs");
    for (args, needles) in [
        (&["--frobnicate"][..], &["--frobnicate"][..]),
        (&["frobnicate"], &["frobnicate"]),
        (&["help", "frobnicate"], &["frobnicate"]),
        (&["render", "stray"], &["stray"]),
        (&["render", "--size"], &["--size", "needs a value"]),
        (&["render", "--size", "0x48"], &["--size", "0x48"]),
        (&["render", "--size", "64by48"], &["--size", "64by48"]),
        (
            &["render", "--size", "64x48", "--size", "64x48"],
            &["--size", "twice"],
        ),
        (&["render", "--ssaa", "3"], &["--ssaa", "`3`", "1, 2, 4"]),
        (&["render", "--fov", "180"], &["--fov", "180"]),
        (&["render", "--fov", "nan"], &["--fov", "nan"]),
        (
            &["render", "--samples", "1000"],
            &["--samples", "1000", "perfect square"],
        ),
        (
            &["render", "--samples", "4194304"],
            &["--samples", "4194304", "1048576"],
        ),
        (&["render", "--samples", "-4"], &["--samples", "-4"]),
        (&["render", "--bounces", "300"], &["--bounces", "300"]),
        (
            &["render", "--transfer", "xx"],
            &["--transfer", "xx", "du, ds, ir"],
        ),
        (&["render", "--order", "4"], &["--order", "4"]),
        (&["render", "--tonemap", "filmic"], &["--tonemap", "filmic"]),
        (&["render", "--shading", "flat"], &["--shading", "flat"]),
        (&["render", "--albedo", "1.5,0,0"], &["--albedo", "1.5,0,0"]),
        (&["render", "--albedo", "1,0"], &["--albedo", "1,0"]),
        (&["render", "--eye", "1,2,x"], &["--eye", "`x`"]),
        (&["render", "--up", "0,0,0"], &["--up", "zero"]),
        (&["render", "--threads", "0"], &["--threads", "0"]),
        (
            &["render", "--background", "blue"],
            &["--background", "blue"],
        ),
        (&["render", "--exposure", "inf"], &["--exposure", "inf"]),
        (&["render", "--out="], &["--out", "empty"]),
        (
            &["render", "--light", "dir:0,1"],
            &["--light", "dir:0,1", "3 numbers"],
        ),
        (&["render", "--light", "lamp:1"], &["--light", "lamp"]),
        (
            &["render", "--light", "ambient:1,1,1+"],
            &["--light", "empty term"],
        ),
        (
            &["render", "--light", "ambient:-1,1,1"],
            &["--light", "ambient:-1,1,1", "negative"],
        ),
        (&["render", "--light", "dir:0,0,0"], &["--light", "zero"]),
        (&["export", "--eye", "1,2,3"], &["--eye", "export"]),
        (&["export", "--format", "obj"], &["--format", "obj"]),
        (&["irradiance-table", "--mesh", "x.obj"], &["--mesh"]),
    ] {
        let o = shlight_in(&dir, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(
            err.lines().count(),
            1,
            "{args:?}: one-line error expected: {err}"
        );
        for n in needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    // Nothing was computed or written for bad arguments.
    assert!(files(dir.path()).is_empty(), "{:?}", files(dir.path()));
}

#[test]
fn camera_that_cannot_be_built_is_a_usage_error() {
    let dir = TempDir::new("badcam");
    let o = shlight_in(
        &dir,
        &[
            "render",
            "--shading",
            "normals",
            "--size",
            "16x16",
            "--eye",
            "0,0,1",
            "--target",
            "0,0,1",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("eye equals target"), "{}", stderr(&o));
}

/// A camera that cannot be built is reported before the precompute (which may take long),
/// not after it: nothing is computed or cached.
#[test]
fn bad_camera_is_reported_before_the_precompute() {
    let dir = TempDir::new("badcam-early");
    for cmd in ["render", "animate"] {
        for view in [
            &["--eye", "0,0,1", "--target", "0,0,1"][..],
            &["--eye", "0,3,0", "--target", "0,0,0", "--up", "0,1,0"][..],
        ] {
            let mut args = vec![cmd, "--samples", "4096", "--size", "16x16"];
            args.extend_from_slice(view);
            let o = shlight_in(&dir, &args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
            assert!(err.contains("camera"), "{args:?}: {err}");
            assert!(
                !stdout(&o).contains("transfer:"),
                "{args:?}: {}",
                stdout(&o)
            );
            assert!(
                cache_files(&dir).is_empty(),
                "{args:?}: {:?}",
                cache_files(&dir)
            );
        }
    }
}

#[test]
fn bad_mesh_files_exit_1_with_the_loader_message() {
    let dir = TempDir::new("badmesh");
    std::fs::write(dir.path().join("junk.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    std::fs::write(
        dir.path().join("junk.ply"),
        "ply\nformat ascii 1.0\nelement vertex 99\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("empty.obj"), "").unwrap();
    for name in ["missing.obj", "junk.obj", "junk.ply", "empty.obj"] {
        for cmd in ["render", "export"] {
            let o = shlight_in(&dir, &[cmd, "--mesh", name, "--samples", "4"]);
            assert_eq!(o.status.code(), Some(1), "{cmd} {name}: {}", stderr(&o));
            let err = stderr(&o);
            assert_eq!(err.lines().count(), 1, "{err}");
            assert!(err.contains(name), "{cmd} {name}: {err}");
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    assert!(cache_files(&dir).is_empty());
}

// ---------------------------------------------------------------------------------------
// irradiance-table

fn parse_table(text: &str) -> Vec<[f32; 3]> {
    text.lines()
        .filter_map(|l| l.trim_start().strip_prefix("n = "))
        .map(|l| {
            let v: Vec<f32> = l
                .split_whitespace()
                .skip(1)
                .map(|x| x.parse().expect("a number"))
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn irradiance_table_paths_agree_and_the_furnace_is_one() {
    let dir = TempDir::new("table");
    let o = shlight_in(&dir, &["irradiance-table"]);
    assert_ok(&o);
    let text = stdout(&o);
    assert!(
        text.contains("default sun + sky") && text.contains("Grace Cathedral"),
        "{text}"
    );
    assert_eq!(parse_table(&text).len(), 12, "{text}");
    for line in text.lines().filter(|l| l.contains("largest difference")) {
        let v: f32 = line
            .rsplit(' ')
            .next()
            .and_then(|s| s.parse().ok())
            .expect("a number");
        assert!(v < 1e-5, "paths disagree: {line}");
    }
    let o = shlight_in(&dir, &["irradiance-table", "--light", "ambient:1,1,1"]);
    assert_ok(&o);
    let rows = parse_table(&stdout(&o));
    assert_eq!(rows.len(), 6);
    // Printed with 4 decimals.
    assert!(
        rows.iter().flatten().all(|v| (v - 1.0).abs() <= 5e-5),
        "{rows:?}"
    );
}

// ---------------------------------------------------------------------------------------
// export, the cache, atomic writes

/// Quick transfer flags for tests.
const QUICK: [&str; 2] = ["--samples", "16"];

#[test]
fn export_round_trips_through_the_ply_parser() {
    let dir = TempDir::new("export");
    let bunny = Mesh::bunny();
    let mut colours: Vec<Vec<[f32; 3]>> = Vec::new();
    for format in ["binary", "ascii"] {
        let out = format!("sub/dir/lit-{format}.ply");
        let o = shlight_in(
            &dir,
            &[
                "export",
                "--out",
                &out,
                "--format",
                format,
                "--light",
                "ambient:0.5,0.5,0.5",
                "--albedo",
                "0.8,0.6,0.4",
                QUICK[0],
                QUICK[1],
            ],
        );
        assert_ok(&o);
        assert!(stdout(&o).contains(&out), "{}", stdout(&o));
        let bytes = std::fs::read(dir.path().join(&out)).expect("the PLY exists");
        let header = String::from_utf8_lossy(&bytes[..bytes.len().min(600)]).into_owned();
        for p in [
            "property float nx",
            "property float red",
            "property float blue",
        ] {
            assert!(header.contains(p), "{header}");
        }
        let ply = shlight_raster::ply::parse(&bytes).expect("shlight's parser reads it back");
        let d = &ply.data;
        assert_eq!(d.positions, bunny.positions(), "{format}: positions");
        assert_eq!(
            d.normals.as_deref(),
            Some(bunny.normals()),
            "{format}: normals"
        );
        assert_eq!(d.triangles, bunny.triangles(), "{format}: triangles");
        colours.push(d.albedo.clone().expect("red green blue read back"));
    }
    // ASCII floats are the shortest round-trip form: the same bits as binary.
    assert_eq!(colours[0], colours[1]);
    // Under ambient c the exit radiance is ρ c √(4π) T₀₀ / π (DS, unit light per channel).
    let cache = cache_files(&dir);
    assert_eq!(cache.len(), 1, "{cache:?}");
    let t = Transfer::<16>::read(&cache[0], &bunny).expect("the cached transfer reads");
    let t = t.mono().expect("DS is one channel");
    let k = (4.0 * std::f32::consts::PI).sqrt() / std::f32::consts::PI;
    let mut worst = 0.0f32;
    for (c, tv) in colours[0].iter().zip(t) {
        for (ch, rho) in c.iter().zip([0.8f32, 0.6, 0.4]) {
            let want = rho * 0.5 * k * tv.coeffs[0];
            worst = worst.max((ch - want).abs());
        }
    }
    assert!(worst <= RADIANCE_TOL, "exported radiance off by {worst:e}");
    assert_no_temp_files(dir.path());
}

#[test]
fn export_interreflected_and_order_2() {
    let dir = TempDir::new("export-ir");
    let o = shlight_in(
        &dir,
        &[
            "export",
            "--out",
            "ir.ply",
            "--transfer",
            "ir",
            "--bounces",
            "2",
            "--order",
            "2",
            "--light",
            "ambient:0.5,0.5,0.5",
            QUICK[0],
            QUICK[1],
        ],
    );
    assert_ok(&o);
    assert!(
        stdout(&o).contains("ir with 2 bounces, order 2"),
        "{}",
        stdout(&o)
    );
    let ply = shlight_raster::ply::parse(&std::fs::read(dir.path().join("ir.ply")).unwrap())
        .expect("reads back");
    let rgb = ply.data.albedo.expect("colours");
    // Interreflection adds light: at least the shadowed value somewhere, never negative.
    assert!(rgb.iter().flatten().all(|v| *v >= 0.0));
    assert!(rgb.iter().any(|c| c[0] > 0.3), "too dark: {:?}", &rgb[..4]);
    let names: Vec<String> = cache_files(&dir)
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.len() == 1 && names[0].contains("-ir-o2-s16-b2-"),
        "{names:?}"
    );
}

fn timings_line(text: &str) -> String {
    text.lines()
        .find(|l| l.starts_with("timings:"))
        .unwrap_or("")
        .to_string()
}

#[test]
fn second_run_with_another_light_uses_the_cache() {
    let dir = TempDir::new("cache");
    let first = shlight_in(
        &dir,
        &[
            "export", "--out", "a.ply", "--light", "grace", QUICK[0], QUICK[1],
        ],
    );
    assert_ok(&first);
    assert!(stdout(&first).contains("computed in"), "{}", stdout(&first));
    assert!(
        timings_line(&stdout(&first)).contains("precompute "),
        "{}",
        stdout(&first)
    );
    let second = shlight_in(
        &dir,
        &[
            "export",
            "--out",
            "b.ply",
            "--light",
            "dir:1,1,1:2,2,2",
            QUICK[0],
            QUICK[1],
        ],
    );
    assert_ok(&second);
    let text = stdout(&second);
    assert!(text.contains(": cached "), "{text}");
    assert!(!text.contains("computed in"), "{text}");
    assert!(timings_line(&text).contains("precompute cached"), "{text}");
    assert_eq!(cache_files(&dir).len(), 1);
    // The render path reads the same cache.
    let third = shlight_in(
        &dir,
        &[
            "render", "--size", "16x12", "--light", "grace", QUICK[0], QUICK[1],
        ],
    );
    assert_ok(&third);
    assert!(
        stdout(&third).contains(": cached "),
        "{}\n{}",
        stdout(&third),
        stderr(&third)
    );
    // Other parameters are another key: another file.
    let fourth = shlight_in(&dir, &["export", "--out", "c.ply", "--samples", "25"]);
    assert_ok(&fourth);
    assert!(stdout(&fourth).contains("computed in"));
    assert_eq!(cache_files(&dir).len(), 2);
    assert_no_temp_files(dir.path());
}

#[test]
fn damaged_or_mismatched_cache_files_are_reported_and_recomputed() {
    let dir = TempDir::new("cache-bad");
    assert_ok(&shlight_in(
        &dir,
        &["export", "--out", "a.ply", QUICK[0], QUICK[1]],
    ));
    let files = cache_files(&dir);
    let [file] = files.as_slice() else {
        panic!("{files:?}")
    };
    let good = std::fs::read(file).unwrap();
    // One flipped payload byte: the checksum catches it.
    let mut bad = good.clone();
    bad[100] ^= 0x40;
    std::fs::write(file, &bad).unwrap();
    let o = shlight_in(&dir, &["export", "--out", "b.ply", QUICK[0], QUICK[1]]);
    assert_ok(&o);
    assert!(
        stderr(&o).contains("unusable") && stderr(&o).contains("damaged"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("computed in"), "{}", stdout(&o));
    assert_eq!(
        std::fs::read(file).unwrap(),
        good,
        "recomputed bit-identically"
    );
    // Truncated.
    std::fs::write(file, &good[..50]).unwrap();
    let o = shlight_in(&dir, &["export", "--out", "b.ply", QUICK[0], QUICK[1]]);
    assert_ok(&o);
    assert!(stderr(&o).contains("truncated"), "{}", stderr(&o));
    // A valid file for other parameters under this key's name.
    assert_ok(&shlight_in(
        &dir,
        &["export", "--out", "c.ply", "--samples", "25"],
    ));
    let s25 = cache_files(&dir)
        .into_iter()
        .find(|p| p != file)
        .expect("the s25 file");
    std::fs::copy(&s25, file).unwrap();
    let o = shlight_in(&dir, &["export", "--out", "b.ply", QUICK[0], QUICK[1]]);
    assert_ok(&o);
    assert!(stderr(&o).contains("another samples"), "{}", stderr(&o));
    assert_eq!(std::fs::read(file).unwrap(), good);
    // Exported colours identical after every recompute.
    assert_eq!(
        std::fs::read(dir.path().join("a.ply")).unwrap(),
        std::fs::read(dir.path().join("b.ply")).unwrap()
    );
    assert_no_temp_files(dir.path());
}

#[test]
fn unwritable_output_fails_cleanly() {
    let dir = TempDir::new("unwritable");
    std::fs::create_dir_all(dir.path().join("taken.ply")).unwrap();
    let o = shlight_in(&dir, &["export", "--out", "taken.ply", QUICK[0], QUICK[1]]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("taken.ply"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert_no_temp_files(dir.path());
}

#[test]
fn threads_do_not_change_the_transfer() {
    let dir = TempDir::new("threads");
    for (i, t) in ["1", "2"].iter().enumerate() {
        let sub = format!("c{i}");
        let o = Command::new(env!("CARGO_BIN_EXE_shlight"))
            .args([
                "export",
                "--out",
                &format!("{sub}.ply"),
                "--threads",
                t,
                QUICK[0],
                QUICK[1],
            ])
            .current_dir(dir.path())
            .env("SHLIGHT_CACHE_DIR", dir.path().join(&sub))
            .output()
            .unwrap();
        assert_ok(&o);
    }
    assert_eq!(
        std::fs::read(dir.path().join("c0.ply")).unwrap(),
        std::fs::read(dir.path().join("c1.ply")).unwrap()
    );
}

// ---------------------------------------------------------------------------------------
// render (the parts that need pixels skip while the renderer is the skeleton)

#[test]
fn no_arguments_renders_the_bunny_into_out_shlight_png() {
    let dir = TempDir::new("noargs");
    let o = Command::new(env!("CARGO_BIN_EXE_shlight"))
        .current_dir(dir.path())
        .env_remove("SHLIGHT_CACHE_DIR")
        .output()
        .unwrap();
    // The default cache directory is out/cache/ under the working directory.
    let cached: Vec<_> = files(&dir.path().join("out/cache"));
    assert_eq!(
        cached.len(),
        1,
        "{cached:?}\n{}\n{}",
        stdout(&o),
        stderr(&o)
    );
    assert!(
        stdout(&o).contains("ds, order 3, 1024 samples"),
        "{}",
        stdout(&o)
    );
    assert_ok(&o);
    let text = stdout(&o);
    assert!(text.contains("out/shlight.png"), "{text}");
    let t = timings_line(&text);
    for phase in ["precompute", "relight", "raster", "encode", "total"] {
        assert!(t.contains(phase), "{phase} missing: {t}");
    }
    let img = image::open(dir.path().join("out/shlight.png"))
        .expect("a PNG")
        .to_rgba8();
    assert_eq!(img.dimensions(), (800, 600));
    assert_no_temp_files(dir.path());
}

#[test]
fn render_writes_an_opaque_png_of_the_requested_size() {
    let dir = TempDir::new("render");
    let o = shlight_in(
        &dir,
        &[
            "render",
            "--size",
            "64x48",
            "--out",
            "new/dir/r.png",
            QUICK[0],
            QUICK[1],
            "--background",
            "0,0,0",
        ],
    );
    assert_ok(&o);
    let img = image::open(dir.path().join("new/dir/r.png"))
        .expect("a PNG")
        .to_rgba8();
    assert_eq!(img.dimensions(), (64, 48));
    assert!(img.pixels().all(|p| p[3] == 255), "not opaque");
    // The bunny is in the middle, the black background at the corners.
    assert_eq!(img.get_pixel(0, 0).0[..3], [0, 0, 0]);
    assert!(
        img.get_pixel(32, 24).0[..3].iter().any(|&c| c > 0),
        "the centre is black"
    );
    assert_no_temp_files(dir.path());
}

#[test]
fn render_is_identical_for_any_thread_count() {
    let dir = TempDir::new("render-threads");
    let mut pngs = Vec::new();
    for t in ["1", "2"] {
        let out = format!("t{t}.png");
        let o = shlight_in(
            &dir,
            &[
                "render",
                "--size",
                "64x48",
                "--threads",
                t,
                "--out",
                &out,
                QUICK[0],
                QUICK[1],
            ],
        );
        assert_ok(&o);
        pngs.push(std::fs::read(dir.path().join(&out)).unwrap());
    }
    assert_eq!(pngs[0], pngs[1], "1 and 2 threads differ");
}

#[test]
fn shading_without_transfer_computes_no_transfer() {
    // Irradiance, normals and depth shading need no transfer: no precompute, no cache file.
    let dir = TempDir::new("render-notransfer");
    for shading in ["irradiance", "normals", "depth"] {
        let o = shlight_in(&dir, &["render", "--size", "32x24", "--shading", shading]);
        assert!(stdout(&o).contains("light: default"), "{}", stdout(&o));
        assert!(!stdout(&o).contains("transfer:"), "{}", stdout(&o));
        assert_ok(&o);
    }
    assert!(cache_files(&dir).is_empty());
}

// ---------------------------------------------------------------------------------------
// More files and caches

#[test]
fn an_unusable_cache_directory_is_a_warning_not_a_failure() {
    let dir = TempDir::new("cache-unusable");
    // The cache "directory" is a regular file: nothing can be created inside it.
    std::fs::write(dir.cache(), b"not a directory").unwrap();
    let o = shlight_in(&dir, &["export", "--out", "a.ply", QUICK[0], QUICK[1]]);
    assert_ok(&o);
    assert!(
        stderr(&o).contains("computing without the cache"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("not cached"), "{}", stdout(&o));
    assert!(dir.path().join("a.ply").is_file());
    assert_no_temp_files(dir.path());
}

#[test]
fn a_mesh_file_exports_and_dropped_triangles_are_reported() {
    let dir = TempDir::new("objfile");
    // A tetrahedron (outward, counter-clockwise faces) and one zero-area triangle.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 2 0 0\n\
               f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 1 2 5\n";
    std::fs::write(dir.path().join("tet.obj"), obj).unwrap();
    let o = shlight_in(
        &dir,
        &[
            "export",
            "--mesh",
            "tet.obj",
            "--out",
            "tet.ply",
            "--samples",
            "4",
            "--light",
            "ambient:0.25,0.25,0.25",
            "--albedo",
            "1,1,1",
        ],
    );
    assert_ok(&o);
    assert!(
        stdout(&o).contains("4 triangles (1 degenerate triangles dropped)"),
        "{}",
        stdout(&o)
    );
    let ply = shlight_raster::ply::parse(&std::fs::read(dir.path().join("tet.ply")).unwrap())
        .expect("reads back");
    assert_eq!(ply.data.triangles.len(), 4);
    // A convex mesh shadows nothing: every vertex reflects at most about ρ·c = 0.25 (the
    // 4-sample estimate of T₀₀ carries its own error; only the range is checked).
    let rgb = ply.data.albedo.expect("colours");
    assert!(
        rgb.iter().flatten().all(|v| (0.0..=0.26).contains(v)),
        "{rgb:?}"
    );
}

#[test]
fn an_interrupted_precompute_resumes_from_its_checkpoint() {
    use shlight_demo::cache::CacheKey;
    use shlight_raster::bvh::Bvh;
    use shlight_raster::transfer::{Control, TransferError, TransferOptions, precompute_to_file};
    use std::ops::ControlFlow;
    let dir = TempDir::new("resume");
    let bunny = Mesh::bunny();
    let options = TransferOptions::shadowed().with_samples(16);
    let name = CacheKey::new(&bunny, shlight_demo::setup::Order::Three, options).file_name();
    let path = dir.cache().join(&name);
    std::fs::create_dir_all(dir.cache()).unwrap();
    // Interrupt a precompute of exactly what `export --samples 16` needs after one wave.
    let mut stop = |_| ControlFlow::Break(());
    let control = Control {
        progress: Some(&mut stop),
        wave_chunks: 2,
        ..Control::default()
    };
    let r = precompute_to_file::<16, _>(&bunny, &Bvh::new(&bunny), &options, control, &path);
    assert!(matches!(r, Err(TransferError::Cancelled)), "{r:?}");
    assert!(!path.exists());
    let o = shlight_in(&dir, &["export", "--out", "a.ply", QUICK[0], QUICK[1]]);
    assert_ok(&o);
    assert!(
        stdout(&o).contains("vertex-stages from a checkpoint"),
        "{}",
        stdout(&o)
    );
    // Bit-identical to an uninterrupted run.
    let fresh = TempDir::new("resume-fresh");
    assert_ok(&shlight_in(
        &fresh,
        &["export", "--out", "a.ply", QUICK[0], QUICK[1]],
    ));
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(fresh.cache().join(&name)).unwrap()
    );
    assert_no_temp_files(dir.path());
}

/// `shlight serve`: help, bad flags (exit 2), an unbuilt page (exit 1), and a real server on
/// a free loopback port answering the page's files and refusing traversal.
#[test]
fn serve_answers_on_loopback_and_refuses_an_unbuilt_page() {
    use std::io::{BufRead, BufReader, Read, Write};
    let dir = TempDir::new("serve");
    let help = shlight_in(&dir, &["serve", "--help"]);
    assert!(help.status.success() && stdout(&help).contains("127.0.0.1"));
    for bad in [&["serve", "--port", "70000"][..], &["serve", "--bogus"]] {
        let o = shlight_in(&dir, bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).lines().count(), 1, "{bad:?}: {}", stderr(&o));
    }
    let root = dir.path().join("www");
    std::fs::create_dir_all(&root).expect("create the root");
    std::fs::write(root.join("index.html"), "<!doctype html><p>page</p>").expect("write");
    let o = shlight_in(&dir, &["serve", "--port", "0", "--root", "www"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not built"), "{}", stderr(&o));
    for f in shlight_demo::serve_cmd::BUILT_FILES {
        std::fs::write(root.join(f), b"\0asm").expect("write");
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_shlight"))
        .args(["serve", "--port", "0", "--root", "www"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("start the server");
    let mut line = String::new();
    let out = child.stdout.take().expect("piped stdout");
    BufReader::new(out)
        .read_line(&mut line)
        .expect("the server prints its address");
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|s| s.split('/').next())
        .expect("an address in the first line")
        .to_owned();
    assert!(addr.starts_with("127.0.0.1:"), "{line}");
    let get = |path: &str| {
        let mut s = std::net::TcpStream::connect(&addr).expect("connect");
        write!(s, "GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").expect("send");
        let mut r = String::new();
        let _ = s.read_to_string(&mut r);
        r
    };
    let index = get("/");
    let wasm = get("/shlight_web.wasm");
    let traversal = get("/../Cargo.toml");
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        index.starts_with("HTTP/1.1 200") && index.contains("<p>page</p>"),
        "{index}"
    );
    assert!(wasm.contains("application/wasm"), "{wasm}");
    assert!(traversal.starts_with("HTTP/1.1 404"), "{traversal}");
}

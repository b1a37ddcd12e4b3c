//! What the demo tests share: a temporary directory per test, running `shlight` in it and
//! checking its exit, and the radiance of a light spec.
#![allow(dead_code, reason = "each test binary uses its own subset")]

use shlight_core::ShRgb;
use shlight_core::window::WindowKind;
use shlight_demo::light_spec;
use shlight_demo::setup::Order;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory for one test, removed afterwards. Named after the test binary, the test
/// and the process, so parallel tests and test binaries never share one.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!(
            "shlight-{}-{name}-{}",
            env!("CARGO_CRATE_NAME"),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).expect("create the test directory");
        Self(p)
    }
    pub fn path(&self) -> &Path {
        &self.0
    }
    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
    /// The test's transfer cache (`SHLIGHT_CACHE_DIR` of [`shlight_in`]).
    pub fn cache(&self) -> PathBuf {
        self.0.join("cache")
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `shlight args…` in `dir` with `SHLIGHT_CACHE_DIR=dir/cache`.
pub fn shlight_in(dir: &TempDir, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shlight"))
        .args(args)
        .current_dir(dir.path())
        .env("SHLIGHT_CACHE_DIR", dir.cache())
        .output()
        .expect("the shlight binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that `shlight` succeeded, printing its exit status and both streams if not.
pub fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status,
        stdout(o),
        stderr(o)
    );
}

/// The world radiance of light spec `spec` at `order` with `window` (panics naming the spec
/// if it does not parse or project).
pub fn radiance(spec: &str, order: Order, window: Option<WindowKind>) -> ShRgb<16> {
    light_spec::parse(spec)
        .unwrap_or_else(|e| panic!("{spec}: {e}"))
        .radiance(order, window)
        .unwrap_or_else(|e| panic!("{spec}: {e}"))
        .sh
}

/// The largest coefficient difference of two RGB functions.
pub fn max_diff(a: &ShRgb<16>, b: &ShRgb<16>) -> f32 {
    let mut d = 0.0f32;
    for (x, y) in a.channels().into_iter().zip(b.channels()) {
        for (p, q) in x.coeffs.iter().zip(&y.coeffs) {
            d = d.max((p - q).abs());
        }
    }
    d
}

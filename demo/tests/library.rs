//! The `shlight_demo` library without the binary: the light-spec parser (good and bad specs,
//! `+` sums, the white furnace, the directional convention, windowing), argument parsing and
//! the camera built from the flags.

mod common;
use common::{max_diff, radiance};

use shlight_core::irradiance::irradiance_at_rgb;
use shlight_core::light::GRACE_CATHEDRAL;
use shlight_core::window::{WindowKind, sphere_min};
use shlight_core::{Sh, ShRgb, Vec3};
use shlight_demo::light_spec::{self, Term};
use shlight_demo::setup::Order;
use shlight_raster::Mesh;
use std::path::PathBuf;

/// Coefficients computed two ways in `f32` (closed-form projection vs the basis scaled):
/// a few ulps of values up to ~π.
const COEFF_TOL: f32 = 1e-5;

// ---------------------------------------------------------------------------------------
// The light-spec parser

#[test]
fn white_furnace_ambient_one_is_l00_sqrt_4pi() {
    let want = (4.0 * std::f32::consts::PI).sqrt();
    for window in [None, Some(WindowKind::Laplacian), Some(WindowKind::Hanning)] {
        for order in [Order::Two, Order::Three] {
            let sh = radiance("ambient:1,1,1", order, window);
            for ch in sh.channels() {
                let d = (ch.coeffs[0] - want).abs();
                assert!(d <= COEFF_TOL, "L00 off by {d:e} ({window:?}, {order:?})");
                let rest = ch.coeffs[1..].iter().fold(0.0f32, |m, c| m.max(c.abs()));
                assert!(rest <= COEFF_TOL, "non-constant part {rest:e}");
            }
            // And E(n)/π = 1 for every normal: a white surface reflects exactly 1.
            for n in [Vec3::X, -Vec3::Y, Vec3::new(0.6, 0.0, 0.8)] {
                let e = irradiance_at_rgb(&sh, n)[1] / std::f32::consts::PI;
                assert!((e - 1.0).abs() <= COEFF_TOL, "E/π = {e}");
            }
        }
    }
}

#[test]
fn directional_light_is_colour_times_the_basis_at_its_direction() {
    // dir:x,y,z:r,g,b is the delta of irradiance (r,g,b): L_i = E y_i(d), d normalised.
    let sh = radiance("dir:0,2,0:1,0.5,0.25", Order::Three, None);
    let y = Sh::<16>::basis(Vec3::Y);
    let want = ShRgb::new(y.scale(1.0), y.scale(0.5), y.scale(0.25));
    let d = max_diff(&sh, &want);
    assert!(d <= COEFF_TOL, "off by {d:e}");
    // The default colour is π: a white surface facing the light reflects radiance
    // E/π · 17/16 at order 2 (the band-limited clamped cosine at normal incidence,
    // Σ Â_l (2l+1)/(4π) = 1/4 + 1/2 + 5/16).
    let sh = radiance("dir:0,1,0", Order::Two, None);
    let e = irradiance_at_rgb(&sh, Vec3::Y)[0] / std::f32::consts::PI;
    assert!((e - 17.0 / 16.0).abs() <= COEFF_TOL, "E/π = {e}");
    // Order 2 zeroes band 3.
    assert!(sh.r.coeffs[9..].iter().all(|c| *c == 0.0));
}

#[test]
fn plus_sums_terms_and_whitespace_is_ignored() {
    let a = radiance("ambient:0.2,0.3,0.4", Order::Three, None);
    let b = radiance("dir:1,1,0:2,2,2", Order::Three, None);
    let g = radiance("grace", Order::Three, None);
    let sum = radiance(
        " ambient:0.2, 0.3,0.4 +dir:1,1,0:2,2,2+ grace ",
        Order::Three,
        None,
    );
    let mut want = a;
    want += b;
    want += g;
    let d = max_diff(&sum, &want);
    assert!(d <= COEFF_TOL, "off by {d:e}");
    let d = max_diff(&g, &GRACE_CATHEDRAL.pad());
    assert!(d == 0.0, "grace is the published probe, off by {d:e}");
    // `default` is the afternoon sky: one coefficient term (tests/animate.rs has more).
    let spec = light_spec::parse("default").unwrap();
    assert!(matches!(
        spec.terms(),
        [Term::Coefficients { name: "sky", .. }]
    ));
    assert_eq!(light_spec::parse("default+grace").unwrap().terms().len(), 2);
}

#[test]
fn windowed_lights_are_non_negative_and_keep_band_0() {
    for spec in ["dir:0.3,1,0.2", "default", "grace+dir:-1,0,0:5,5,5"] {
        for order in [Order::Two, Order::Three] {
            let raw = radiance(spec, order, None);
            let win = radiance(spec, order, Some(WindowKind::Laplacian));
            for (r, w) in raw.channels().into_iter().zip(win.channels()) {
                assert_eq!(
                    r.coeffs[0], w.coeffs[0],
                    "{spec}: the window changed band 0"
                );
                let min = match order {
                    Order::Two => sphere_min(&w.truncate()).value,
                    Order::Three => sphere_min(w).value,
                };
                assert!(min >= 0.0, "{spec} {order:?}: negative light {min:e}");
            }
        }
    }
    // The unwindowed delta does ring negative, so the window did something.
    let raw = radiance("dir:0,1,0", Order::Three, None);
    assert!(sphere_min(&raw.r).value < 0.0);
}

#[test]
fn bad_specs_name_the_term_and_the_problem() {
    for (spec, needles) in [
        ("", &["empty"][..]),
        ("+", &["empty term"]),
        ("ambient:1,1,1++grace", &["empty term"]),
        ("dir", &["dir", "dir:x,y,z"]),
        ("dir:1,2", &["`dir:1,2`", "3 numbers", "got 2"]),
        ("dir:1,2,3,4", &["3 numbers", "got 4"]),
        ("dir:1,2,3:1,1", &["colour", "3 numbers"]),
        ("dir:1,2,3:1,1,1:9", &["too many"]),
        ("dir:0,0,0", &["zero"]),
        ("dir:a,0,1", &["`a`", "not a finite number"]),
        ("dir:nan,0,1", &["`nan`"]),
        ("dir:1e40,0,1", &["`1e40`"]),
        ("ambient", &["ambient:r,g,b"]),
        ("ambient:1,-1,1", &["negative"]),
        ("grace:2", &["`grace` takes no parameters"]),
        ("default:1", &["`default` takes no parameters"]),
        (
            "env:studio.exr,gain=2",
            &["`env:studio.exr,gain=2`", "unknown key `gain`"],
        ),
        ("Grace", &["unknown light `Grace`"]),
        (":1,2,3", &["missing light name"]),
        ("ambient:1,1,1+lamp", &["`lamp`"]),
    ] {
        let e = light_spec::parse(spec).expect_err(spec).to_string();
        for n in needles {
            assert!(e.contains(n), "{spec:?}: `{n}` not in: {e}");
        }
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn key_value_lists_for_future_terms() {
    assert_eq!(
        light_spec::key_values("time=16:30, day=172,lat=48").unwrap(),
        vec![("time", "16:30"), ("day", "172"), ("lat", "48")]
    );
    for bad in ["elev", "=3", "a=1,a=2", "a=1,,b=2"] {
        assert!(light_spec::key_values(bad).is_err(), "{bad}");
    }
}

// ---------------------------------------------------------------------------------------
// Argument parsing and the camera, through the library

fn parse(args: &[&str]) -> Result<shlight_demo::args::Command, shlight_demo::CliError> {
    let v: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    shlight_demo::args::parse(&v)
}

fn render_args(args: &[&str]) -> shlight_demo::args::RenderArgs {
    match parse(args) {
        Ok(shlight_demo::args::Command::Render(r)) => r,
        other => panic!("{args:?}: {other:?}"),
    }
}

#[test]
fn argument_forms_and_defaults() {
    use shlight_raster::render::{Background, ToneMap};
    use shlight_raster::transfer::TransferKind;
    let d = render_args(&[]);
    assert_eq!(d, render_args(&["render"]));
    assert_eq!(d.out, PathBuf::from("out/shlight.png"));
    assert_eq!(d.common.transfer, TransferKind::Shadowed);
    assert_eq!(
        (d.common.order, d.common.samples, d.common.bounces),
        (Order::Three, 1024, 3)
    );
    assert_eq!(d.common.light.text(), "default");
    // `--flag=value`, `--flag value`, a leading flag meaning `render`, negative numbers.
    let r = render_args(&["--size=64X48", "--exposure", "-1.5", "--tonemap", "clamp"]);
    assert_eq!((r.view.width, r.view.height), (64, 48));
    assert_eq!(r.view.exposure, -1.5);
    assert_eq!(r.view.tonemap, ToneMap::None);
    let r = render_args(&["render", "--background", "gradient:0.1,0.2,0.3:0,0,0"]);
    assert_eq!(
        r.view.background,
        Background::Gradient {
            top: [0.1, 0.2, 0.3],
            bottom: [0.0; 3]
        }
    );
    let r = render_args(&["render", "--light", "dir:0,1,0 + ambient:0.1,0.1,0.1"]);
    assert_eq!(r.common.light.terms().len(), 2);
    for e in [
        parse(&["render", "--size", "64x48", "junk"]),
        parse(&["export", "--fov", "30"]),
    ] {
        assert_eq!(e.expect_err("a usage error").exit_code(), 2);
    }
}

#[test]
fn camera_from_flags() {
    use shlight_demo::render_cmd::camera;
    use shlight_raster::raster::{Camera, bounding_sphere};
    let mesh = Mesh::bunny();
    let (c, r) = bounding_sphere(mesh.positions()).unwrap();
    let view = render_args(&["--size", "64x48"]).view;
    let cam = camera(&mesh, &view).unwrap();
    assert_eq!(
        cam,
        Camera::framing(c, r, Vec3::Z, Vec3::Y, 30.0, 64.0 / 48.0).unwrap()
    );
    // An eye only: looks at the centre; near/far bracket the bounding sphere.
    let eye = format!("{},{},{}", c.x + r, c.y, c.z + 3.0 * r);
    let view = render_args(&["--eye", &eye]).view;
    let cam = camera(&mesh, &view).unwrap();
    assert_eq!(cam.target, c);
    let d = (c - cam.eye).length();
    assert!(
        cam.near <= d - r && cam.far >= d + r && cam.near > 0.0,
        "{cam:?}"
    );
    // An eye inside the bounding sphere still gets a positive near plane.
    let view = render_args(&["--eye", &format!("{},{},{}", c.x, c.y, c.z + 0.01)]).view;
    let cam = camera(&mesh, &view).unwrap();
    assert!(cam.near > 0.0 && cam.near < cam.far, "{cam:?}");
    // A target only: the eye backs off along +Z far enough to see the sphere around it.
    let t = Vec3::new(c.x + r, c.y, c.z);
    let view = render_args(&["--target", &format!("{},{},{}", t.x, t.y, t.z)]).view;
    let cam = camera(&mesh, &view).unwrap();
    assert_eq!(cam.target, t);
    let back = cam.eye - t;
    assert!(
        back.x.abs() < 1e-4 * r && back.y.abs() < 1e-4 * r,
        "{cam:?}"
    );
    assert!(back.z > 2.0 * r, "{cam:?}");
    let d = (c - cam.eye).length();
    assert!(
        cam.near > 0.0 && cam.near <= d - r && cam.far >= d + r,
        "{cam:?}"
    );
    // Unusable cameras are usage errors.
    for args in [
        &["--eye", "1,1,1", "--target", "1,1,1"][..],
        &["--up", "0,0,1"],
    ] {
        let e = camera(&mesh, &render_args(args).view).expect_err("bad camera");
        assert_eq!(e.exit_code(), 2, "{e}");
    }
}

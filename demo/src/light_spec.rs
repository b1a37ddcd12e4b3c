//! The `--light` spec language: terms combined with `+`, each turned into RGB SH radiance
//! through the core's [`Light`] projection, summed, and (by default) windowed so the result is
//! never negative light.
//!
//! ## Terms
//! | term | light |
//! |---|---|
//! | `dir:x,y,z[:r,g,b]` | a directional light from direction `(x, y, z)` (pointing *toward* the light, world frame, +Y up; normalised here) with **irradiance** `r,g,b` on a surface facing it, [`Light::directional`]: a white Lambertian surface facing it reflects radiance `r/π, g/π, b/π`. Default colour `π,π,π`: that surface then reflects about 1, as under `ambient:1,1,1` (the band-limited light gives `17/16` at order 2 and 3 unwindowed; the window lowers the peak). |
//! | `ambient:r,g,b` | constant radiance `r,g,b` from every direction, [`Light::ambient`]: `L00 = r·√(4π)`; a white unoccluded surface reflects `r,g,b`. |
//! | `grace` | the Grace Cathedral probe ([`GRACE_CATHEDRAL`], order 2, Ramamoorthi & Hanrahan's published coefficients). |
//! | `sky[:elev=DEG,azim=DEG,turbidity=T]`, `sky:time=HH:MM[,day=N,lat=DEG]` | the physical daylight sky with its sun (or the night's moon and ambient), [`crate::sky_spec`]. |
//! | `default` | a pleasant afternoon sky, [`crate::sky_spec::DEFAULT_SKY_SPEC`]: `sky:elev=35,azim=-40,turbidity=3`, the sun 35° up, front-left of the default camera. |
//! | `env:PATH[,rotate=DEG,intensity=K]` | a lat-long environment map (`.hdr`, `.exr`, PNG; [`shlight_raster::env::load_latlong`], mapping in [`shlight_raster::env`]) projected to order 3 with exact texel solid angles; see [Environment maps](#environment-maps). |
//!
//! Colours are linear RGB, each component `≥ 0`; numbers are decimal `f32` (`1`, `0.5`,
//! `-2e-1`), finite. Terms are case-sensitive and whitespace around numbers and terms is
//! ignored. Every error names the term and what is wrong with it ([`SpecError`]).
//!
//! ## Environment maps
//! `env:PATH` names a file (relative to the working directory; the path cannot contain `,` or
//! `+`). Parsing checks only the syntax (an empty path, an unknown key, a bad number are
//! [`SpecError`]s, exit code 2); the file is read when the radiance is computed
//! ([`LightSpec::radiance`], [`RadianceError::Env`], exit code 1 like an unreadable mesh).
//! The map is projected to order 3 RGB SH with the exact solid angle of each texel
//! ([`shlight_raster::LatLong::project`]); negative, NaN and infinite texels are clamped to 0
//! and counted, and **one line per `env:` term is printed on stderr**, e.g.
//! `env sky.exr: 512×256, 11 negative texels clamped to 0` ([`clamp_summary`]).
//! - `rotate=DEG` turns the environment about the world's **+Y** (up) axis by `DEG` degrees,
//!   right-handed: positive is **counter-clockwise seen from above** (looking down −Y), so
//!   light that came from +X comes from −Z after `rotate=90` ([`Mat3::rotation_y`] turned into
//!   an SH rotation by [`Rotation3::from_mat3`]; the lobe at `d` moves to `R·d`). Default 0.
//! - `intensity=K` multiplies the radiance by `K` in `[0, 1e30]` (default 1;
//!   [`MAX_INTENSITY`]).
//!
//! ## Extending
//! [`parse_term`] dispatches on the name before the first `:`; a new light (issue 5's
//! `sky:…`, `env:…`) is one more arm there producing a [`Term`], and [`key_values`]
//! splits `k=v,k=v` parameter lists (`sky` is such an arm, parsed in [`crate::sky_spec`]).
//!
//! ## Windowing
//! [`LightSpec::radiance`] sums the terms at order 3 (16 coefficients), truncates to the order
//! used (order 2 zeroes band 3), then by default applies the weakest window of the chosen
//! family that makes every channel non-negative over the sphere ([`non_negative_rgb`]); a
//! window never changes band 0, so `ambient:1,1,1` keeps `L00 = √(4π)` exactly.

use crate::setup::Order;
use shlight_core::light::{GRACE_CATHEDRAL, Light, LightError};
use shlight_core::rotate::Rotation3;
use shlight_core::window::{NonNegative, WindowError, WindowKind, non_negative_rgb};
use shlight_core::{Mat3, Sh, ShRgb, Vec3};
use shlight_raster::TexelReport;
use shlight_raster::env::{LoadError, load_latlong};
use std::fmt;
use std::path::PathBuf;

/// One term of a spec, validated.
#[derive(Clone, Debug, PartialEq)]
pub enum Term {
    /// A light the core projects exactly ([`Light::sh`]).
    Light(Light),
    /// Fixed coefficients (a measured probe), order 3 (zero-padded if measured at order 2).
    Coefficients {
        /// The term's name, e.g. `grace`.
        name: &'static str,
        /// The radiance.
        sh: ShRgb<16>,
    },
    /// `env:PATH[,rotate=DEG,intensity=K]`: a lat-long map, read when the radiance is computed
    /// (see [Environment maps](self#environment-maps)).
    Env(EnvTerm),
}

/// The parameters of an `env:` term.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvTerm {
    /// The term as written, e.g. `env:sky.exr,rotate=90` (for messages).
    pub text: String,
    /// The file, as written.
    pub path: PathBuf,
    /// `rotate=DEG`: degrees about +Y, counter-clockwise seen from above (finite; default 0).
    pub rotate_deg: f32,
    /// `intensity=K`: radiance scale in `[0,` [`MAX_INTENSITY`]`]` (default 1).
    pub intensity: f32,
}

/// A parsed `--light` spec: the terms in the order given.
#[derive(Clone, Debug, PartialEq)]
pub struct LightSpec {
    text: String,
    terms: Vec<Term>,
}

/// Why a spec could not be parsed: the offending term and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecError {
    /// The term as written (empty for an empty term).
    pub term: String,
    /// What is wrong, e.g. "the direction needs 3 numbers x,y,z, got 2".
    pub reason: String,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.term.is_empty() {
            write!(f, "{}", self.reason)
        } else {
            write!(f, "term `{}`: {}", self.term, self.reason)
        }
    }
}

impl std::error::Error for SpecError {}

/// The largest `intensity=K` of an `env:` term (the bound of the core's light colours).
pub const MAX_INTENSITY: f32 = 1e30;

/// Why [`LightSpec::radiance`] failed.
#[derive(Debug)]
pub enum RadianceError {
    /// The environment map of an `env:` term could not be loaded (missing, unreadable, not an
    /// image, too large, truncated, corrupt): the term as written and the loader's error,
    /// which names the file.
    Env {
        /// The term, e.g. `env:sky.exr,rotate=90`.
        term: String,
        /// The loader's error.
        source: LoadError,
    },
    /// The window search failed (see [`LightSpec::radiance`]).
    Window(WindowError),
}

impl fmt::Display for RadianceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Env { term, source } => write!(f, "term `{term}`: {source}"),
            Self::Window(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RadianceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Env { source, .. } => Some(source),
            Self::Window(e) => Some(e),
        }
    }
}

impl From<WindowError> for RadianceError {
    fn from(e: WindowError) -> Self {
        Self::Window(e)
    }
}

/// The spec used when `--light` is not given.
pub const DEFAULT_SPEC: &str = "default";

/// The default directional colour: irradiance `π` per channel, so that a white surface facing
/// the light reflects radiance about 1 (exactly 1 for the true delta; see the module docs for
/// the band-limited value).
pub const DEFAULT_DIR_COLOR: [f32; 3] = [core::f32::consts::PI; 3];

/// The radiance of a spec at one order, and the window that made it non-negative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radiance {
    /// World-space linear RGB radiance; for order 2 band 3 is zero.
    pub sh: ShRgb<16>,
    /// The window applied (`None` when windowing was off).
    pub window: Option<NonNegative>,
}

/// The sun + hemisphere rig that was the `default` light before the sky (kept for comparison;
/// `default` is now [`crate::sky_spec::DEFAULT_SKY_SPEC`]): a sun (disc of 0.27°, irradiance `2.6 · (1, 0.92, 0.8)`) 40° above
/// the horizon, 30° to the left of the default camera's axis (the camera sits on `+Z`), and a
/// hemisphere of sky radiance `(0.25, 0.35, 0.55)` above (`+Y`) over ground `(0.08, 0.06,
/// 0.04)`.
///
/// # Errors
/// Never for these constants; the `Result` is the core constructors'.
pub fn default_rig() -> Result<[Light; 2], LightError> {
    let (elev, azim) = (40f32.to_radians(), (-30f32).to_radians());
    let sun_dir = Vec3::new(elev.cos() * azim.sin(), elev.sin(), elev.cos() * azim.cos());
    Ok([
        Light::sun(sun_dir, [1.0, 0.92, 0.8], 2.6)?,
        Light::hemisphere(Vec3::Y, [0.25, 0.35, 0.55], [0.08, 0.06, 0.04])?,
    ])
}

/// Parses a whole spec: terms separated by `+`.
///
/// ```
/// let spec = shlight_demo::light_spec::parse("ambient:0.1,0.1,0.1 + dir:0,1,0:2,2,2")?;
/// assert_eq!(spec.terms().len(), 2);
/// assert!(shlight_demo::light_spec::parse("dir:0,1").is_err());
/// # Ok::<(), shlight_demo::light_spec::SpecError>(())
/// ```
///
/// # Errors
/// [`SpecError`] for the first bad term: empty, unknown name, wrong number of values, a value
/// that is not a finite number, a zero direction, a negative colour, parameters on a term that
/// takes none.
pub fn parse(spec: &str) -> Result<LightSpec, SpecError> {
    if spec.trim().is_empty() {
        return Err(SpecError {
            term: String::new(),
            reason: "the spec is empty (try `default`, `ambient:1,1,1` or `dir:0,1,0`)".into(),
        });
    }
    let mut terms = Vec::new();
    for raw in spec.split('+') {
        let term = raw.trim();
        if term.is_empty() {
            return Err(SpecError {
                term: String::new(),
                reason: format!("empty term in `{spec}` (a `+` with nothing on one side)"),
            });
        }
        terms.extend(parse_term(term).map_err(|reason| SpecError {
            term: term.to_string(),
            reason,
        })?);
    }
    Ok(LightSpec {
        text: spec.to_string(),
        terms,
    })
}

/// Parses one term (no `+`) into the terms it stands for.
///
/// # Errors
/// The reason, as in [`SpecError::reason`].
pub fn parse_term(term: &str) -> Result<Vec<Term>, String> {
    let (name, rest) = match term.split_once(':') {
        Some((n, r)) => (n.trim(), Some(r)),
        None => (term, None),
    };
    let no_params = |rest: Option<&str>| match rest {
        None => Ok(()),
        Some(_) => Err(format!("`{name}` takes no parameters")),
    };
    match name {
        "dir" => {
            let rest = rest.ok_or("expected dir:x,y,z[:r,g,b]")?;
            let mut parts = rest.split(':');
            let dir = numbers::<3>(parts.next().unwrap_or(""), "the direction", "x,y,z")?;
            let color = match parts.next() {
                Some(c) => numbers::<3>(c, "the colour", "r,g,b")?,
                None => DEFAULT_DIR_COLOR,
            };
            if parts.next().is_some() {
                return Err("too many `:` parts (expected dir:x,y,z[:r,g,b])".into());
            }
            let light = Light::directional(Vec3::new(dir[0], dir[1], dir[2]), color, 1.0)
                .map_err(light_reason)?;
            Ok(vec![Term::Light(light)])
        }
        "ambient" => {
            let rest = rest.ok_or("expected ambient:r,g,b")?;
            let color = numbers::<3>(rest, "the colour", "r,g,b")?;
            Ok(vec![Term::Light(
                Light::ambient(color).map_err(light_reason)?,
            )])
        }
        "grace" => {
            no_params(rest)?;
            Ok(vec![Term::Coefficients {
                name: "grace",
                sh: GRACE_CATHEDRAL.pad(),
            }])
        }
        "default" => {
            no_params(rest)?;
            crate::sky_spec::term(crate::sky_spec::DEFAULT_SKY_SPEC.strip_prefix("sky:"))
        }
        "env" => Ok(vec![Term::Env(parse_env(term, rest)?)]),
        "sky" => crate::sky_spec::term(rest),
        "" => Err("missing light name before `:`".into()),
        other => Err(format!(
            "unknown light `{other}` (known: dir:x,y,z[:r,g,b], ambient:r,g,b, grace, \
             sky[:k=v,…], env:PATH[,rotate=DEG,intensity=K], default)"
        )),
    }
}

/// The parameters of `env:PATH[,rotate=DEG,intensity=K]` (`term` is the whole term, `rest`
/// what follows `env:`).
fn parse_env(term: &str, rest: Option<&str>) -> Result<EnvTerm, String> {
    const SHAPE: &str = "env:PATH[,rotate=DEG,intensity=K]";
    let rest = rest.ok_or_else(|| format!("expected {SHAPE}"))?;
    let (path, params) = match rest.split_once(',') {
        Some((p, kv)) => (p.trim(), Some(kv)),
        None => (rest.trim(), None),
    };
    if path.is_empty() {
        return Err(format!("the path is empty (expected {SHAPE})"));
    }
    let mut env = EnvTerm {
        text: term.to_string(),
        path: PathBuf::from(path),
        rotate_deg: 0.0,
        intensity: 1.0,
    };
    for (k, v) in params.map(key_values).transpose()?.unwrap_or_default() {
        let value = match v.parse::<f32>() {
            Ok(x) if x.is_finite() => x,
            _ => return Err(format!("`{v}` in `{k}={v}` is not a finite number")),
        };
        match k {
            "rotate" => env.rotate_deg = value,
            "intensity" if (0.0..=MAX_INTENSITY).contains(&value) => env.intensity = value,
            "intensity" if value < 0.0 => return Err(format!("intensity `{v}` is negative")),
            "intensity" => {
                return Err(format!(
                    "intensity `{v}` is too large (at most {MAX_INTENSITY:e})"
                ));
            }
            other => {
                return Err(format!(
                    "unknown key `{other}` (known: rotate=DEG, intensity=K)"
                ));
            }
        }
    }
    Ok(env)
}

/// One line for the user about what clamping did: `no bad texels`, `11 negative texels
/// clamped to 0`, or `798 texels clamped to 0 (790 negative, 8 NaN)` (kinds with a zero count
/// are left out; a texel is counted once, see [`TexelReport`]).
///
/// ```
/// use shlight_raster::TexelReport;
/// let r = TexelReport { texels: 100, negative: 11, ..TexelReport::default() };
/// assert_eq!(shlight_demo::light_spec::clamp_summary(&r), "11 negative texels clamped to 0");
/// ```
#[must_use]
pub fn clamp_summary(report: &TexelReport) -> String {
    let kinds = crate::setup::nonzero_counts(&[
        (report.negative, "negative"),
        (report.nan, "NaN"),
        (report.infinite, "infinite"),
    ]);
    let n = report.clamped();
    let plural = if n == 1 { "" } else { "s" };
    match kinds.as_slice() {
        [] => "no bad texels".to_string(),
        [one] => format!("{one} texel{plural} clamped to 0"),
        many => format!("{n} texel{plural} clamped to 0 ({})", many.join(", ")),
    }
}

/// The world radiance of an `env:` term at order 3 (rotated, then scaled), what clamping did,
/// and the map's size `(width, height)`. Prints nothing.
///
/// # Errors
/// [`RadianceError::Env`] when the file cannot be loaded.
pub fn env_radiance(term: &EnvTerm) -> Result<(ShRgb<16>, TexelReport, (u32, u32)), RadianceError> {
    let map = load_latlong(&term.path).map_err(|source| RadianceError::Env {
        term: term.text.clone(),
        source,
    })?;
    let p = map.project::<16>();
    let mut sh = p.sh;
    if term.rotate_deg != 0.0 {
        // A finite angle always gives a proper rotation; the identity is the (unreachable)
        // fallback rather than a panic.
        let r = Rotation3::from_mat3(&Mat3::rotation_y(term.rotate_deg.to_radians()))
            .unwrap_or_default();
        sh = r.apply_rgb(&sh);
    }
    if term.intensity != 1.0 {
        sh = sh.scale(term.intensity);
    }
    Ok((sh, p.report, (map.width(), map.height())))
}

fn light_reason(e: LightError) -> String {
    match e {
        LightError::ZeroDirection => "the direction is zero".into(),
        LightError::InvalidColor => {
            "a colour component is negative or too large (each must be in [0, 1e30])".into()
        }
        other => other.to_string(),
    }
}

/// Parses exactly `K` comma-separated finite numbers; `what` and `shape` name them in the error.
///
/// # Errors
/// "`what` needs K numbers `shape`, got n", or "`x` in `what` is not a finite number".
pub fn numbers<const K: usize>(s: &str, what: &str, shape: &str) -> Result<[f32; K], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != K || parts.iter().any(|p| p.is_empty()) {
        let got = parts.iter().filter(|p| !p.is_empty()).count();
        return Err(format!(
            "{what} needs {K} numbers {shape}, got {got} in `{s}`"
        ));
    }
    let mut out = [0.0f32; K];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = match p.parse::<f32>() {
            Ok(v) if v.is_finite() => v,
            _ => return Err(format!("`{p}` in {what} is not a finite number")),
        };
    }
    Ok(out)
}

/// Splits a parameter list `k=v,k=v` (for terms such as `sky:elev=30,azim=120`) into pairs,
/// in order. Keys and values are trimmed; keys must be non-empty and unique.
///
/// ```
/// let kv = shlight_demo::light_spec::key_values("elev=30, azim=120")?;
/// assert_eq!(kv, vec![("elev", "30"), ("azim", "120")]);
/// # Ok::<(), String>(())
/// ```
///
/// # Errors
/// A part without `=`, an empty key, or a key given twice.
pub fn key_values(s: &str) -> Result<Vec<(&str, &str)>, String> {
    let mut out: Vec<(&str, &str)> = Vec::new();
    for part in s.split(',') {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| format!("`{}` is not key=value", part.trim()))?;
        let (k, v) = (k.trim(), v.trim());
        if k.is_empty() {
            return Err(format!("`{}` has no key before `=`", part.trim()));
        }
        if out.iter().any(|(seen, _)| *seen == k) {
            return Err(format!("`{k}` is given twice"));
        }
        out.push((k, v));
    }
    Ok(out)
}

impl LightSpec {
    /// The spec as written.
    #[must_use]
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The terms, in order.
    #[must_use]
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// The unwindowed sum of every term at order 3. Each `env:` term reads and projects its
    /// file here and prints one line on stderr (see [Environment maps](self#environment-maps)).
    ///
    /// # Errors
    /// [`RadianceError::Env`] for an `env:` file that cannot be loaded; never otherwise.
    pub fn sum(&self) -> Result<ShRgb<16>, RadianceError> {
        let mut s = ShRgb::<16>::ZERO;
        for t in &self.terms {
            s += match t {
                Term::Light(l) => l.sh::<16>(),
                Term::Coefficients { sh, .. } => *sh,
                Term::Env(e) => {
                    let (sh, report, (w, h)) = env_radiance(e)?;
                    warn!(
                        "env {}: {w}×{h}, {}",
                        e.path.display(),
                        clamp_summary(&report)
                    );
                    sh
                }
            };
        }
        Ok(s)
    }

    /// World-space radiance at `order` (band 3 zeroed for order 2), windowed by the weakest
    /// window of `window` that makes every channel non-negative at that order (`None`: no
    /// window). Exact for the band-limited lights (closed-form projections); the window search
    /// is the core's ([`non_negative_rgb`], a few milliseconds).
    ///
    /// ```
    /// use shlight_demo::{light_spec, setup::Order};
    /// let r = light_spec::parse("ambient:1,1,1")?.radiance(Order::Three, None)
    ///     .map_err(|e| e.to_string())?;
    /// assert!((r.sh.r.coeffs[0] - (4.0 * std::f32::consts::PI).sqrt()).abs() < 1e-5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`RadianceError::Env`] for an `env:` file that cannot be loaded (see [`Self::sum`]);
    /// [`RadianceError::Window`] only when windowing and the sum is not finite (impossible
    /// for parsed terms, whose values are bounded, and for maps, whose bad texels are
    /// clamped — short of a map whose finite texels overflow `f32` when summed) or has a
    /// negative mean (impossible: colours and clamped texels are non-negative and the
    /// probe's mean is positive).
    pub fn radiance(
        &self,
        order: Order,
        window: Option<WindowKind>,
    ) -> Result<Radiance, RadianceError> {
        let mut sh = self.sum()?;
        if order == Order::Two {
            sh = sh.truncate().pad();
        }
        let window = match window {
            None => None,
            Some(kind) => Some(match order {
                Order::Two => non_negative_rgb(&sh.truncate(), kind)?,
                Order::Three => non_negative_rgb(&sh, kind)?,
            }),
        };
        if let Some(nn) = window {
            sh = nn.window.apply_rgb(&sh);
        }
        Ok(Radiance { sh, window })
    }
}

/// Copies the first `N` coefficients of order-3 radiance (`N = 9`: order 2, `16`: order 3);
/// missing ones (never, for `N ≤ 16`) are zero.
#[must_use]
pub fn to_order<const N: usize>(sh: &ShRgb<16>) -> ShRgb<N> {
    let take = |c: &Sh<16>| {
        Sh::<N>::new(std::array::from_fn(|i| {
            c.coeffs.get(i).copied().unwrap_or(0.0)
        }))
    };
    ShRgb::new(take(&sh.r), take(&sh.g), take(&sh.b))
}

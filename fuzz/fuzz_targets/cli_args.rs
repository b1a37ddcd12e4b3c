//! Any command line (the input split at NUL bytes) and any light spec: a command or a
//! one-line error, never a panic. Parsing only: nothing is run. Inputs naming an `env:` map
//! are skipped (parsing one reads the file; the loaders have their own target and tests).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(s) = std::str::from_utf8(data) else {
        return;
    };
    if s.contains("env:") {
        return;
    }
    let args: Vec<String> = s.split('\0').map(str::to_owned).collect();
    let _ = shlight_demo::args::parse(&args);
    let _ = shlight_demo::light_spec::parse(s);
    let _ = shlight_demo::sky_spec::parse(Some(s));
});

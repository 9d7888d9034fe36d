//! File names derived from problem files: every one is a plain file name inside the
//! output folder, whatever the scenario, constraint and variant names.
#![no_main]

use libfuzzer_sys::fuzz_target;
use orchestrator::design::report::{ReportFiles, is_plain_file_name};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(p) = orchestrator::design::Problem::from_text(std::path::Path::new("fuzz.toml"), text)
    {
        for name in ReportFiles::of(&p).all() {
            assert!(is_plain_file_name(name), "{name:?}");
        }
    }
});

//! Design problem files: validation must return a problem or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = orchestrator::design::Problem::from_text(std::path::Path::new("fuzz.toml"), text);
    }
});

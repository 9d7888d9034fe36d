//! The fuzz targets' inputs replayed on stable Rust, in seconds: every file of
//! `fuzz/corpus/<target>/` (the seeds and what the fuzzers kept) and of
//! `fuzz/regressions/<target>/` (inputs that once crashed a parser) must give a value or
//! an error, never a panic. The fuzzers themselves run with `fuzz/README.md`.

use fmusyn_tests::workspace;
use orchestrator::design::Problem;
use orchestrator::design::report::{ReportFiles, is_plain_file_name};
use orchestrator::fmu::{Fmu, ModelDescription};
use std::path::Path;

/// Runs `parse` on every input of `target`; returns how many there were.
fn replay(target: &str, parse: impl Fn(&Path, &[u8])) -> usize {
    let mut count = 0;
    for dir in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(workspace().join("fuzz").join(dir).join(target)) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(&path, &bytes)));
            assert!(outcome.is_ok(), "{target}: {} panics", path.display());
            count += 1;
        }
    }
    count
}

#[test]
fn every_kept_fuzz_input_parses_or_fails_cleanly() {
    let descriptions = replay("model_description", |_, bytes| {
        if let Ok(xml) = std::str::from_utf8(bytes) {
            let _ = ModelDescription::parse(xml);
        }
    });
    let archives = replay("fmu_archive", |path, _| {
        let _ = Fmu::open(path);
    });
    let files_of = |_: &Path, bytes: &[u8]| {
        if let Ok(text) = std::str::from_utf8(bytes)
            && let Ok(p) = Problem::from_text(Path::new("fuzz.toml"), text)
        {
            // The file_names target: every derived file name stays in the output folder.
            for name in ReportFiles::of(&p).all() {
                assert!(is_plain_file_name(name), "{name:?}");
            }
        }
    };
    let problems = replay("problem_file", files_of) + replay("file_names", files_of);
    eprintln!("replayed {descriptions} model descriptions, {archives} archives, {problems} problem files");
    assert!(
        descriptions >= 2 && archives >= 3 && problems >= 3,
        "the seed corpus is missing"
    );
}

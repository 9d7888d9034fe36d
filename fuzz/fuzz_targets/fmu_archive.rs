//! FMU archive bytes: opening must unpack and load an FMU or return an error (zip
//! handling, entry path checks, the model description, the library).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("fuzz.fmu");
    std::fs::write(&path, data).expect("write the archive");
    let _ = orchestrator::fmu::Fmu::open(&path);
});

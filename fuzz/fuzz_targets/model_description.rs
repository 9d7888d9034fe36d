//! `modelDescription.xml` text: parsing must return a model description or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(xml) = std::str::from_utf8(data) {
        let _ = orchestrator::fmu::ModelDescription::parse(xml);
    }
});

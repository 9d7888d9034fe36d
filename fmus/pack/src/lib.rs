//! Packaging of FMU archives: `modelDescription.xml` at the root and the shared library at
//! `binaries/linux64/<modelIdentifier>.so`, with fixed timestamps so that the same
//! inputs give the same archive bytes.

use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// Writes the FMU archive `fmu` from a model description and a built shared library.
pub fn write_fmu(
    fmu: &Path,
    model_description: &str,
    library: &Path,
    model_identifier: &str,
) -> std::io::Result<()> {
    let so = std::fs::read(library)
        .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", library.display())))?;
    if let Some(dir) = fmu.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = fmu.with_extension("fmu.partial");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&tmp)?);
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options)?;
    zip.write_all(model_description.as_bytes())?;
    zip.add_directory("binaries/", options)?;
    zip.add_directory("binaries/linux64/", options)?;
    zip.start_file(
        format!("binaries/linux64/{model_identifier}.so"),
        options.unix_permissions(0o755),
    )?;
    zip.write_all(&so)?;
    zip.finish()?;
    std::fs::rename(&tmp, fmu)
}

/// One plant of the workspace: its cargo package and its model description.
pub struct Plant {
    /// Cargo package of the cdylib crate.
    pub package: &'static str,
    /// `modelIdentifier` (and FMU file name).
    pub identifier: &'static str,
    /// Generates the model description.
    pub description: fn() -> String,
}

/// Every plant FMU of the workspace.
pub const PLANTS: &[Plant] = &[Plant {
    package: "launcher-fmu",
    identifier: "Launcher",
    description: fmusyn_export::api::description::<launcher_fmu::Launcher>,
}];

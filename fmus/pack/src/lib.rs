//! Packaging of FMU archives: `modelDescription.xml` at the root and the shared library at
//! `binaries/<platform>/<modelIdentifier>.so` (`linux64` for FMI 2.0, `x86_64-linux` for
//! FMI 3.0), with fixed timestamps so that the same inputs give the same archive bytes.

use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// The platform directory of FMI 2.0 Linux binaries.
pub const LINUX64: &str = "linux64";
/// The platform directory of FMI 3.0 Linux binaries.
pub const X86_64_LINUX: &str = "x86_64-linux";

/// Writes the FMU archive `fmu` from a model description and a built shared library for
/// `platform` ([`LINUX64`] or [`X86_64_LINUX`]).
pub fn write_fmu(
    fmu: &Path,
    model_description: &str,
    library: &Path,
    model_identifier: &str,
    platform: &str,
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
    zip.add_directory(format!("binaries/{platform}/"), options)?;
    zip.start_file(
        format!("binaries/{platform}/{model_identifier}.so"),
        options.unix_permissions(0o755),
    )?;
    zip.write_all(&so)?;
    zip.finish()?;
    std::fs::rename(&tmp, fmu)
}

/// One plant of the workspace.
pub struct Plant {
    /// Cargo package of the cdylib crate.
    pub package: &'static str,
    /// `modelIdentifier` (and FMU file name).
    pub identifier: &'static str,
}

/// Every plant FMU of the workspace.
pub const PLANTS: &[Plant] = &[
    Plant {
        package: "launcher-fmu",
        identifier: "Launcher",
    },
    Plant {
        package: "truss-fmu",
        identifier: "Truss",
    },
    Plant {
        package: "f16-fmu",
        identifier: "F16",
    },
    Plant {
        package: "spacecraft-fmu",
        identifier: "Spacecraft",
    },
];

/// An FMI version the plants are packaged for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

impl Version {
    /// Both, in the order the packager writes them.
    pub const ALL: [Version; 2] = [Version::Fmi2, Version::Fmi3];

    /// The folder under the target directory: `fmu` (FMI 2.0) or `fmu3`.
    pub fn folder(self) -> &'static str {
        match self {
            Version::Fmi2 => "fmu",
            Version::Fmi3 => "fmu3",
        }
    }

    /// The platform directory of the binaries.
    pub fn platform(self) -> &'static str {
        match self {
            Version::Fmi2 => LINUX64,
            Version::Fmi3 => X86_64_LINUX,
        }
    }

    fn symbol(self) -> &'static [u8] {
        match self {
            Version::Fmi2 => b"fmusynModelDescription",
            Version::Fmi3 => b"fmusynModelDescription3",
        }
    }
}

/// The model description of `version` a built plant library generates (its
/// `fmusynModelDescription` or `fmusynModelDescription3` symbol, exported by `export_fmu!`
/// beside the fmi2 and fmi3 functions). The packager reads it from the library instead of
/// linking the plant crates, whose FMI symbols would collide.
pub fn model_description(library: &Path, version: Version) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", library.display());
    // SAFETY: the library is one of this workspace's plant libraries, built just before;
    // loading it runs no initializer, and the symbol has the signature export_fmu! gives it.
    unsafe {
        let lib = libloading::Library::new(library).map_err(|e| err(&e))?;
        let f: libloading::Symbol<unsafe extern "C" fn() -> *const std::ffi::c_char> =
            lib.get(version.symbol()).map_err(|e| err(&e))?;
        let xml = std::ffi::CStr::from_ptr(f())
            .to_str()
            .map_err(|e| err(&e))?
            .to_owned();
        Ok(xml)
    }
}

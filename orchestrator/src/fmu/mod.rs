//! Loading FMI 2.0 and FMI 3.0 FMUs at run time: unpack, parse the model description,
//! load the library, instantiate. This module is the only place that calls foreign code.

#[macro_use]
mod fn_table;
mod archive;
mod binding;
mod binding3;
pub mod description;
mod error;
pub mod foreign;
mod instance;
mod log;

pub use archive::remove_all as remove_unpacked;
pub use binding::Kind;
pub use description::{Fmi3Type, Fmi3Value, ModelDescription, ScalarVariable, VarType};
pub use error::{FmuError, Status};
pub use instance::{EventUpdate, Instance, MAX_EVENT_ITERATIONS};

use binding::Binding;
use binding3::Binding3;
use instance::fmi3::Slots;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// The platform directory of the FMI 2.0 binaries this build loads.
pub const PLATFORM: &str = "linux64";

/// The platform directory of the FMI 3.0 binaries this build loads.
pub const PLATFORM3: &str = "x86_64-linux";

/// A loaded library of either version.
#[derive(Clone)]
enum Loaded {
    V2(Arc<Binding>),
    V3(Arc<Binding3>),
}

/// Where the unpacked files are.
enum Unpacked {
    /// A private temporary directory, removed with the `Fmu`.
    Owned(archive::Unpacked),
    /// Another `Fmu`'s directory (an isolated worker's view of its parent's FMU).
    Shared(PathBuf),
}

impl Unpacked {
    fn path(&self) -> &Path {
        match self {
            Unpacked::Owned(dir) => dir.path(),
            Unpacked::Shared(dir) => dir,
        }
    }
}

/// An unpacked FMU. Its instances keep the loaded library alive through an `Arc`; the
/// unpacked files (and the resources directory) live as long as the `Fmu`.
pub struct Fmu {
    path: PathBuf,
    label: Arc<str>,
    dir: Unpacked,
    description: ModelDescription,
    /// FMI 3.0: where each value reference's value is; `None` for FMI 2.0.
    slots: Option<Arc<Slots>>,
    cs: OnceLock<Loaded>,
    me: OnceLock<Loaded>,
    load_lock: Mutex<()>,
    live: Arc<AtomicUsize>,
}

/// Accepts a modelIdentifier only as a plain file name: the library it names is
/// `binaries/<platform>/<modelIdentifier>.so` inside the archive, and nothing else.
fn check_model_identifier(id: &str) -> Result<(), String> {
    let plain = !id.is_empty()
        && id != "."
        && id != ".."
        && !id.contains(['/', '\\', '\0'])
        && id.chars().all(|c| !c.is_control());
    if plain {
        Ok(())
    } else {
        Err(format!("modelIdentifier {id:?} is not a plain file name"))
    }
}

impl Fmu {
    /// Unpacks and checks the FMU at `path`.
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, FmuError> {
        let path = path.as_ref().to_path_buf();
        let archive_err = |reason: String| FmuError::Archive {
            path: path.clone(),
            reason,
        };
        let dir = archive::unpack(&path).map_err(archive_err)?;
        Self::from_dir(path, Unpacked::Owned(dir))
    }

    /// The FMU at `path` as already unpacked into `dir` by [`Fmu::open`] (see
    /// [`Fmu::unpacked`]); `dir` must outlive the result.
    pub fn open_unpacked(path: impl AsRef<Path>, dir: &Path) -> Result<Fmu, FmuError> {
        Self::from_dir(path.as_ref().to_path_buf(), Unpacked::Shared(dir.to_path_buf()))
    }

    fn from_dir(path: PathBuf, dir: Unpacked) -> Result<Fmu, FmuError> {
        let archive_err = |reason: String| FmuError::Archive {
            path: path.clone(),
            reason,
        };
        let desc_err = |reason: String| FmuError::Description {
            path: path.clone(),
            reason,
        };
        let xml_path = dir.path().join("modelDescription.xml");
        if !xml_path.is_file() {
            return Err(archive_err(
                "the archive has no modelDescription.xml at its root".into(),
            ));
        }
        // The unpacker capped its size; it is read twice as it comes, never whole.
        let open = || {
            crate::files::open_regular(&xml_path)
                .map(|f| std::io::BufReader::with_capacity(1 << 16, f))
                .map_err(&archive_err)
        };
        if !description::is_utf8(open()?).map_err(|e| desc_err(e.to_string()))? {
            return Err(desc_err("not UTF-8 text".into()));
        }
        let description = ModelDescription::parse_reader(open()?).map_err(desc_err)?;
        let version = description.fmi_version.trim();
        let fmi3 = version == "3.0" || version.starts_with("3.0.");
        if version != "2.0" && !fmi3 {
            return Err(desc_err(format!(
                "fmiVersion is \"{}\"; fmusyn runs FMI 2.0 and 3.0",
                description.fmi_version
            )));
        }
        if description.co_simulation.is_none() && description.model_exchange.is_none() {
            return Err(desc_err(if description.scheduled_execution {
                "only ScheduledExecution is declared: fmusyn runs Co-Simulation and Model Exchange, not Scheduled Execution".into()
            } else {
                "neither CoSimulation nor ModelExchange is declared".to_owned()
            }));
        }
        for iface in [&description.co_simulation, &description.model_exchange]
            .into_iter()
            .flatten()
        {
            check_model_identifier(&iface.model_identifier).map_err(desc_err)?;
        }
        if description.guid.trim().is_empty() {
            let attribute = if fmi3 { "instantiationToken" } else { "guid" };
            return Err(desc_err(format!("the {attribute} attribute is missing or empty")));
        }
        let slots = fmi3.then(|| Arc::new(Slots::new(&description.variables)));
        let label: Arc<str> = path.display().to_string().into();
        Ok(Fmu {
            path,
            label,
            dir,
            description,
            slots,
            cs: OnceLock::new(),
            me: OnceLock::new(),
            load_lock: Mutex::new(()),
            live: Arc::new(AtomicUsize::new(0)),
        })
    }

    /// The FMU file this was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The directory the archive is unpacked in.
    pub fn unpacked(&self) -> &Path {
        self.dir.path()
    }

    /// The parsed model description.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    fn binding(&self, kind: Kind) -> Result<Loaded, FmuError> {
        let (cell, iface) = match kind {
            Kind::CoSimulation => (&self.cs, &self.description.co_simulation),
            Kind::ModelExchange => (&self.me, &self.description.model_exchange),
        };
        if let Some(b) = cell.get() {
            return Ok(b.clone());
        }
        let lib_err = |reason: String| FmuError::Library {
            path: self.path.clone(),
            reason,
        };
        let iface = iface
            .as_ref()
            .ok_or_else(|| lib_err(format!("the FMU does not support {kind:?}")))?;
        let _guard = self.load_lock.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(b) = cell.get() {
            return Ok(b.clone());
        }
        let platform = if self.slots.is_some() { PLATFORM3 } else { PLATFORM };
        let rel = format!("binaries/{platform}/{}.so", iface.model_identifier);
        let lib = self.dir.path().join(&rel);
        if !lib.is_file() {
            let found: Vec<String> = std::fs::read_dir(self.dir.path().join("binaries"))
                .map(|d| {
                    d.filter_map(|e| e.ok())
                        .map(|e| e.file_name().to_string_lossy().into_owned())
                        .collect()
                })
                .unwrap_or_default();
            return Err(lib_err(format!(
                "no {rel} in the archive (binaries for: {})",
                if found.is_empty() {
                    "none".to_owned()
                } else {
                    found.join(", ")
                }
            )));
        }
        // Only a library inside the unpack directory is loaded, whatever links lie between.
        let inside = std::fs::canonicalize(&lib)
            .ok()
            .zip(std::fs::canonicalize(self.dir.path()).ok())
            .is_some_and(|(lib, dir)| lib.starts_with(dir));
        if !inside {
            return Err(lib_err(format!("{rel} resolves outside the unpacked archive")));
        }
        let (loaded, version, function) = if self.slots.is_some() {
            let binding = Binding3::load(&lib, kind).map_err(|e| lib_err(format!("{rel}: {e}")))?;
            // SAFETY: fmi3GetVersion takes no arguments and returns a static string.
            let version = unsafe { std::ffi::CStr::from_ptr((binding.common.get_version)()) }.to_owned();
            (Loaded::V3(Arc::new(binding)), version, "fmi3GetVersion")
        } else {
            let binding = Binding::load(&lib, kind).map_err(|e| lib_err(format!("{rel}: {e}")))?;
            // SAFETY: fmi2GetVersion takes no arguments and returns a static string.
            let version = unsafe { std::ffi::CStr::from_ptr((binding.common.get_version)()) }.to_owned();
            (Loaded::V2(Arc::new(binding)), version, "fmi2GetVersion")
        };
        let matches = match loaded {
            Loaded::V2(_) => version.to_bytes() == b"2.0",
            Loaded::V3(_) => version.to_bytes().starts_with(b"3."),
        };
        if !matches {
            let expected = if matches!(loaded, Loaded::V2(_)) {
                "\"2.0\""
            } else {
                "\"3.x\""
            };
            return Err(lib_err(format!(
                "{rel}: {function} returns {version:?}, not {expected}"
            )));
        }
        let _ = cell.set(loaded.clone());
        Ok(loaded)
    }

    /// Creates an instance for `kind`. Respects `canBeInstantiatedOnlyOncePerProcess`.
    pub fn instantiate(&self, kind: Kind, name: &str) -> Result<Instance, FmuError> {
        let binding = self.binding(kind)?;
        let iface = match kind {
            Kind::CoSimulation => self.description.co_simulation.as_ref(),
            Kind::ModelExchange => self.description.model_exchange.as_ref(),
        }
        .expect("binding loaded for a declared interface");
        if iface.flag("canBeInstantiatedOnlyOncePerProcess") && self.live.load(Ordering::SeqCst) > 0 {
            return Err(FmuError::Variable {
                fmu: self.label.to_string(),
                reason: "canBeInstantiatedOnlyOncePerProcess is set and an instance exists already".into(),
            });
        }
        let resources = self.dir.path().join("resources");
        match (binding, &self.slots) {
            (Loaded::V2(binding), _) => Instance::new(
                self.label.clone(),
                binding,
                kind,
                name,
                &self.description.guid,
                &format!("file://{}", resources.display()),
                self.live.clone(),
            ),
            (Loaded::V3(binding), Some(slots)) => Instance::new3(
                self.label.clone(),
                binding,
                slots.clone(),
                kind,
                name,
                &self.description.guid,
                &resources.display().to_string(),
                self.live.clone(),
            ),
            (Loaded::V3(_), None) => unreachable!("an FMI 3.0 library is loaded only with its slots"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::check_model_identifier;

    #[test]
    fn model_identifiers_are_plain_file_names() {
        assert!(check_model_identifier("lag").is_ok());
        assert!(check_model_identifier("Model.v2").is_ok());
        for bad in [
            "",
            ".",
            "..",
            "../../../x/marker",
            "a/b",
            "a\\b",
            "/abs",
            "a\0b",
            "a\nb",
        ] {
            let e = check_model_identifier(bad).unwrap_err();
            assert!(e.contains("not a plain file name"), "{bad:?}: {e}");
        }
    }
}

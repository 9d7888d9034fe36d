//! `cargo run -p fmu-pack`: builds every plant library in release mode and writes
//! `target/fmu/<ModelName>.fmu` (FMI 2.0) and `target/fmu3/<ModelName>.fmu` (FMI 3.0), the
//! same library in both.

use fmu_pack::{PLANTS, Version, model_description, write_fmu};
use std::path::PathBuf;
use std::process::{Command, ExitCode};

fn main() -> ExitCode {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let workspace = manifest
        .ancestors()
        .nth(2)
        .expect("fmus/pack is two levels below the workspace")
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace.join("target"));
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut build = Command::new(cargo);
    build
        .current_dir(&workspace)
        .args(["build", "--release", "--lib", "--quiet"]);
    for plant in PLANTS {
        build.args(["-p", plant.package]);
    }
    match build.status() {
        Ok(s) if s.success() => {}
        Ok(s) => {
            eprintln!("fmu-pack: cargo build of the plant libraries failed ({s})");
            return ExitCode::FAILURE;
        }
        Err(e) => {
            eprintln!("fmu-pack: cannot run cargo: {e}");
            return ExitCode::FAILURE;
        }
    }
    for version in Version::ALL {
        for plant in PLANTS {
            let library = target
                .join("release")
                .join(format!("lib{}.so", plant.package.replace('-', "_")));
            let fmu = target
                .join(version.folder())
                .join(format!("{}.fmu", plant.identifier));
            let xml = match model_description(&library, version) {
                Ok(xml) => xml,
                Err(e) => {
                    eprintln!("fmu-pack: {e}");
                    return ExitCode::FAILURE;
                }
            };
            if let Err(e) = write_fmu(&fmu, &xml, &library, plant.identifier, version.platform()) {
                eprintln!("fmu-pack: cannot write {}: {e}", fmu.display());
                return ExitCode::FAILURE;
            }
            println!("{}", fmu.strip_prefix(&workspace).unwrap_or(&fmu).display());
        }
    }
    ExitCode::SUCCESS
}

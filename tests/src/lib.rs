//! Helpers for the end-to-end tests: building the FMUs and the `fmusyn` binary once per
//! test process, compiling the C test FMU, and finding FMPy.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use tempfile::TempDir;

/// The workspace root.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ is in the workspace")
        .to_path_buf()
}

/// Where the tests build the FMUs and `fmusyn`: a target directory of their own, so
/// that the nested cargo runs never rewrite artifacts of the `cargo test` that runs them.
fn target() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target"))
        .join("e2e")
}

/// The arguments of `cargo` that build the release `fmusyn` binary.
const BUILD_FMUSYN: [&str; 7] = [
    "build",
    "--release",
    "--quiet",
    "-p",
    "orchestrator",
    "--bin",
    "fmusyn",
];

/// Runs `cargo args` in the workspace with its artifacts in `target_dir`; panics if it
/// fails.
fn cargo(target_dir: &Path, args: &[&str]) {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(&cargo)
        .current_dir(workspace())
        .env("CARGO_TARGET_DIR", target_dir)
        .args(args)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("cargo runs");
    assert!(status.success(), "cargo {} failed", args.join(" "));
}

/// Builds (if stale) the release `fmusyn` binary and every plant FMU, once per process.
pub fn ensure_built() {
    static BUILT: OnceLock<()> = OnceLock::new();
    BUILT.get_or_init(|| {
        cargo(&target(), &BUILD_FMUSYN);
        cargo(&target(), &["run", "--release", "--quiet", "-p", "fmu-pack"]);
    });
}

/// Path of a built plant FMU, e.g. `fmu("Launcher")`.
pub fn fmu(name: &str) -> PathBuf {
    ensure_built();
    target().join("fmu").join(format!("{name}.fmu"))
}

/// Path of the FMI 3.0 form of a built plant FMU, e.g. `fmu3("Launcher")`.
pub fn fmu3(name: &str) -> PathBuf {
    ensure_built();
    target().join("fmu3").join(format!("{name}.fmu"))
}

/// The JSON file at `path` (a result, a checkpoint), parsed.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Writes a zip archive of `entries` (name, bytes) in order, as a hand-made FMU.
pub fn zip_with(path: &Path, entries: &[(&str, &[u8])]) {
    use std::io::Write;
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).expect("create the archive"));
    for (name, data) in entries {
        z.start_file(*name, zip::write::SimpleFileOptions::default())
            .expect("an entry");
        z.write_all(data).expect("write the entry");
    }
    z.finish().expect("finish the archive");
}

/// Path of the built `fmusyn` binary.
pub fn fmusyn_binary() -> PathBuf {
    ensure_built();
    target().join("release").join("fmusyn")
}

/// Path of `fmusyn` built with the `mpi` feature (in a target directory of its own, so
/// that the default build never needs MPI), built once per process.
pub fn fmusyn_mpi_binary() -> PathBuf {
    static BUILT: OnceLock<()> = OnceLock::new();
    let dir = target().with_file_name("e2e-mpi");
    BUILT.get_or_init(|| cargo(&dir, &[&BUILD_FMUSYN[..], &["--features", "mpi"]].concat()));
    dir.join("release").join("fmusyn")
}

/// Runs the MPI build of `fmusyn` on `ranks` ranks under `mpirun` (oversubscribed, so
/// any count runs on any machine), in `dir`.
pub fn mpirun(ranks: usize, dir: &Path, args: &[&str]) -> Output {
    let binary = fmusyn_mpi_binary();
    Command::new("mpirun")
        .current_dir(dir)
        .args(["--oversubscribe", "-n", &ranks.to_string()])
        .arg(binary)
        .args(args)
        // Open MPI refuses to start as root (as in a container) without these.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .output()
        .expect("mpirun runs (install openmpi-bin)")
}

/// Runs the `fmusyn` binary in `dir`.
pub fn fmusyn(dir: &Path, args: &[&str]) -> Output {
    Command::new(fmusyn_binary())
        .current_dir(dir)
        .args(args)
        .output()
        .expect("fmusyn runs")
}

/// Runs the `fmusyn` binary in `dir`, asserts success and returns its stdout.
pub fn fmusyn_ok(dir: &Path, args: &[&str]) -> String {
    let o = fmusyn(dir, args);
    assert!(
        o.status.success(),
        "fmusyn {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The Python interpreter with FMPy: `$FMUSYN_PYTHON`, else the workspace's `.venv`.
pub fn python() -> PathBuf {
    let p = std::env::var_os("FMUSYN_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join(".venv").join("bin").join("python"));
    assert!(
        p.exists(),
        "{} not found: create it with `python3 -m venv .venv && .venv/bin/pip install fmpy` (scripts/test.sh does)",
        p.display()
    );
    p
}

/// Simulates `fmu` with FMPy (`tests/python/fmpy_simulate.py`) to `stop` on a grid of
/// `h` and writes the result to `out`; `extra` goes to the script (options, name=value).
pub fn fmpy_simulate(fmu: &Path, stop: f64, h: f64, out: &Path, extra: &[&str]) {
    let script = workspace().join("tests/python/fmpy_simulate.py");
    let o = Command::new(python())
        .arg(script)
        .arg(fmu)
        .args([stop.to_string(), h.to_string()])
        .arg(out)
        .args(extra)
        .output()
        .expect("python runs");
    assert!(
        o.status.success(),
        "FMPy failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A CSV file as written by `fmusyn simulate` or `fmpy_simulate.py`: the column names
/// and the rows as text cells (quotes removed), `time` first.
pub fn read_cells(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("the CSV file");
    let unquote = |c: &str| c.trim().trim_matches('"').replace("\"\"", "\"");
    let mut lines = text.lines();
    let names = lines.next().expect("a header").split(',').map(unquote).collect();
    let rows = lines.map(|l| l.split(',').map(unquote).collect()).collect();
    (names, rows)
}

/// Compiles the C test FMU `tests/c/lag.c` with preprocessor `defines` and packages it
/// with `tests/c/lag.xml`. The FMU lives in the returned directory.
pub fn lag_fmu(defines: &[&str]) -> (TempDir, PathBuf) {
    c_fmu("lag", "Lag.fmu", defines)
}

/// The numeric column `name` of a CSV file read by [`read_cells`].
pub fn column(names: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let j = names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no column {name} in {names:?}"));
    rows.iter().map(|r| r[j].parse().expect("a number")).collect()
}

/// The value of `name` at each time of `grid`, from the last row at that time (after
/// any event there, as fmusyn records it; FMPy records an event's rows before and after).
pub fn on_grid(path: &Path, name: &str, grid: &[f64]) -> Vec<f64> {
    let (names, rows) = read_cells(path);
    let time = column(&names, &rows, "time");
    let values = column(&names, &rows, name);
    grid.iter()
        .map(|&t| {
            let i = time
                .iter()
                .rposition(|&s| (s - t).abs() < 1e-9)
                .unwrap_or_else(|| panic!("no row at t = {t} in {}", path.display()));
            values[i]
        })
        .collect()
}

/// Checks the bouncing ball's run `out` (`tests/c/bouncing.c`): its `t_bounce` steps at
/// the analytic bounce times. Returns the number of bounces.
pub fn assert_analytic_bounces(out: &Path) -> usize {
    let (names, rows) = read_cells(out);
    let mut seen: Vec<f64> = column(&names, &rows, "t_bounce");
    seen.dedup();
    seen.retain(|&t| t > 0.0);
    // h(0) = 1, g = 9.81, e = 0.7: the first bounce at t1 = sqrt(2 h0 / g), then flights
    // of 2 e^k v1 / g with v1 = g t1, until the speed after a bounce is below 0.1 m/s.
    let (g, e) = (9.81f64, 0.7f64);
    let t1 = (2.0 / g).sqrt();
    let v1 = g * t1;
    let mut analytic = vec![t1];
    let mut k = 1;
    while e.powi(k) * v1 >= 0.1 {
        let last = *analytic.last().unwrap();
        analytic.push(last + 2.0 * e.powi(k) * v1 / g);
        k += 1;
    }
    assert_eq!(
        seen.len(),
        analytic.len(),
        "bounces {seen:?}, analytic {analytic:?}"
    );
    for (s, a) in seen.iter().zip(&analytic) {
        assert!((s - a).abs() < 1e-8, "bounce at {s}, analytic {a}");
    }
    analytic.len()
}

/// Checks the ball's height in `out` against FMPy's Model Exchange run of `fmu` (CVode at
/// the same tolerance) on the same grid, within 1e-7 m.
pub fn assert_ball_height_as_fmpy(fmu: &Path, out: &Path) {
    let theirs = out.with_file_name("fmpy.csv");
    fmpy_simulate(
        fmu,
        3.0,
        0.01,
        &theirs,
        &["--fmi-type", "ModelExchange", "--relative-tolerance", "1e-10"],
    );
    let grid: Vec<f64> = (0..=300).map(|k| k as f64 * 0.01).collect();
    let worst = on_grid(out, "h", &grid)
        .iter()
        .zip(on_grid(&theirs, "h", &grid))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-7, "h differs from FMPy's by up to {worst:e} m");
}

/// Compiles the C test FMU `tests/c/<model>.c` with preprocessor `defines` and packages
/// it with `tests/c/<model>.xml` as `file_name` (model identifier `<model>`). The FMU
/// lives in the returned directory.
pub fn c_fmu(model: &str, file_name: &str, defines: &[&str]) -> (TempDir, PathBuf) {
    build_c_fmu(
        model,
        file_name,
        defines,
        &format!("{model}.xml"),
        fmu_pack::LINUX64,
    )
}

/// As [`c_fmu`], the FMI 3.0 form: compiled with `FMI3` defined (the model includes
/// `fmi3_model.h`) and packaged with `tests/c/<model>3.xml` (`<model>.xml` for a model
/// that is FMI 3.0 only, named `...3`).
pub fn c_fmu3(model: &str, file_name: &str, defines: &[&str]) -> (TempDir, PathBuf) {
    let defines: Vec<&str> = defines.iter().copied().chain(["FMI3"]).collect();
    let xml = match model.ends_with('3') {
        true => format!("{model}.xml"),
        false => format!("{model}3.xml"),
    };
    build_c_fmu(model, file_name, &defines, &xml, fmu_pack::X86_64_LINUX)
}

fn build_c_fmu(
    model: &str,
    file_name: &str,
    defines: &[&str],
    xml: &str,
    platform: &str,
) -> (TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let c = workspace().join("tests/c");
    let so = dir.path().join(format!("{model}.so"));
    let mut cc = Command::new(std::env::var_os("CC").unwrap_or_else(|| "cc".into()));
    cc.args([
        "-shared",
        "-fPIC",
        "-O2",
        "-fvisibility=hidden",
        "-Wall",
        "-Werror",
        "-o",
    ])
    .arg(&so)
    .arg(c.join(format!("{model}.c")))
    .arg("-lm");
    for d in defines {
        cc.arg(format!("-D{d}"));
    }
    let status = cc.status().expect("the C compiler runs");
    assert!(status.success(), "compiling {model}.c failed");
    let xml = std::fs::read_to_string(c.join(xml)).expect("the model's XML");
    let fmu = dir.path().join(file_name);
    fmu_pack::write_fmu(&fmu, &xml, &so, model, platform).expect("zip the FMU");
    (dir, fmu)
}

/// A PI design problem on the C test FMU (`Lag.fmu` beside it): step tracking with an
/// overshoot and a settling envelope, and a hard bound on the control.
pub const LAG_PI_PROBLEM: &str = r#"
[plant]
fmu = "Lag.fmu"

[controller]
controls = ["u"]
regulated = ["y"]
measured = ["y"]
ki = [[0.5]]
kx = [[0.0]]
bounds = { "ki[1,1]" = [0.0, 20.0], "kx[1,1]" = [-5.0, 5.0] }

[[scenario]]
name = "step"
stop_time = 4.0
step = 0.01
references = { y = { kind = "step", amplitude = 1.0 } }

[[scenario.envelope]]
signal = "y"
upper = [[0.0, 1.05]]
lower = [[1.0, 0.9], [2.0, 0.98]]

[[scenario.envelope]]
signal = "u"
hard = true
upper = [[0.0, 3.0]]
lower = [[0.0, -3.0]]
"#;

/// [`LAG_PI_PROBLEM`] with `trust = "halve"`: its early steps go far enough to take the
/// control above 1.2, where the misbehaving C lags (`CRASH_ABOVE`, `HANG_ABOVE`,
/// `EXIT_ABOVE`) misbehave, whatever the default trust rule does.
pub fn lag_pi_problem_halving() -> String {
    format!("{LAG_PI_PROBLEM}\n[options]\ntrust = \"halve\"\n")
}

/// The text of the bundled problem file `relative` (from the workspace root), its FMU
/// path `../../../target/fmu/<fmu>.fmu` pointed at the FMU the tests built and its tables
/// (`table = "..."`) at the files beside it.
pub fn bundled_problem_text(relative: &str, fmu_name: &str) -> String {
    let path = workspace().join(relative);
    let folder = path
        .parent()
        .expect("a folder")
        .to_str()
        .expect("UTF-8 path")
        .to_owned();
    std::fs::read_to_string(&path)
        .expect("a bundled problem")
        .replace(
            &format!("../../../target/fmu/{fmu_name}.fmu"),
            fmu(fmu_name).to_str().expect("UTF-8 path"),
        )
        .replace("table = \"", &format!("table = \"{folder}/"))
}

/// The bundled truss problem `models/truss/problems/<name>`, pointed at the FMU the tests
/// built, written into `dir`.
pub fn truss_problem(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(workspace().join("models/truss/problems").join(name))
        .expect("the bundled truss problem")
        .replace(
            "../../../target/fmu/Truss.fmu",
            fmu("Truss").to_str().expect("UTF-8 path"),
        );
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write the problem");
    path
}

/// The launcher problem with one nonlinear stage and the pitch nozzle's energy as a
/// smooth objective under the tracking envelopes (tens of iterations), as
/// `dir/energy.toml`.
pub fn launcher_energy_problem(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(launcher_problem(dir))
        .expect("the launcher problem")
        .replace("stages = [\"linear\", \"nonlinear\"]", "stages = [\"nonlinear\"]");
    let energy = format!(
        "{text}\n[objective]\nscenario = \"pitch\"\nsignal = \"beta_z\"\nkind = \"integral_square\"\n"
    );
    let path = dir.join("energy.toml");
    std::fs::write(&path, energy).expect("write the problem");
    path
}

/// The bundled launcher design problem, pointed at the FMU the tests built, written into
/// `dir`.
pub fn launcher_problem(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(workspace().join("models/launcher/problems/tracking.toml"))
        .expect("the bundled launcher problem");
    let text = text.replace(
        "../../../target/fmu/Launcher.fmu",
        fmu("Launcher").to_str().expect("UTF-8 path"),
    );
    let path = dir.join("tracking.toml");
    std::fs::write(&path, text).expect("write the problem");
    path
}

/// Constraints of every kind for the launcher loop beside its problem's own: the input
/// loop over all frequencies (an interior peak), the output sensitivity on a band, an H2
/// norm of the reference-to-attitude transfer through a shaping filter, and a weighted
/// variance under white noise at the pitch nozzle.
pub const LAUNCHER_EXTRA_CONSTRAINTS: &str = r#"
[[hinf]]
name = "input loop"
loop = "input"
transfer = "T"

[[hinf]]
name = "sensitivity"
loop = "output"
transfer = "S"
band = [0.5, 20.0]
bound = 2.0

[[h2]]
name = "tracking"
from = ["ref(theta)", "ref(psi)", "ref(phi)"]
to = ["theta", "psi", "phi"]
filter = { num = [1.0], den = [1.0, 2.0] }

[[variance]]
name = "nozzle noise"
from = ["beta_z"]
to = ["q", "theta"]
intensity = [0.5]
output_weights = [1.0, 4.0]
bound = 1e-3
"#;

/// `gt.toml` with its `[sweep]` replaced by `sweep`.
pub fn gt_sweep(dir: &Path, sweep: &str) -> PathBuf {
    let path = truss_problem(dir, "gt.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let base = &text[..text.find("[sweep]").expect("gt.toml has a [sweep]")];
    std::fs::write(&path, format!("{base}{sweep}")).unwrap();
    path
}

/// A sweep of two cells and two starts per cell over `gt.toml`'s bounds.
pub const SMALL_SWEEP: &str = r#"
[sweep]
x = { constraint = "line of sight", values = [2e-5, 4e-5] }
series = { constraint = "control effort", values = [50.0] }
starts = 2
spread = 0.25

[sweep.reference]
label = "seed"
values = [[3553.6, 2393.5]]
"#;

/// Sends `signal` (a `kill` option such as `-INT`) to `child` once `file` exists, within
/// `seconds`.
pub fn signal_when(child: &std::process::Child, file: &Path, signal: &str, seconds: u64) {
    let t0 = std::time::Instant::now();
    while !file.exists() {
        assert!(t0.elapsed().as_secs() < seconds, "no {}", file.display());
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let kill = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

/// A worst-case problem on `tests/c/fault_trap.c` (`FaultTrap.fmu` in the same folder):
/// a convex degradation over a box, a linear row and an L1 budget.
pub const FAULT_TRAP: &str = r#"
[plant]
fmu = "FaultTrap.fmu"
start_values = { xi = 2.0 }
design = { xi = [0.0, 3.0] }

[objective]
output = { degradation = 1.0 }

[[scenario]]
name = "plant"
stop_time = 0.01
step = 0.01

[worst_case]
parameters = { d1 = [-1.0, 1.0], d2 = [-1.0, 1.0], d3 = [-1.0, 1.0] }

[[linear_constraint]]
name = "row"
terms = { d1 = 1.0, d2 = -1.0 }
upper = 0.9

[[l1_constraint]]
name = "budget"
terms = { d1 = [1.0, 0.0, 0.0], d2 = [0.0, 1.0, 0.0], d3 = [0.0, 0.0, 1.0] }
upper = 1.5
"#;

/// The launcher's time-domain problem of an outside comparison: `tracking.toml`'s `text`
/// without its `[[hinf]]` and `[[abscissa]]` tables, on the nonlinear stage only.
pub fn launcher_time_domain(text: &str) -> String {
    let mut out = String::new();
    let mut skip = false;
    for line in text.lines() {
        if line.starts_with("[[hinf]]") || line.starts_with("[[abscissa]]") {
            skip = true;
            continue;
        }
        if skip && line.starts_with('[') {
            skip = false;
        }
        if !skip {
            out.push_str(line);
            out.push('\n');
        }
    }
    out.replace("stages = [\"linear\", \"nonlinear\"]", "stages = [\"nonlinear\"]")
}

/// Copies the folders of the bundled problem `files` (paths under the workspace) into
/// `tree`, with `tree/target/fmu` a link to `fmus`, so that every relative path of a
/// problem resolves there as in the workspace.
pub fn copy_problems(tree: &Path, files: &[&str], fmus: &Path) {
    let root = workspace();
    for file in files {
        let dir = Path::new(file).parent().expect("a folder");
        std::fs::create_dir_all(tree.join(dir)).expect("create the folder");
        for entry in std::fs::read_dir(root.join(dir)).expect("the bundled folder") {
            let path = entry.expect("an entry").path();
            if path.is_file() {
                std::fs::copy(&path, tree.join(dir).join(path.file_name().expect("a name")))
                    .expect("copy a problem file");
            }
        }
    }
    std::fs::create_dir_all(tree.join("target")).expect("create target");
    std::os::unix::fs::symlink(fmus, tree.join("target/fmu")).expect("link the FMUs");
}

//! `--mpi` strong scaling on a plant whose step costs a set wall time, and the overhead of
//! an MPI job against the in-process pool.
//!
//! `cargo bench -p fmusyn-tests --bench mpi_scaling` (needs Open MPI; builds `fmusyn` with
//! `--features mpi`). The plant is `tests/c/slow.c`, the C lag whose `fmi2DoStep` sleeps
//! `step_cost` seconds: its steps are latency, not arithmetic, so ranks overlap even on
//! a machine with fewer cores. Ranks 1 and up simulate and rank 0 designs, so `-n N` has
//! `N - 1` simulating ranks, and the efficiency at `N` ranks is `T(2) / ((N - 1) T(N))`.

use fmusyn_tests::{c_fmu, fmusyn_binary, fmusyn_mpi_binary, json};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Seven step scenarios of the PI loop (a batch of 7 x 3 sensitivity jobs), `steps`
/// steps each, on a plant whose steps take `cost` seconds.
fn problem(cost: f64, steps: usize) -> String {
    let mut p = format!(
        r#"[plant]
fmu = "Slow.fmu"
start_values = {{ step_cost = {cost} }}

[controller]
controls = ["u"]
regulated = ["y"]
measured = ["y"]
ki = [[0.5]]
kx = [[0.0]]
bounds = {{ "ki[1,1]" = [0.0, 20.0], "kx[1,1]" = [-5.0, 5.0] }}

[options]
stages = ["nonlinear"]
"#
    );
    let stop = steps as f64 * 0.01;
    for k in 0..7 {
        let amplitude = 0.7 + 0.1 * k as f64;
        p.push_str(&format!(
            r#"
[[scenario]]
name = "step{k}"
stop_time = {stop}
step = 0.01
references = {{ y = {{ kind = "step", amplitude = {amplitude} }} }}

[[scenario.envelope]]
signal = "y"
upper = [[0.0, {upper}]]
lower = [[{settle}, {lower}]]
"#,
            upper = 1.05 * amplitude,
            settle = stop / 2.0,
            lower = 0.95 * amplitude,
        ));
    }
    p
}

/// One design run of `dir/p.toml`: the whole command's wall time and the design's own
/// (`wall_time_s` of `result.json`: from the problem read to the result, without the
/// launch of the processes and MPI's start), in seconds, and the simulation count.
fn run(dir: &Path, ranks: Option<usize>, out: &str, iterations: usize, extra: &[&str]) -> (f64, f64, u64) {
    let common = [
        "design",
        "p.toml",
        "--out",
        out,
        "--quiet",
        "--max-iterations",
        &iterations.to_string(),
    ];
    let mut cmd = match ranks {
        None => {
            let mut c = Command::new(fmusyn_binary());
            c.args(common);
            c
        }
        Some(n) => {
            let mut c = Command::new("mpirun");
            c.args(["--oversubscribe", "-n", &n.to_string()])
                .arg(fmusyn_mpi_binary())
                .args(common)
                .arg("--mpi")
                .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
            c
        }
    };
    cmd.args(extra);
    let t0 = Instant::now();
    let o = cmd.current_dir(dir).output().expect("the design runs");
    let wall = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = json(&dir.join(out).join("result.json"));
    let design = r["wall_time_s"].as_f64().expect("a wall time");
    (wall, design, r["simulations"].as_u64().expect("a count"))
}

/// The table of strong scaling on 2, 4 and 8 ranks of a design of 2 iterations on the
/// plant of `steps` steps of `cost` seconds each; every run gives the same design.
fn strong_scaling(dir: &Path, cost: f64, steps: usize) {
    std::fs::write(dir.join("p.toml"), problem(cost, steps)).unwrap();
    let (whole, alone, sims) = run(dir, None, "alone", 2, &[]);
    println!(
        "\nexpensive steps: {steps} steps x {} ms per simulation ({} s), {sims} simulations, 2 iterations",
        1e3 * cost,
        cost * steps as f64
    );
    println!(
        "| ranks | simulating ranks | design (s) | speedup over 2 ranks | efficiency | whole command (s) | its efficiency |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    println!("| 1 process, 2 threads | - | {alone:.2} | - | - | {whole:.2} | - |");
    let mut base = None;
    let mut designs = Vec::new();
    for n in [2, 4, 8] {
        let (w, t, s) = run(dir, Some(n), &format!("n{n}"), 2, &[]);
        assert_eq!(s, sims, "the same simulations on {n} ranks");
        let (w2, t2) = *base.get_or_insert((w, t));
        let workers = (n - 1) as f64;
        println!(
            "| {n} | {} | {t:.2} | {:.2} | {:.2} | {w:.2} | {:.2} |",
            n - 1,
            t2 / t,
            t2 / (workers * t),
            w2 / (workers * w)
        );
        designs.push(json(&dir.join(format!("n{n}/result.json")))["design"].clone());
    }
    let first = json(&dir.join("alone/result.json"))["design"].clone();
    assert!(
        designs.iter().all(|d| *d == first),
        "every run gives the same design"
    );
}

fn main() {
    let (dir, fmu) = c_fmu("slow", "Slow.fmu", &[]);
    let dir = dir.path().to_path_buf();
    assert!(fmu.exists());
    fmusyn_mpi_binary();
    fmusyn_binary();

    // Strong scaling on a plant of 0.1 s per simulation and on one of 1 s, as a plant
    // exported from a big model may take.
    strong_scaling(&dir, 0.002, 50);
    strong_scaling(&dir, 0.01, 100);

    // Overhead per job: cheap steps (10 steps, no sleep); the growth of the design's
    // time from a short run to a longer one, per extra simulation, on 2 ranks against
    // one process on one thread (the first evaluation cancels out).
    std::fs::write(dir.join("p.toml"), problem(0.0, 10)).unwrap();
    let per_job = |ranks: Option<usize>| -> f64 {
        let mut slopes: Vec<f64> = (0..3)
            .map(|_| {
                let (_, ta, sa) = run(&dir, ranks, "cheap-a", 2, &["--threads", "1"]);
                let (_, tb, sb) = run(&dir, ranks, "cheap-b", 12, &["--threads", "1"]);
                assert!(sb > sa, "the longer run simulates more");
                (tb - ta) / (sb - sa) as f64
            })
            .collect();
        slopes.sort_by(f64::total_cmp);
        slopes[1]
    };
    let (alone, two) = (per_job(None), per_job(Some(2)));
    println!(
        "cheap jobs (10 steps): {:.0} us per simulation in one process (1 thread), {:.0} us on 2 ranks (1 simulating): {:.0} us more per job (median of 3)",
        1e6 * alone,
        1e6 * two,
        1e6 * (two - alone)
    );
}

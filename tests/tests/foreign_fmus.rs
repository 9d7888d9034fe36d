//! FMUs in the style of other tools' exports, written in C (`tests/c/`), not through our
//! export layer: Model Exchange with state events, time events and stiffness, and every
//! FMI 2.0 variable type. Each is checked against a closed form where one exists and
//! against FMPy (whose Model Exchange runs use CVode).

use fmusyn_tests::{
    assert_analytic_bounces, assert_ball_height_as_fmpy, c_fmu, column, fmpy_simulate, fmusyn, fmusyn_ok,
    on_grid, read_cells,
};

/// The Model Exchange statistics line of `simulate --stats`: steps, derivative
/// evaluations, events.
fn statistics(stderr: &[u8]) -> (usize, usize, usize) {
    let text = String::from_utf8_lossy(stderr);
    let line = text
        .lines()
        .find(|l| l.contains("steps,"))
        .unwrap_or_else(|| panic!("no statistics in {text}"));
    let numbers: Vec<usize> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    let n = numbers.len();
    (numbers[n - 3], numbers[n - 2], numbers[n - 1])
}

#[test]
fn a_model_exchange_only_ball_bounces_at_the_analytic_times() {
    let (dir, fmu) = c_fmu("bouncing", "BouncingBall.fmu", &[]);
    let out = dir.path().join("ball.csv");
    let o = fmusyn(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--output",
            "ball.csv",
            "--stats",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bounces = assert_analytic_bounces(&out);
    let (_, _, events) = statistics(&o.stderr);
    assert_eq!(events, bounces, "one event per bounce");
    let (names, rows) = read_cells(&out);
    let counted = column(&names, &rows, "bounces");
    assert_eq!(*counted.last().unwrap(), bounces as f64);

    assert_ball_height_as_fmpy(&fmu, &out);
}

#[test]
fn time_events_step_the_stair_on_both_interfaces_as_fmpy_does() {
    let (dir, fmu) = c_fmu("stair", "Stair.fmu", &[]);
    let grid: Vec<f64> = (0..=20).map(|k| k as f64 * 0.5).collect();
    for interface in ["me", "cs"] {
        let name = format!("{interface}.csv");
        fmusyn_ok(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--interface",
                interface,
                "--output",
                &name,
            ],
        );
        let counter = on_grid(&dir.path().join(&name), "counter", &grid);
        for (t, c) in grid.iter().zip(&counter) {
            // After the event at each whole second.
            assert_eq!(*c, 1.0 + t.floor(), "{interface}: counter at t = {t}");
        }
    }
    let theirs = dir.path().join("fmpy.csv");
    fmpy_simulate(&fmu, 10.0, 0.5, &theirs, &["--fmi-type", "ModelExchange"]);
    assert_eq!(
        on_grid(&theirs, "counter", &grid),
        on_grid(&dir.path().join("me.csv"), "counter", &grid)
    );
}

/// The stair's counter steps in the second round of each event iteration, so the stair
/// tests also check that `fmi2NewDiscreteStates` is called until the FMU is settled.
/// Built with STEP_EVENTS it has no time events: `fmi2CompletedIntegratorStep` asks for
/// Event Mode after the integrator step that takes its state x = t past a whole number.
#[test]
fn step_events_from_completed_integrator_step_step_the_stair() {
    let (dir, fmu) = c_fmu("stair", "Stair.fmu", &["STEP_EVENTS"]);
    let halves: Vec<f64> = (1..10).map(|k| k as f64 + 0.5).collect();
    for interface in ["me", "cs"] {
        let name = format!("{interface}.csv");
        let o = fmusyn(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--interface",
                interface,
                "--stats",
                "--output",
                &name,
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        if interface == "me" {
            let (_, _, events) = statistics(&o.stderr);
            assert!((9..=10).contains(&events), "{events} step events");
        }
        let counter = on_grid(&dir.path().join(&name), "counter", &halves);
        for (t, c) in halves.iter().zip(&counter) {
            assert_eq!(*c, 1.0 + t.floor(), "{interface}: counter at t = {t}");
        }
    }
    let theirs = dir.path().join("fmpy.csv");
    fmpy_simulate(&fmu, 10.0, 0.5, &theirs, &["--fmi-type", "ModelExchange"]);
    assert_eq!(
        on_grid(&theirs, "counter", &halves),
        on_grid(&dir.path().join("me.csv"), "counter", &halves)
    );
}

#[test]
fn terminate_simulation_ends_the_run_with_a_last_row_at_its_time() {
    let (dir, fmu) = c_fmu("stair", "Stair.fmu", &[]);
    let o = fmusyn(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--interface",
            "me",
            "--start-values",
            "stop_at=5",
            "--output",
            "short.csv",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("ended the simulation at t = 4"), "{stderr}");
    let (names, rows) = read_cells(&dir.path().join("short.csv"));
    let time = column(&names, &rows, "time");
    assert_eq!(*time.last().unwrap(), 4.0);
    assert_eq!(*column(&names, &rows, "counter").last().unwrap(), 5.0);
}

#[test]
fn bdf_solves_the_stiff_robertson_kinetics_that_an_explicit_method_crawls_through() {
    let (dir, fmu) = c_fmu("robertson", "Robertson.fmu", &[]);
    let run = |solver: &str| {
        let name = format!("{solver}.csv");
        let o = fmusyn(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--solver",
                solver,
                "--stats",
                "--output",
                &name,
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (names, rows) = read_cells(&dir.path().join(name));
        let last: Vec<f64> = ["y1", "y2", "y3"]
            .iter()
            .map(|y| *column(&names, &rows, y).last().unwrap())
            .collect();
        (statistics(&o.stderr), last)
    };
    let ((bdf_steps, _, _), y) = run("bdf");
    let ((rk_steps, _, _), _) = run("tsit45");
    assert!(bdf_steps < 1000, "BDF took {bdf_steps} steps");
    assert!(
        rk_steps > 20 * bdf_steps,
        "the explicit method took {rk_steps} steps, BDF {bdf_steps}: is the model stiff?"
    );
    // The reference solution at t = 40 (Hairer and Wanner, Solving ODEs II).
    let reference = [0.715_827_068_7, 9.185_534_765e-6, 0.284_163_745_7];
    for (i, (a, b)) in y.iter().zip(reference).enumerate() {
        assert!((a - b).abs() < 1e-6 * b, "y{}(40) = {a}, reference {b}", i + 1);
    }
    let theirs = dir.path().join("fmpy.csv");
    fmpy_simulate(
        &fmu,
        40.0,
        1.0,
        &theirs,
        &["--fmi-type", "ModelExchange", "--relative-tolerance", "1e-8"],
    );
    let fmpy = on_grid(&theirs, "y1", &[40.0])[0];
    assert!((y[0] - fmpy).abs() < 1e-6, "y1(40): fmusyn {}, FMPy {fmpy}", y[0]);
}

#[test]
fn every_variable_type_is_an_input_an_output_and_a_start_value() {
    let (dir, fmu) = c_fmu("types", "Types.fmu", &[]);
    let f = fmu.to_str().unwrap();
    let info = fmusyn_ok(dir.path(), &["info", f]);
    assert!(
        info.contains("enum Mode") && info.contains("{Off=1, Scale=2, Double=3}"),
        "{info}"
    );
    std::fs::write(
        dir.path().join("in.csv"),
        "time,u,n,mode,enable,label\n0,1,0,2,1,aa\n0.5,1,3,3,0,b b\n0.75,2,3,3,1,b b\n",
    )
    .unwrap();
    let start = ["offset=5", "invert=true", "prefix=q", "label=zz"];
    let mut args = vec![
        "simulate",
        f,
        "--input",
        "in.csv",
        "--output",
        "ours.csv",
        "--start-values",
    ];
    args.extend(start);
    fmusyn_ok(dir.path(), &args);
    let (names, rows) = read_cells(&dir.path().join("ours.csv"));
    assert_eq!(
        names,
        ["time", "y", "count", "mode_out", "positive", "tag"],
        "Strings last"
    );
    let at = |t: f64| {
        rows.iter()
            .find(|r| (r[0].parse::<f64>().unwrap() - t).abs() < 1e-9)
            .unwrap()
            .clone()
    };
    // Discrete inputs hold the last sample: mode, n and the String label change at 0.5,
    // not before (the file's label replaces the start value "zz").
    assert_eq!(at(0.4)[1..], ["2.0", "9.0", "2.0", "0.0", "q:aa"]);
    assert_eq!(at(0.5)[1..], ["3.0", "10.0", "3.0", "0.0", "q:b b"]);
    // u is interpolated (1.2 at t = 0.6), but enable is off until 0.75.
    assert_eq!(at(0.6)[1], "3.0");
    // At 0.8: y = gain 2 * u 2 * factor(Double) 2 + n 3; positive = (y > 0) xor invert.
    assert_eq!(at(0.8)[1..5], ["11.0", "13.0", "3.0", "0.0"]);

    // An Enumeration start value by item name, and FMPy on the same FMU and values.
    fmusyn_ok(
        dir.path(),
        &[
            "simulate",
            f,
            "--output",
            "named.csv",
            "--start-values",
            "mode=Double",
            "n=1",
        ],
    );
    let fmpy = dir.path().join("fmpy.csv");
    fmpy_simulate(&fmu, 1.0, 0.1, &fmpy, &["mode=3", "n=1"]);
    let grid: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
    for name in ["y", "count", "mode_out", "positive"] {
        assert_eq!(
            on_grid(&dir.path().join("named.csv"), name, &grid),
            on_grid(&fmpy, name, &grid),
            "{name}"
        );
    }
}

#[test]
fn type_errors_name_the_variable_in_one_line() {
    let (dir, fmu) = c_fmu("types", "Types.fmu", &[]);
    let f = fmu.to_str().unwrap();
    let error = |args: &[&str]| {
        let o = fmusyn(dir.path(), args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        e
    };
    let e = error(&["simulate", f, "--start-values", "mode=Triple"]);
    assert!(e.contains("'mode'") && e.contains("Off, Scale, Double"), "{e}");
    let e = error(&["simulate", f, "--start-values", "mode=7"]);
    assert!(e.contains("'mode'"), "{e}");
    let e = error(&["simulate", f, "--start-values", "offset=1.5"]);
    assert!(e.contains("'offset'") && e.contains("integer"), "{e}");
    let e = error(&["simulate", f, "--start-values", "invert=maybe"]);
    assert!(e.contains("'invert'") && e.contains("boolean"), "{e}");
    std::fs::write(dir.path().join("half.csv"), "time,n\n0,0.5\n1,0.5\n").unwrap();
    let e = error(&["simulate", f, "--input", "half.csv"]);
    assert!(e.contains("'n'") && e.contains("whole number"), "{e}");
    std::fs::write(
        dir.path().join("c.toml"),
        "controls = [\"u\"]\nregulated = [\"tag\"]\nmeasured = []\nki = [[1.0]]\nkx = [[]]\n",
    )
    .unwrap();
    let e = error(&["simulate", f, "--controller", "c.toml"]);
    assert!(e.contains("'tag' is a String"), "{e}");
}

#[test]
fn linearize_leaves_out_the_variables_that_are_not_real() {
    let (dir, fmu) = c_fmu("bouncing", "BouncingBall.fmu", &[]);
    let json = fmusyn_ok(dir.path(), &["linearize", fmu.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["states"], serde_json::json!(["h", "v"]));
    assert_eq!(
        v["outputs"],
        serde_json::json!(["h", "v", "t_bounce"]),
        "no Integer 'bounces'"
    );
    assert_eq!(v["A"], serde_json::json!([[0.0, 1.0], [0.0, 0.0]]));
}

/// The PI loop on the Model Exchange lag, `u = 2 integral(r - y) - 0.5 y`, closes to
/// `y'' + 3 y' + 4 y = 4 r`: for a unit step, `y = 1 - e^(-1.5 t) (cos(w t) + (1.5 / w)
/// sin(w t))` with `w = sqrt(1.75)`. The continuous time base follows it to the
/// solver's tolerance; the sampled one is a different (discrete) loop, off by O(h).
#[test]
fn the_continuous_loop_follows_the_closed_form_of_a_linear_loop() {
    let (dir, fmu) = c_fmu("lag_me", "LagME.fmu", &[]);
    std::fs::write(
        dir.path().join("pi.toml"),
        "controls = [\"u\"]\nregulated = [\"y\"]\nmeasured = [\"y\"]\nki = [[2.0]]\nkx = [[-0.5]]\n",
    )
    .unwrap();
    let run = |time_base: &str| {
        let name = format!("{time_base}.csv");
        fmusyn_ok(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--controller",
                "pi.toml",
                "--reference",
                "y=1",
                "--stop-time",
                "6",
                "--step",
                "0.01",
                "--tolerance",
                "1e-10",
                "--time-base",
                time_base,
                "--output",
                &name,
            ],
        );
        let (names, rows) = read_cells(&dir.path().join(name));
        let time = column(&names, &rows, "time");
        let y = column(&names, &rows, "y");
        let u = column(&names, &rows, "u");
        (time, y, u)
    };
    let w = 1.75f64.sqrt();
    let exact = |t: f64| 1.0 - (-1.5 * t).exp() * ((w * t).cos() + 1.5 / w * (w * t).sin());
    let deviation = |(time, y, _): &(Vec<f64>, Vec<f64>, Vec<f64>)| {
        time.iter()
            .zip(y)
            .map(|(&t, y)| (y - exact(t)).abs())
            .fold(0.0, f64::max)
    };
    let continuous = run("continuous");
    let sampled = run("sampled");
    let (c, s) = (deviation(&continuous), deviation(&sampled));
    assert!(c < 1e-8, "continuous loop: {c:e} from the closed form");
    assert!(
        s > 1e-3 && s < 2e-2,
        "sampled loop: {s:e} from the closed form, O(h)"
    );
    // The control column is the law at each grid point: from tau y' = u - y,
    // u = y + 0.5 y', with y' from the closed form.
    let (time, _, u) = &continuous;
    let dy = |t: f64| (-1.5 * t).exp() * (1.5 / w * 1.5 + w) * (w * t).sin();
    for (&t, &u) in time.iter().zip(u).step_by(50) {
        let law = exact(t) + 0.5 * dy(t);
        assert!((u - law).abs() < 1e-7, "u({t}) = {u}, the law gives {law}");
    }
    let y_final = *continuous.1.last().unwrap();
    assert!((y_final - 1.0).abs() < 1e-3, "integral action: y(6) = {y_final}");
}

#[test]
fn an_fmu_without_a_default_experiment_runs_on_the_documented_defaults() {
    let (dir, fmu) = c_fmu("lag_me", "LagME.fmu", &[]);
    let f = fmu.to_str().unwrap();
    let o = fmusyn(dir.path(), &["simulate", f]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("no --stop-time given and no default experiment"),
        "{e}"
    );
    let o = fmusyn(
        dir.path(),
        &[
            "simulate",
            f,
            "--stop-time",
            "2",
            "--start-values",
            "u=1",
            "--stats",
            "--output",
            "lag.csv",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("tolerance 1e-6"),
        "the default tolerance"
    );
    let (names, rows) = read_cells(&dir.path().join("lag.csv"));
    let time = column(&names, &rows, "time");
    // The default step splits 2 s into at most 1,000 round steps: 2 ms.
    assert_eq!(time.len(), 1001);
    assert_eq!(time[1], 0.002);
    let y = column(&names, &rows, "y");
    let exact = 1.0 - (-2.0f64 / 0.5).exp();
    assert!(
        (y[1000] - exact).abs() < 1e-5,
        "y(2) = {}, exact {exact}",
        y[1000]
    );
}

#[test]
fn events_add_a_row_before_and_after_each_event_at_its_time() {
    let (dir, fmu) = c_fmu("bouncing", "BouncingBall.fmu", &[]);
    fmusyn_ok(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--events",
            "--output",
            "events.csv",
        ],
    );
    let (names, rows) = read_cells(&dir.path().join("events.csv"));
    let (time, v, bounces) = (
        column(&names, &rows, "time"),
        column(&names, &rows, "v"),
        column(&names, &rows, "bounces"),
    );
    assert!(time.windows(2).all(|w| w[0] <= w[1]), "rows in time order");
    let off_grid: Vec<usize> = (0..time.len())
        .filter(|&i| ((time[i] * 100.0).round() / 100.0 - time[i]).abs() > 1e-9)
        .collect();
    let total = *bounces.last().unwrap() as usize;
    assert_eq!(off_grid.len(), 2 * total, "two rows per bounce");
    for pair in off_grid.chunks(2) {
        let (before, after) = (pair[0], pair[1]);
        assert_eq!(time[before], time[after]);
        assert!(
            v[before] < 0.0 && v[after] >= 0.0,
            "falling before, rising (or resting) after"
        );
        assert_eq!(bounces[after], bounces[before] + 1.0);
    }
}

/// A design on an FMU that has Model Exchange only runs there (Tsit45, sampled loop) and
/// lands where the same design on the exactly stepped Co-Simulation lag does.
#[test]
fn a_design_on_a_model_exchange_only_fmu_solves_as_on_co_simulation() {
    let (dir, _) = c_fmu("lag_me", "LagME.fmu", &[]);
    let problem = fmusyn_tests::LAG_PI_PROBLEM.replace("Lag.fmu", "LagME.fmu");
    std::fs::write(dir.path().join("pi.toml"), problem).unwrap();
    let me: serde_json::Value = serde_json::from_str(&fmusyn_ok(
        dir.path(),
        &["design", "pi.toml", "--out", "out", "--json"],
    ))
    .unwrap();
    let (cs_dir, _) = fmusyn_tests::lag_fmu(&[]);
    std::fs::write(cs_dir.path().join("pi.toml"), fmusyn_tests::LAG_PI_PROBLEM).unwrap();
    let cs: serde_json::Value = serde_json::from_str(&fmusyn_ok(
        cs_dir.path(),
        &["design", "pi.toml", "--out", "out", "--json"],
    ))
    .unwrap();
    assert_eq!(me["status"], "solved", "{me}");
    let isolated: serde_json::Value = serde_json::from_str(&fmusyn_ok(
        dir.path(),
        &["design", "pi.toml", "--out", "isolated", "--json", "--isolated"],
    ))
    .unwrap();
    assert_eq!(
        isolated["design"], me["design"],
        "worker processes integrate the same bits"
    );
    for gain in ["ki[1,1]", "kx[1,1]"] {
        let (a, b) = (
            me["design"][gain].as_f64().unwrap(),
            cs["design"][gain].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() < 1e-4 * b.abs().max(1.0),
            "{gain}: Model Exchange {a}, Co-Simulation {b}"
        );
    }
}

/// A sample period of five communication steps is the loop of a five times longer step,
/// recorded on the shorter grid: the C lag steps exactly, so at the samples the two agree
/// to rounding, and between them the control holds.
#[test]
fn a_sample_period_holds_the_control_over_several_communication_steps() {
    let (dir, fmu) = fmusyn_tests::lag_fmu(&[]);
    let controller =
        "controls = [\"u\"]\nregulated = [\"y\"]\nmeasured = [\"y\"]\nki = [[2.0]]\nkx = [[-0.5]]\n";
    std::fs::write(dir.path().join("fast.toml"), controller).unwrap();
    std::fs::write(
        dir.path().join("slow.toml"),
        format!("{controller}sample_period = 0.05\n"),
    )
    .unwrap();
    let run = |file: &str, step: &str, out: &str| {
        fmusyn_ok(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--controller",
                file,
                "--reference",
                "y=1",
                "--stop-time",
                "2",
                "--step",
                step,
                "--output",
                out,
            ],
        );
        let (names, rows) = read_cells(&dir.path().join(out));
        (column(&names, &rows, "y"), column(&names, &rows, "u"))
    };
    let (y_held, u_held) = run("slow.toml", "0.01", "held.csv");
    let (y_long, u_long) = run("fast.toml", "0.05", "long.csv");
    assert_eq!(y_held.len(), 201);
    for (i, (y, u)) in y_long.iter().zip(&u_long).enumerate() {
        assert!((y_held[5 * i] - y).abs() < 1e-12, "y at sample {i}");
        assert!((u_held[5 * i] - u).abs() < 1e-12, "u at sample {i}");
    }
    for i in 0..200 {
        assert_eq!(u_held[i], u_held[i - i % 5], "u holds between samples");
    }
    std::fs::write(
        dir.path().join("odd.toml"),
        format!("{controller}sample_period = 0.013\n"),
    )
    .unwrap();
    let o = fmusyn(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--controller",
            "odd.toml",
            "--step",
            "0.01",
        ],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("not a whole multiple"), "{e}");
}

#[test]
fn a_derivative_that_turns_nan_is_named_in_one_line_with_the_rows_kept() {
    let (dir, fmu) = c_fmu("lag_me", "LagME.fmu", &[]);
    // tau < 0: y grows as exp(1000 t) and overflows before t = 1.
    let o = fmusyn(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--stop-time",
            "1",
            "--start-values",
            "tau=-1e-3",
            "u=1",
            "--output",
            "out.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(
        e.contains("'der(y)' is") && e.contains("results up to t = "),
        "{e}"
    );
    let (_, rows) = read_cells(&dir.path().join("out.csv"));
    assert!(rows.len() > 100, "the rows before the failure are kept");
}

#[test]
fn a_design_that_bounds_or_reads_a_string_is_refused_by_name() {
    let (dir, _) = c_fmu("types", "Types.fmu", &[]);
    let problem = |regulated: &str, envelope: &str| {
        format!(
            "[plant]\nfmu = \"Types.fmu\"\nstart_values = {{ mode = \"Scale\", enable = true }}\n\n\
             [controller]\ncontrols = [\"u\"]\nregulated = [\"{regulated}\"]\nmeasured = []\nki = [[0.5]]\nkx = [[]]\n\n\
             [[scenario]]\nname = \"step\"\nstop_time = 1.0\nstep = 0.1\nreferences = {{ {regulated} = {{ kind = \"step\", amplitude = 1.0 }} }}\n\n\
             [[scenario.envelope]]\nsignal = \"{envelope}\"\nupper = [[0.0, 2.0]]\n"
        )
    };
    for (regulated, envelope, expected) in [
        ("y", "tag", "envelope signal 'tag'"),
        ("tag", "y", "controller: 'tag'"),
    ] {
        std::fs::write(dir.path().join("p.toml"), problem(regulated, envelope)).unwrap();
        let o = fmusyn(dir.path(), &["design", "p.toml", "--out", "out"]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{e}");
        assert!(e.contains(expected) && e.contains("String"), "{e}");
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    }
    // With numbers only it runs, on the FMU's Enumeration and Boolean start values.
    std::fs::write(dir.path().join("p.toml"), problem("y", "y")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&fmusyn_ok(
        dir.path(),
        &["design", "p.toml", "--out", "ok", "--json"],
    ))
    .unwrap();
    assert!(v["max_violation"].as_f64().is_some(), "{v}");
}

//! What a design run leaves behind: `result.json`, `history.csv`, one SVG per scenario
//! (every constrained signal with its envelope, initial and final responses),
//! `convergence.svg` and `report.html` (see [`super::html`]); and the constraint table of
//! `fmusyn check`.

mod error;
pub mod html;

pub use error::ReportError;

use crate::design::eval::envelope::signal_values;
use crate::design::eval::lti_evaluate::LtiCurve;
use crate::design::eval::point::Point;
use crate::design::problem::lti_constraint::LtiKind;
use crate::design::problem::{Envelope, Problem};
use crate::design::settings::Stage;
use crate::design::solver::function::Evaluated;
use crate::design::solver::solution::{Outcome, Record};
pub use crate::files::write_atomic;
use crate::plot::{Panel, SigmaPlot, write_poles_svg, write_sigma_svg, write_svg};
use serde_json::{Value, json};
use std::path::Path;

/// One constraint at a design.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ConstraintRow {
    pub name: String,
    /// `envelope`, `abscissa`, `hinf`, `h2` or `variance`.
    pub kind: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub signal: Option<String>,
    pub hard: bool,
    /// Largest signed violation (negative: met with that margin).
    pub value: f64,
    /// Envelopes: where the violation is largest (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_time: Option<f64>,
    /// The abscissa (1/s), peak singular value, H2 norm or variance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measure: Option<f64>,
    /// H-infinity: the peak frequency; abscissa: the leading pole's imaginary part (rad/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
}

/// Every constraint at `point`: the envelopes, then the frequency-domain and stability
/// constraints (one row per plant variant).
pub fn constraints(problem: &Problem, point: &Point) -> Vec<ConstraintRow> {
    let mut rows = Vec::new();
    for (s, scenario) in problem.scenarios.iter().enumerate() {
        for (e, env) in scenario.envelopes.iter().enumerate() {
            let (value, worst_time) = point.violations[s][e].worst();
            let signal = env
                .name
                .split_once('/')
                .map_or(env.name.clone(), |(_, sig)| sig.to_owned());
            rows.push(ConstraintRow {
                name: env.name.clone(),
                kind: "envelope".into(),
                scenario: Some(scenario.name.clone()),
                variant: None,
                signal: Some(signal),
                // With a smooth objective every constraint is hard.
                hard: env.hard || point.smooth,
                value,
                worst_time: Some(worst_time),
                measure: None,
                frequency: None,
            });
        }
    }
    for v in &point.lti {
        rows.push(ConstraintRow {
            name: format!("{} [{}]", v.name, v.variant),
            kind: v.kind.clone(),
            scenario: None,
            variant: Some(v.variant.clone()),
            signal: None,
            hard: v.hard,
            value: v.violation,
            worst_time: None,
            measure: Some(v.measure),
            frequency: v.frequency,
        });
    }
    rows
}

/// The design as a name -> value map.
pub fn design_json(problem: &Problem, kappa: &[f64]) -> Value {
    let map: serde_json::Map<String, Value> = problem
        .space
        .vars
        .iter()
        .zip(kappa)
        .map(|(v, x)| (v.name.clone(), json!(x)))
        .collect();
    Value::Object(map)
}

/// The content of `result.json`.
pub fn result_json(
    problem: &Problem,
    outcome: &Outcome<Point>,
    simulations: usize,
    wall_time_s: f64,
) -> Value {
    let best = &outcome.best;
    json!({
        "status": outcome.status,
        "design": design_json(problem, &best.kappa),
        "f": best.f,
        "g": best.g,
        "max_violation": best.max_violation(),
        "feasible": best.g.is_none_or(|g| g <= 0.0),
        "constraints": constraints(problem, best),
        "iterations": outcome.iterations,
        "failed_trials": outcome.failures,
        "simulations": simulations,
        "simulations_to_target": simulations_to_target(problem, outcome, simulations),
        "wall_time_s": wall_time_s,
        "problem": problem.path.display().to_string(),
        "problem_sha256": problem.sha256,
        "initial": { "design": design_json(problem, &outcome.initial.kappa), "max_violation": outcome.initial.max_violation() },
        "options": problem.options,
    })
}

/// The first iterate of the run's last stage whose maximum violation is at most
/// `options.target_violation` (by default the final one), and the simulations spent up to
/// it over the whole run (`simulations` in all; the last stage's rows count from the
/// stage's start).
fn simulations_to_target(problem: &Problem, outcome: &Outcome<Point>, simulations: usize) -> Value {
    let target = (problem.options.target_violation).unwrap_or_else(|| outcome.best.max_violation());
    let earlier = simulations.saturating_sub(outcome.history.last().map_or(0, |r| r.simulations));
    let reached = outcome.simulations_to(target);
    json!({
        "target_violation": target,
        "iteration": reached.map(|(it, _)| it),
        "simulations": reached.map(|(_, n)| earlier + n),
    })
}

/// Reads the design of a `result.json` (or any JSON with a `design` map) as a vector in
/// the problem's variable order.
pub fn read_design(problem: &Problem, path: &Path) -> Result<Vec<f64>, ReportError> {
    design_of(problem, path).map_err(ReportError::Design)
}

fn design_of(problem: &Problem, path: &Path) -> Result<Vec<f64>, String> {
    let text = crate::files::read_text(path)?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let design = v
        .get("design")
        .and_then(Value::as_object)
        .ok_or_else(|| format!("{}: no \"design\" object", path.display()))?;
    problem
        .space
        .vars
        .iter()
        .map(|var| {
            design
                .get(&var.name)
                .and_then(Value::as_f64)
                .ok_or_else(|| format!("{}: design has no number for {}", path.display(), var.name))
        })
        .collect()
}

/// Writes `history.csv`: one row per iteration of every stage.
pub fn write_history(path: &Path, history: &[(Stage, Record)]) -> Result<(), ReportError> {
    use std::fmt::Write;
    let mut s = String::from("stage,iteration,f,g,max_violation,step_norm,xi,delta,simulations,time_s\n");
    for (stage, r) in history {
        let g = r.g.map_or(String::new(), |g| format!("{g:?}"));
        let stage = serde_json::to_value(stage)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{stage},{},{:?},{g},{:?},{:?},{:?},{:?},{},{:?}",
            r.iteration, r.f, r.max_violation, r.step_norm, r.xi, r.delta, r.simulations, r.time_s
        );
    }
    std::fs::write(path, s).map_err(|e| ReportError::Write(format!("{}: {e}", path.display())))
}

fn bound_line(points: &[(f64, f64)], t_end: f64, scale: f64) -> Vec<(f64, f64)> {
    let mut line = Vec::new();
    for (i, &(t, v)) in points.iter().enumerate() {
        let next = points.get(i + 1).map_or(t_end, |p| p.0).min(t_end);
        if v.is_finite() && t < t_end {
            line.push((t, v / scale));
            line.push((next, v / scale));
        }
    }
    line
}

/// The vertical axis of an envelope's plot: the signal's name and the bounds' unit
/// (`theta (deg)`), or the signal over the bounds' scale where the unit has no name.
fn axis_label(env: &Envelope) -> String {
    let signal = env.name.split_once('/').map_or(env.name.as_str(), |(_, s)| s);
    match &env.unit {
        Some(unit) => format!("{signal} ({unit})"),
        None if env.scale == 1.0 => signal.to_owned(),
        None => format!("{signal} / {}", env.scale),
    }
}

fn envelope_panel(
    env: &Envelope,
    initial: &crate::trajectory::Trajectory,
    last: &crate::trajectory::Trajectory,
) -> Result<Panel, String> {
    let series = |t: &crate::trajectory::Trajectory| -> Result<Vec<(f64, f64)>, String> {
        let (times, z) = signal_values(t, &env.signal).map_err(|e| e.to_string())?;
        Ok(times
            .into_iter()
            .zip(z.into_iter().map(|v| v / env.scale))
            .collect())
    };
    let t_end = initial.time.last().copied().unwrap_or(0.0);
    let mut lines = vec![
        ("final".to_owned(), series(last)?),
        ("initial".to_owned(), series(initial)?),
    ];
    for (name, pts) in [("upper", &env.upper), ("lower", &env.lower)] {
        let l = bound_line(pts, t_end, env.scale);
        if !l.is_empty() {
            lines.push((name.to_owned(), l));
        }
    }
    Ok(Panel {
        title: format!("{} ({})", env.name, if env.hard { "hard" } else { "soft" }),
        y_label: axis_label(env),
        lines,
    })
}

/// The initial and final curves of one frequency-domain or stability constraint on one
/// variant.
pub struct CurvePair {
    pub name: String,
    pub variant: String,
    pub initial: LtiCurve,
    pub last: LtiCurve,
}

/// The file name stem made from a user's `name`: ASCII letters, digits and `-` kept,
/// everything else `_`, so that the file lands in the output folder whatever the name.
/// Names are at most [`super::problem::MAX_NAME_BYTES`] long, so stems stay short.
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Gives out file names that differ: a stem seen before gets `-2`, `-3`, ... (two names
/// may map to the same stem).
#[derive(Default)]
struct FileNames(std::collections::HashSet<String>);

impl FileNames {
    /// `<prefix><stem of name>[-k].<extension>`, unique among those given out.
    fn next(&mut self, prefix: &str, name: &str, extension: &str) -> String {
        let stem = format!("{prefix}{}", file_stem(name));
        let mut candidate = format!("{stem}.{extension}");
        let mut k = 1;
        while !self.0.insert(candidate.clone()) {
            k += 1;
            candidate = format!("{stem}-{k}.{extension}");
        }
        candidate
    }
}

/// Writes `sigma_<constraint>_<variant>.svg` (H-infinity) and `poles_<...>.svg` (abscissa)
/// under the planned `files`, one per curve pair, in the same order.
fn write_curves(dir: &Path, curves: &[CurvePair], files: &[Option<String>]) -> Result<(), String> {
    for (pair, file) in curves.iter().zip(files) {
        let Some(file) = file else {
            continue;
        };
        let title = format!("{} [{}]", pair.name, pair.variant);
        match (&pair.initial, &pair.last) {
            (
                LtiCurve::Sigma {
                    frequencies: w0,
                    sigma: s0,
                    ..
                },
                LtiCurve::Sigma {
                    frequencies,
                    sigma,
                    band,
                    bound,
                    active,
                },
            ) => {
                let line =
                    |w: &[f64], s: &[f64]| w.iter().copied().zip(s.iter().copied()).collect::<Vec<_>>();
                let hi = if band.high.is_finite() {
                    band.high
                } else {
                    *frequencies.last().unwrap_or(&1.0)
                };
                let lo = if band.low > 0.0 { band.low } else { frequencies[0] };
                let plot = SigmaPlot {
                    title: format!(
                        "{title}: sigma_max(W T F) with bound {bound} on [{}, {}] rad/s",
                        band.low, band.high
                    ),
                    lines: vec![
                        ("final".into(), line(frequencies, sigma)),
                        ("initial".into(), line(w0, s0)),
                    ],
                    bound: vec![(lo, *bound), (hi, *bound)],
                    markers: active.clone(),
                };
                write_sigma_svg(&dir.join(file), &plot)?;
            }
            (LtiCurve::Poles { poles: p0, .. }, LtiCurve::Poles { poles, bound }) => {
                let pts = |p: &[faer::c64]| p.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>();
                write_poles_svg(
                    &dir.join(file),
                    &format!("{title}: closed-loop poles"),
                    &[("final".into(), pts(poles)), ("initial".into(), pts(p0))],
                    *bound,
                )?;
            }
            _ => {}
        }
    }
    Ok(())
}

/// Writes `result.json`, `history.csv`, `scenario_<name>.svg`, `convergence.svg`, the
/// frequency-domain plots and `report.html`, which shows them all.
pub fn write_all(
    dir: &Path,
    problem: &Problem,
    outcome: &Outcome<Point>,
    history: &[(Stage, Record)],
    result: &Value,
    curves: &[CurvePair],
) -> Result<(), ReportError> {
    let w = ReportError::Write;
    std::fs::create_dir_all(dir).map_err(|e| w(format!("{}: {e}", dir.display())))?;
    let text = serde_json::to_string_pretty(result).expect("a JSON value serializes");
    write_atomic(&dir.join("result.json"), text.as_bytes()).map_err(w)?;
    write_history(&dir.join("history.csv"), history)?;
    let files = ReportFiles::of(problem);
    for s in plotted_scenarios(&outcome.best) {
        let scenario = &problem.scenarios[s];
        let panels = scenario
            .envelopes
            .iter()
            .map(|e| envelope_panel(e, &outcome.initial.responses[s], &outcome.best.responses[s]))
            .collect::<Result<Vec<_>, _>>()
            .map_err(w)?;
        if !panels.is_empty() {
            write_svg(&dir.join(&files.scenarios[s]), &panels, "time (s)").map_err(w)?;
        }
    }
    if problem.scenarios.len() > MAX_SCENARIO_PLOTS {
        write_scenario_summary(&dir.join("scenarios.svg"), outcome).map_err(w)?;
    }
    // One line per stage, iterations counted across stages.
    let log = |v: f64| v.max(1e-16).log10();
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (k, (stage, r)) in history.iter().enumerate() {
        let name = format!(
            "max violation ({})",
            serde_json::to_value(stage)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default()
        );
        if lines.last().is_none_or(|l| l.0 != name) {
            lines.push((name.clone(), Vec::new()));
        }
        lines
            .last_mut()
            .expect("pushed")
            .1
            .push((k as f64, log(r.max_violation)));
    }
    let conv = Panel {
        title: "convergence".into(),
        y_label: "log10 of the largest violation".into(),
        lines,
    };
    write_svg(&dir.join("convergence.svg"), &[conv], "iteration (all stages)").map_err(w)?;
    write_curves(dir, curves, &files.curves).map_err(w)?;
    let plots: Vec<String> = (files.scenarios.iter().cloned())
        .chain(["scenarios.svg".to_owned()])
        .chain(files.curves.iter().flatten().cloned())
        .chain(["convergence.svg".to_owned()])
        .collect();
    let title = problem.path.file_name().map_or_else(
        || problem.path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    html::write_design_report(dir, &title, result, &plots).map_err(w)
}

/// The plot files a report of `problem` names after the problem's own names, unique in
/// the report folder: one per scenario, and one per frequency-domain constraint and
/// variant (in the order of the evaluator's curves) where that kind has a plot.
pub struct ReportFiles {
    pub scenarios: Vec<String>,
    pub curves: Vec<Option<String>>,
}

impl ReportFiles {
    pub fn of(problem: &Problem) -> Self {
        let mut names = FileNames::default();
        let scenarios = problem
            .scenarios
            .iter()
            .map(|s| names.next("scenario_", &s.name, "svg"))
            .collect();
        let mut curves = Vec::new();
        for k in &problem.lti {
            let prefix = match k.kind {
                LtiKind::Hinf(_) => Some("sigma_"),
                LtiKind::Abscissa => Some("poles_"),
                LtiKind::H2 | LtiKind::Variance => None,
            };
            for v in &k.variants {
                curves.push(prefix.map(|p| names.next(p, &format!("{}_{v}", k.name), "svg")));
            }
        }
        ReportFiles { scenarios, curves }
    }

    /// Every planned file name.
    pub fn all(&self) -> impl Iterator<Item = &String> {
        self.scenarios.iter().chain(self.curves.iter().flatten())
    }
}

/// Whether `name` is one plain file name that stays inside the folder it is joined to.
pub fn is_plain_file_name(name: &str) -> bool {
    let mut parts = Path::new(name).components();
    matches!(parts.next(), Some(std::path::Component::Normal(_)))
        && parts.next().is_none()
        && !name.contains('/')
        && name.len() <= 255
}

/// Most scenarios plotted one file each; a larger problem gets these (its worst at the
/// result) and `scenarios.svg`, the largest violation of every scenario in one plot.
pub const MAX_SCENARIO_PLOTS: usize = 50;

/// The worst violation of each scenario at `point` (envelope violations, signed).
fn scenario_violations(point: &Point) -> Vec<f64> {
    point
        .violations
        .iter()
        .map(|envs| envs.iter().map(|v| v.worst().0).fold(f64::NEG_INFINITY, f64::max))
        .collect()
}

/// The scenarios that get a plot of their own: all of them, or the
/// [`MAX_SCENARIO_PLOTS`] worst at `best`, in problem order.
fn plotted_scenarios(best: &Point) -> Vec<usize> {
    let n = best.violations.len();
    if n <= MAX_SCENARIO_PLOTS {
        return (0..n).collect();
    }
    let worst = scenario_violations(best);
    let mut order: Vec<usize> = (0..n).collect();
    order.select_nth_unstable_by(MAX_SCENARIO_PLOTS - 1, |&a, &b| worst[b].total_cmp(&worst[a]));
    let mut chosen = order[..MAX_SCENARIO_PLOTS].to_vec();
    chosen.sort_unstable();
    chosen
}

/// `scenarios.svg`: the largest envelope violation of each scenario, initial and final.
fn write_scenario_summary(path: &Path, outcome: &Outcome<Point>) -> Result<(), String> {
    let line = |p: &Point| {
        scenario_violations(p)
            .into_iter()
            .enumerate()
            .map(|(i, v)| ((i + 1) as f64, v))
            .collect::<Vec<_>>()
    };
    let panel = Panel {
        title: format!(
            "largest envelope violation of each of the {} scenarios",
            outcome.best.violations.len()
        ),
        y_label: "violation (negative: met with that margin)".into(),
        lines: vec![
            ("final".into(), line(&outcome.best)),
            ("initial".into(), line(&outcome.initial)),
        ],
    };
    write_svg(path, &[panel], "scenario (problem order)")
}

/// The constraint table printed by `fmusyn check`.
pub fn table(rows: &[ConstraintRow]) -> String {
    use std::fmt::Write;
    let width = rows.iter().map(|r| r.name.len()).max().unwrap_or(10).max(10);
    let mut s = format!(
        "{:<width$}  {:<8}  {:<4}  {:>13}  {:<36}  status\n",
        "constraint", "kind", "", "violation", "where"
    );
    for r in rows {
        let status = if r.value <= 0.0 { "met" } else { "VIOLATED" };
        let at = match (r.kind.as_str(), r.worst_time, r.measure, r.frequency) {
            (_, Some(t), _, _) => format!("worst at {t:.3} s"),
            ("hinf", _, Some(m), Some(w)) => format!("peak {m:.4} at {w:.4} rad/s"),
            ("abscissa", _, Some(m), w) => format!("alpha {m:.4} 1/s (pole im {:.3})", w.unwrap_or(0.0)),
            (kind, _, Some(m), _) => format!("{} {m:.5e}", if kind == "h2" { "norm" } else { "variance" }),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "{:<width$}  {:<8}  {:<4}  {:>13.5e}  {:<36}  {status}",
            r.name,
            r.kind,
            if r.hard { "hard" } else { "soft" },
            r.value,
            at
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_stay_in_the_folder_and_differ() {
        let mut names = FileNames::default();
        let evil = names.next("scenario_", "/../../../../tmp/evil", "svg");
        assert_eq!(evil, format!("scenario_{}tmp_evil.svg", "_".repeat(13)));
        assert!(is_plain_file_name(&evil));
        assert_eq!(names.next("scenario_", "a b", "svg"), "scenario_a_b.svg");
        assert_eq!(names.next("scenario_", "a/b", "svg"), "scenario_a_b-2.svg");
        assert_eq!(names.next("scenario_", "a_b", "svg"), "scenario_a_b-3.svg");
        assert!(is_plain_file_name(&names.next("", "..", "svg")));
        assert!(!is_plain_file_name("../x.svg") && !is_plain_file_name("a/b") && !is_plain_file_name(".."));
    }
}

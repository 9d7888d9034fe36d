//! `fmusyn`: the command-line front end. It parses arguments, calls the library, prints
//! one-line errors and maps them to exit codes.

/// `print!` onto fmusyn's own stdout, apart from the FMU's (see `cli::output`).
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::output::print(format_args!($($arg)*)) };
}

/// `println!` onto fmusyn's own stdout, apart from the FMU's (see `cli::output`).
macro_rules! outln {
    () => { out!("\n") };
    ($($arg:tt)*) => { $crate::cli::output::print(format_args!("{}\n", format_args!($($arg)*))) };
}

mod cli;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Parser, Subcommand};
use orchestrator::controller::Controller;
use orchestrator::drive::Drive;
use orchestrator::fmu::{Fmu, Kind, ModelDescription, ScalarVariable};
use orchestrator::linearize::linearize;
use orchestrator::model_exchange::{self, Method, TimeBase};
use orchestrator::plot::{Panel, write_svg};
use orchestrator::signal::Signal;
use orchestrator::simulate::{Interface, Setup};
use orchestrator::trajectory::Trajectory;
use orchestrator::variables::StartValue;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fmusyn",
    version,
    about = "Simulate, linearize and design controllers for FMI 2.0 FMUs",
    after_help = "Start with docs/tutorial.md; README.md maps every page of docs/."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Model name, capabilities, variables by causality and the default experiment.
    #[command(
        after_help = "Read next: docs/tutorial.md (your own FMU, step by step), docs/any-fmu.md (variable types, Model Exchange, events)"
    )]
    Info {
        /// FMI 2.0 FMU file.
        fmu: PathBuf,
    },
    /// Simulation, open loop or in closed loop with --controller.
    #[command(
        after_help = "Read next: docs/cli.md (every option, the CSV columns), docs/any-fmu.md (Model Exchange solvers, events)"
    )]
    Simulate {
        /// FMI 2.0 FMU file (Co-Simulation or Model Exchange).
        fmu: PathBuf,
        #[command(flatten)]
        experiment: ExperimentArgs,
        /// Input signals: CSV with a "time" column and one column per FMU input; Reals are
        /// interpolated linearly, other types hold the last sample (Strings as text).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Write the result as CSV ("time" first, quoted names).
        #[arg(long)]
        output: Option<PathBuf>,
        /// Closed loop: controller file (TOML), u = Ki * integral(r - z) + Kx * y.
        #[arg(long)]
        controller: Option<PathBuf>,
        /// Step reference on a regulated output, name=amplitude (overrides the controller file).
        #[arg(long = "reference", value_name = "NAME=VALUE", num_args = 1..)]
        references: Vec<StartValue>,
        /// Also record these variables (any causality and type), after the outputs.
        #[arg(long, value_delimiter = ',', value_name = "NAME,...")]
        record: Vec<String>,
        /// Write an SVG plot of the outputs (closed loop: of the regulated outputs).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Print the FMU's log messages (debug logging on).
        #[arg(long)]
        log: bool,
        /// Model Exchange: print the solver's step, evaluation and event counts to stderr.
        #[arg(long)]
        stats: bool,
        /// Model Exchange: also write a row just before and one just after every event,
        /// at its time, between the communication points.
        #[arg(long)]
        events: bool,
    },
    /// Linear model A, B, C, D at the initial operating point, through Model Exchange.
    #[command(
        after_help = "Read next: docs/cli.md, docs/frequency-domain.md (constraints on linearized loops)"
    )]
    Linearize {
        /// FMI 2.0 Model Exchange FMU file.
        fmu: PathBuf,
        /// Start values name=value applied before initialization.
        #[arg(long = "start-values", value_name = "NAME=VALUE", num_args = 1..)]
        start_values: Vec<StartValue>,
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Nonsmooth multi-scenario design of the controller gains and FMU parameters (problem file in TOML).
    #[command(
        after_help = "Read next: docs/tutorial.md (a first design), docs/problem-file.md (every table and key), docs/cli.md (the output files)"
    )]
    Design {
        /// Problem file.
        problem: PathBuf,
        /// Output directory: result.json, history.csv, plots, checkpoint.json.
        #[arg(long, default_value = "design-out")]
        out: PathBuf,
        #[command(flatten)]
        run: cli::RunArgs,
        /// Print result.json to stdout instead of the summary.
        #[arg(long)]
        json: bool,
        /// Continue the run checkpointed in --out (a worst-case run after its last
        /// finished round).
        #[arg(long)]
        resume: bool,
        /// With --resume: continue even if the problem file or the FMU changed since.
        #[arg(long, requires = "resume")]
        force: bool,
        /// Replace the bound of a frequency-domain or stability constraint.
        #[arg(long = "bound", value_name = "NAME=VALUE", value_parser = parse_bound)]
        bounds: Vec<(String, f64)>,
    },
    /// Designs over the grid of constraint bounds in the problem's [sweep], from several
    /// starts per cell; a table and a plot of the best objective per cell.
    #[command(
        after_help = "Read next: docs/truss.md (the [sweep] section and a sweep of the truss weight), docs/cli.md"
    )]
    Sweep {
        /// Problem file with a [sweep] section.
        problem: PathBuf,
        /// Output directory: sweep.json, sweep.csv, sweep.md, sweep.svg, cell-NN/.
        #[arg(long, default_value = "sweep-out")]
        out: PathBuf,
        #[command(flatten)]
        run: cli::RunArgs,
        /// Keep the designs an earlier sweep of the same problem file finished in --out.
        #[arg(long)]
        resume: bool,
    },
    /// Re-evaluate a design from scratch and print every constraint.
    #[command(after_help = "Read next: docs/cli.md (design, check and sweep), docs/problem-file.md")]
    Check {
        /// Problem file.
        problem: PathBuf,
        /// result.json of a design run (or any JSON with a "design" map).
        #[arg(long)]
        design: PathBuf,
        /// Replace the bound of a frequency-domain or stability constraint.
        #[arg(long = "bound", value_name = "NAME=VALUE", value_parser = parse_bound)]
        bounds: Vec<(String, f64)>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        isolation: cli::IsolationArgs,
    },
    /// Serves an isolated design run's FMU calls on stdin and stdout (started by --isolated).
    #[command(hide = true)]
    Worker,
    /// Plot columns of result CSV files, one panel per file, into an SVG.
    #[command(after_help = "Read next: docs/cli.md")]
    Plot {
        /// CSV files written by `fmusyn simulate`.
        #[arg(required = true)]
        csv: Vec<PathBuf>,
        /// Output SVG file.
        #[arg(long)]
        output: PathBuf,
        /// Columns to plot (default: all).
        #[arg(long, value_delimiter = ',')]
        columns: Vec<String>,
        /// Factor applied to every value, e.g. 57.29577951308232 for rad to deg.
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// Label of the vertical axis.
        #[arg(long, default_value = "")]
        y_label: String,
    },
}

/// The time grid, start values and interface of one simulation.
#[derive(clap::Args)]
struct ExperimentArgs {
    /// Start time, s.
    #[arg(long, default_value_t = 0.0)]
    start_time: f64,
    /// Stop time, s (default: the FMU's default experiment).
    #[arg(long)]
    stop_time: Option<f64>,
    /// Communication step, s (default: the FMU's default experiment, else the smallest
    /// of 1, 2 or 5 times a power of ten that gives at most 1,000 steps).
    #[arg(long)]
    step: Option<f64>,
    /// Start values name=value applied before initialization.
    #[arg(long = "start-values", value_name = "NAME=VALUE", num_args = 1..)]
    start_values: Vec<StartValue>,
    /// FMI interface: cs (the FMU's own solver) or me (fmusyn's ODE solver). Default:
    /// Co-Simulation where the FMU has it, else Model Exchange.
    #[arg(long, value_parser = parse_interface)]
    interface: Option<Kind>,
    /// Model Exchange: the ODE solver, bdf (stiff, the default), esdirk34 (stiff) or
    /// tsit45 (explicit, non-stiff).
    #[arg(long, default_value = "bdf")]
    solver: Method,
    /// Model Exchange: relative tolerance (default: the FMU's default experiment, else 1e-6).
    #[arg(long)]
    tolerance: Option<f64>,
    /// Model Exchange: how the controller and input signals act, sampled (held over each
    /// communication step, as with Co-Simulation; the default) or continuous (recomputed
    /// at every evaluation of the derivatives, controller states integrated with the plant).
    #[arg(long, default_value = "sampled")]
    time_base: TimeBase,
}

/// `cs` or `me`.
fn parse_interface(s: &str) -> std::result::Result<Kind, String> {
    match s {
        "cs" => Ok(Kind::CoSimulation),
        "me" => Ok(Kind::ModelExchange),
        _ => Err(format!("'{s}': expected cs or me")),
    }
}

impl ExperimentArgs {
    fn interface(&self, md: &ModelDescription, fmu: &Path) -> Result<Interface> {
        let mut options = model_exchange::Options::for_model(md, self.solver, self.tolerance)
            .map_err(|e| anyhow!("--tolerance: {e}"))?;
        options.time_base = self.time_base;
        let interface =
            Interface::choose(md, self.interface, options).map_err(|e| anyhow!("{}: {e}", fmu.display()))?;
        if interface == Interface::CoSimulation && self.time_base == TimeBase::Continuous {
            bail!(
                "{}: --time-base continuous needs Model Exchange (--interface me); a Co-Simulation FMU is sampled",
                fmu.display()
            );
        }
        Ok(interface)
    }

    fn setup(&self, md: &ModelDescription, fmu: &Path) -> Result<Setup> {
        let de = &md.default_experiment;
        let stop = self.stop_time.or(de.stop_time).ok_or_else(|| {
            anyhow!(
                "{}: no --stop-time given and no default experiment",
                fmu.display()
            )
        })?;
        let step = self
            .step
            .or(de.step_size)
            .unwrap_or_else(|| orchestrator::simulate::default_step(stop - self.start_time));
        Ok(Setup {
            start_time: self.start_time,
            stop_time: stop,
            step,
            start_values: self.start_values.clone(),
        })
    }
}

/// `NAME=VALUE`, split at the last `=` (constraint names may hold spaces).
fn parse_bound(s: &str) -> std::result::Result<(String, f64), String> {
    let (name, value) = s
        .rsplit_once('=')
        .ok_or_else(|| format!("'{s}': expected NAME=VALUE"))?;
    let v = value
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': '{value}' is not a number"))?;
    Ok((name.trim().to_owned(), v))
}

fn main() -> ExitCode {
    // Output piped into `head` and the like ends the process quietly, as other command-line
    // tools do, instead of a panic on the broken pipe.
    // SAFETY: restoring the default action of a signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    // A worker's stdout is its socket to the parent, which it keeps apart itself.
    if !matches!(cli.command, Command::Worker) {
        cli::output::separate();
        cli::signals::install();
    }
    let result = dispatch(cli.command);
    cli::output::flush();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("fmusyn: error: {}", chain.join(": "));
            ExitCode::FAILURE
        }
    }
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::Info { fmu } => info(&fmu),
        Command::Simulate {
            fmu,
            experiment,
            input,
            output,
            controller,
            references,
            record,
            plot,
            log,
            stats,
            events,
        } => simulate(
            &fmu,
            &experiment,
            SimulateOutputs {
                output: output.as_deref(),
                record: &record,
                plot: plot.as_deref(),
                log,
                stats,
                events,
            },
            input.as_deref(),
            controller.as_deref(),
            &references,
        ),
        Command::Design {
            problem,
            out,
            run,
            json,
            resume,
            bounds,
            force,
        } => run.with_backend(|backend| {
            cli::design::design(cli::design::DesignArgs {
                problem: &problem,
                out: &out,
                run: &run,
                json,
                resume,
                bounds: &bounds,
                force,
                backend,
            })
        }),
        Command::Sweep {
            problem,
            out,
            run,
            resume,
        } => run.with_backend(|backend| {
            cli::sweep::sweep(cli::sweep::SweepArgs {
                problem: &problem,
                out: &out,
                run: &run,
                resume,
                backend,
            })
        }),
        Command::Check {
            problem,
            design,
            bounds,
            json,
            isolation,
        } => cli::design::check(&problem, &design, &bounds, json, &isolation),
        Command::Worker => orchestrator::design::serve_stdio().map_err(|e| anyhow!(e)),
        Command::Linearize {
            fmu,
            start_values,
            json,
        } => lin(&fmu, start_values, json),
        Command::Plot {
            csv,
            output,
            columns,
            scale,
            y_label,
        } => plot_files(&csv, &output, &columns, scale, &y_label),
    }
}

fn info(path: &Path) -> Result<()> {
    let fmu = Fmu::open(path)?;
    let md = fmu.description();
    outln!("Model       {}", md.model_name);
    outln!("File        {}", path.display());
    outln!(
        "FMI         {}{}",
        md.fmi_version,
        md.generation_tool
            .as_ref()
            .map(|g| format!(", generated by {g}"))
            .unwrap_or_default()
    );
    if let Some(d) = md.description.as_ref().filter(|d| !d.is_empty()) {
        outln!("About       {d}");
    }
    let token = if md.fmi_version.trim().starts_with("3.") {
        "Token"
    } else {
        "GUID"
    };
    outln!("{token:<12}{}", md.guid);
    for (name, iface) in [
        ("Co-Simulation", &md.co_simulation),
        ("Model Exchange", &md.model_exchange),
    ] {
        if let Some(i) = iface {
            let mut flags: Vec<&str> = i
                .flags
                .iter()
                .filter(|(_, v)| **v)
                .map(|(k, _)| k.as_str())
                .collect();
            flags.sort_unstable();
            outln!("{name:<15}{} [{}]", i.model_identifier, flags.join(", "));
        }
    }
    outln!(
        "States      {} continuous, {} event indicators",
        md.derivatives.len(),
        md.number_of_event_indicators
    );
    let de = &md.default_experiment;
    let show = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v} s"));
    outln!(
        "Experiment  start {}, stop {}, step {}",
        show(de.start_time),
        show(de.stop_time),
        show(de.step_size)
    );
    for causality in [
        "parameter",
        "input",
        "output",
        "calculatedParameter",
        "independent",
    ] {
        let vars: Vec<&ScalarVariable> = md.by_causality(causality).collect();
        if vars.is_empty() {
            continue;
        }
        outln!("\n{} ({}):", causality_title(causality), vars.len());
        let width = vars.iter().map(|v| v.name.len()).max().unwrap_or(0);
        for v in vars {
            let range = match (v.min, v.max) {
                (None, None) => String::new(),
                (lo, hi) => format!(
                    " [{}, {}]",
                    lo.map_or("-inf".into(), |x| x.to_string()),
                    hi.map_or("inf".into(), |x| x.to_string())
                ),
            };
            let items = md.enumeration_items(v);
            let items = if items.is_empty() {
                String::new()
            } else {
                let list: Vec<String> = items.iter().map(|(n, i)| format!("{n}={i}")).collect();
                format!(" {{{}}}", list.join(", "))
            };
            outln!(
                "  {:<width$}  {:<11}  {:>12}  {:<8}{range}{items}  {}",
                v.name,
                type_name(v),
                v.start.as_deref().unwrap_or(""),
                v.unit.as_deref().unwrap_or(""),
                v.description.as_deref().unwrap_or("")
            );
        }
    }
    let locals = md.by_causality("local").count();
    if locals > 0 {
        outln!("\nLocals: {locals} (record them with simulate --record NAME,...)");
    }
    Ok(())
}

/// A variable's type as `info` shows it: `Real`, `Float32`, ..., `Enumeration` with its
/// declared type.
fn type_name(v: &ScalarVariable) -> String {
    use orchestrator::fmu::VarType;
    match (v.var_type, &v.declared_type) {
        (VarType::Enumeration, Some(t)) => format!("enum {t}"),
        _ => v.type_name().to_owned(),
    }
}

fn causality_title(c: &str) -> &str {
    match c {
        "parameter" => "Parameters",
        "input" => "Inputs",
        "output" => "Outputs",
        "calculatedParameter" => "Calculated parameters",
        _ => "Independent",
    }
}

/// What `fmusyn simulate` writes and prints.
struct SimulateOutputs<'a> {
    output: Option<&'a Path>,
    record: &'a [String],
    plot: Option<&'a Path>,
    log: bool,
    stats: bool,
    events: bool,
}

fn simulate(
    path: &Path,
    experiment: &ExperimentArgs,
    outputs: SimulateOutputs,
    input: Option<&Path>,
    controller: Option<&Path>,
    references: &[StartValue],
) -> Result<()> {
    let SimulateOutputs {
        output,
        record,
        plot,
        log,
        stats,
        events,
    } = outputs;
    let fmu = Fmu::open(path)?;
    let md = fmu.description();
    let setup = experiment.setup(md, path)?;
    let is_text = |name: &str| {
        md.variable(name)
            .is_some_and(|v| v.var_type == orchestrator::fmu::VarType::String)
    };
    let (input, text_input) = match input {
        Some(p) => {
            let (numbers, texts) = Trajectory::read_csv_with_texts(p, &is_text).map_err(|e| anyhow!(e))?;
            (
                Some(numbers),
                (!texts.names.is_empty()).then(|| std::sync::Arc::new(texts)),
            )
        }
        None => (None, None),
    };
    let controller = match controller {
        Some(c) => {
            let (ctrl, mut steps) = Controller::load(c).map_err(|e| anyhow!(e))?;
            for r in references {
                let v: f64 = r
                    .value
                    .parse()
                    .map_err(|_| anyhow!("reference {} = \"{}\" is not a number", r.name, r.value))?;
                steps[ctrl
                    .regulated_index(&r.name)
                    .map_err(|e| anyhow!("{}: {e}", c.display()))?] = v;
            }
            Some((ctrl, steps.into_iter().map(Signal::step).collect::<Vec<_>>()))
        }
        None if !references.is_empty() => bail!("--reference needs --controller"),
        None => None,
    };
    let interface = experiment.interface(md, path)?;
    let mut inst = fmu.instantiate(interface.kind(), "fmusyn")?;
    if log {
        inst.echo_log(true);
        inst.set_debug_logging(true)?;
    }
    let drive = Drive {
        inputs: input.as_ref().map(Drive::table_inputs).unwrap_or_default(),
        controller: controller.as_ref().map(|(c, r)| (c, r.clone())),
        text_inputs: text_input,
        record: record.to_vec(),
        record_events: events,
    };
    // Rows are written as they come, so that an FMU that ends the process, or a signal,
    // leaves every row computed before it.
    let mut names = orchestrator::simulate::column_names(md, &drive);
    names.extend(orchestrator::simulate::text_column_names(md, &drive));
    let rows = cli::rows::open(output, &names)?;
    let on_row = &mut |t, row: &[f64], texts: &[String]| rows.row(t, row, texts);
    let (traj, failure) = match orchestrator::simulate::simulate(
        &mut inst, md, &setup, &drive, &interface, true, on_row,
    ) {
        Ok((t, statistics)) => {
            if let (true, Some(s), Interface::ModelExchange(o)) = (stats, statistics, &interface) {
                eprintln!(
                    "fmusyn: Model Exchange ({:?}, tolerance {:e}): {} steps, {} derivative evaluations, {} events",
                    o.method, o.tolerance, s.steps, s.derivative_evaluations, s.events
                );
            }
            (t, None)
        }
        Err(f) => (f.partial, Some(f.error)),
    };
    rows.finish()?;
    if let Some(p) = plot {
        let columns = match &controller {
            Some((c, _)) => c.regulated.clone(),
            None => orchestrator::simulate::output_names(md),
        };
        let title = format!("{} ({})", md.model_name, path.display());
        write_svg(p, &[panel(&traj, &columns, 1.0, &title, "")?], "time (s)").map_err(|e| anyhow!(e))?;
    }
    drop(inst);
    if let (None, Some(&end)) = (&failure, traj.time.last())
        && end < setup.stop_time
    {
        eprintln!(
            "fmusyn: {}: the FMU ended the simulation at t = {end} (terminateSimulation)",
            path.display()
        );
    }
    if let Some(e) = failure {
        let kept = match (output, traj.time.last()) {
            (Some(out), Some(t)) => format!(" (results up to t = {t} written to {})", out.display()),
            (None, Some(t)) => format!(" (results up to t = {t} written)"),
            _ => String::new(),
        };
        bail!("{e}{kept}");
    }
    Ok(())
}

fn panel(traj: &Trajectory, columns: &[String], scale: f64, title: &str, y_label: &str) -> Result<Panel> {
    let lines = columns
        .iter()
        .map(|c| {
            let j = traj
                .index(c)
                .ok_or_else(|| anyhow!("no column '{c}' (columns: {})", traj.names.join(", ")))?;
            Ok((
                c.clone(),
                traj.time
                    .iter()
                    .copied()
                    .zip(traj.column(j).map(|v| v * scale))
                    .collect(),
            ))
        })
        .collect::<Result<_>>()?;
    Ok(Panel {
        title: title.to_owned(),
        y_label: y_label.to_owned(),
        lines,
    })
}

fn lin(path: &Path, start_values: Vec<StartValue>, json: bool) -> Result<()> {
    let fmu = Fmu::open(path)?;
    let setup = Setup {
        start_time: 0.0,
        stop_time: 1.0,
        step: 1.0,
        start_values,
    };
    let l = linearize(&fmu, &setup)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&l.to_json())?);
        return Ok(());
    }
    let table = |name: &str, m: &nalgebra::DMatrix<f64>, rows: &[String], cols: &[String]| {
        outln!(
            "{name} ({} x {}), rows {}, columns {}",
            m.nrows(),
            m.ncols(),
            rows.join(" "),
            cols.join(" ")
        );
        for r in m.row_iter() {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:>13.6e}")).collect();
            outln!("  {}", cells.join(" "));
        }
    };
    outln!("Operating point: x0 = {:?}, u0 = {:?}", l.x0, l.u0);
    table("A", &l.a, &l.states, &l.states);
    table("B", &l.b, &l.states, &l.inputs);
    table("C", &l.c, &l.outputs, &l.states);
    table("D", &l.d, &l.outputs, &l.inputs);
    Ok(())
}

fn plot_files(files: &[PathBuf], output: &Path, columns: &[String], scale: f64, y_label: &str) -> Result<()> {
    let panels = files
        .iter()
        .map(|f| {
            let traj = Trajectory::read_csv(f).map_err(|e| anyhow!(e))?;
            let cols = if columns.is_empty() {
                traj.names.clone()
            } else {
                columns.to_vec()
            };
            let title = f
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            panel(&traj, &cols, scale, &title, y_label).with_context(|| f.display().to_string())
        })
        .collect::<Result<Vec<_>>>()?;
    orchestrator::files::create_parent(output).map_err(|e| anyhow!("{}: {e}", output.display()))?;
    write_svg(output, &panels, "time (s)").map_err(|e| anyhow!(e))
}

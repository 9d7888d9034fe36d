//! The MPI runner (`--mpi`, cargo feature `mpi`). Rank 0 runs the design and writes every
//! file; ranks 1 and up run its work: FMU jobs, and whole runs of Algorithm 1 (a sweep's
//! cell designs, a worst-case search's local maximizations), which send back only their
//! outcome. Rank 0's [`dispatch`] hands each task of every batch to whichever rank is
//! free (tasks differ in cost, so the balance is dynamic) and routes each answer back to
//! its batch by position, so results come in task order and the design is the same bits
//! for any number of ranks. A stop at rank 0 reaches the runs on the ranks as an
//! interrupt, and each ends after its current iteration.
//!
//! Each rank opens the problem and the FMU itself ([`serve`]): the FMU is unpacked into
//! the rank's own temporary folder, and the jobs run on the rank's own instance pool, or
//! in isolated workers on the rank's node if the run is `--isolated`. A rank keeps one
//! problem open and opens another when a task of another problem comes (a design's
//! stages share one; each sweep cell and each worst-case search is one of its own, and
//! its whole runs are long beside the opening). The FMU is unpacked once per rank.
//!
//! Messages are postcard-encoded bytes: an [`Order`] from rank 0, a [`Reply`] back. MPI
//! itself is called from one thread only on every rank, its main thread (`Funneled`).

use super::in_process::{InProcess, check_names};
use super::isolated::{Isolation, Workers};
use super::job::{Done, Job, Runner};
use crate::design::eval::EvalError;
use crate::design::eval::evaluator::Evaluator;
use crate::design::eval::optimize::Optimized;
use crate::design::problem::Derived;
use crate::design::problem::Problem;
use crate::design::problem::derived::derive;
use crate::design::settings::Options;
use crate::design::solver::error::SolverError;
use crate::fmu::Fmu;
use crate::linearize::Linearization;
use crate::trajectory::Trajectory;
use mpi::topology::{Rank, SimpleCommunicator};
use mpi::traits::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::{HashMap, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender, TryRecvError};
use std::time::Duration;

/// What rank 0 tells another rank.
#[derive(Serialize, Deserialize)]
enum Order {
    /// The problem of the tasks that follow, and how the rank runs them. The rank
    /// derives the problem from its file's text, sets the options of rank 0's (which the
    /// command line may have changed), and checks that it has rank 0's problem.
    Open {
        problem: PathBuf,
        text: String,
        derived: Option<Derived>,
        options: Box<Options>,
        fingerprint: [u8; 32],
        isolation: Option<Isolation>,
    },
    /// One task of the open problem; the rank answers with its [`Reply`].
    Run(Task),
    /// End the run of Algorithm 1 in progress after its current iteration (ignored by a
    /// rank that has none).
    Interrupt,
    /// The run is over.
    Stop,
}

/// A unit of work for a rank.
#[derive(Clone, Serialize, Deserialize)]
enum Task {
    /// An FMU job.
    Job(Job),
    /// A whole new run of Algorithm 1 from `start` (every scenario on the linearization
    /// if `linear`).
    Optimize { start: Vec<f64>, linear: bool },
}

/// A task's result, as a rank sends it back.
#[derive(Serialize, Deserialize)]
enum Reply {
    Job(Result<Done, EvalError>),
    Optimized(Box<Result<Optimized, SolverError<EvalError>>>),
}

impl Task {
    /// The reply of this task when `error` keeps it from running.
    fn failed(&self, error: EvalError) -> Reply {
        match self {
            Task::Job(_) => Reply::Job(Err(error)),
            Task::Optimize { .. } => Reply::Optimized(Box::new(Err(SolverError::Function(error)))),
        }
    }
}

/// A problem as the ranks open it: its `Open` order, encoded, and a key that is the same
/// for the same order.
struct Context {
    key: [u8; 32],
    open: Vec<u8>,
}

/// A batch of tasks of one problem, and where their results go (with their positions).
struct Batch {
    context: Arc<Context>,
    tasks: Vec<Task>,
    results: Sender<(usize, Reply)>,
    /// Set when the runs of Algorithm 1 among the tasks are to end.
    interrupted: AtomicBool,
}

impl Batch {
    /// A batch of `tasks` of `context`, and the receiver of its results.
    fn new(context: Arc<Context>, tasks: Vec<Task>) -> (Arc<Self>, Receiver<(usize, Reply)>) {
        let (results, answers) = mpsc::channel();
        let batch = Batch {
            context,
            tasks,
            results,
            interrupted: AtomicBool::new(false),
        };
        (Arc::new(batch), answers)
    }
}

/// What the runners of a run send to the dispatcher.
enum Message {
    Batch(Arc<Batch>),
    /// The run is over: stop the ranks once the jobs in flight are answered.
    Done,
}

/// Rank 0's handle on the other ranks, shared by every runner of a run.
#[derive(Clone, Debug)]
pub struct Pool {
    to_dispatcher: Sender<Message>,
    /// Whether the ranks run the FMU in isolated workers.
    isolation: Option<Isolation>,
    /// One thread per serving rank, for callers that wait on one task per thread.
    threads: Arc<rayon::ThreadPool>,
}

/// The runner of one problem on the ranks of a [`Pool`].
pub struct Mpi {
    pool: Pool,
    context: Arc<Context>,
}

impl Pool {
    /// A pool on the `ranks` serving ranks that `dispatch` serves from `to_dispatcher`;
    /// the ranks run the FMU in isolated workers if `isolation` is given.
    fn new(to_dispatcher: Sender<Message>, isolation: Option<Isolation>, ranks: usize) -> Self {
        let threads = rayon::ThreadPoolBuilder::new()
            .num_threads(ranks.max(1))
            .thread_name(|i| format!("mpi-caller-{i}"))
            .build()
            .expect("threads to wait on the ranks");
        Pool {
            to_dispatcher,
            isolation,
            threads: Arc::new(threads),
        }
    }

    /// Runs `f` on one thread per serving rank, so that parallel iterators whose items
    /// each wait on one task keep every rank busy.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.threads.install(f)
    }

    /// A whole new run of Algorithm 1 on `problem` from `start`, on one rank; a `stop`
    /// is passed on to the rank, whose run ends after its current iteration.
    pub fn optimize(
        &self,
        problem: &Problem,
        start: &[f64],
        linear: bool,
        stop: &AtomicBool,
    ) -> Result<Optimized, SolverError<EvalError>> {
        let gone = |what| SolverError::Function(lost(what));
        let task = Task::Optimize {
            start: start.to_vec(),
            linear,
        };
        let (batch, answers) = Batch::new(self.runner(problem).context, vec![task]);
        if self.to_dispatcher.send(Message::Batch(batch.clone())).is_err() {
            return Err(gone("a design"));
        }
        loop {
            match answers.recv_timeout(Duration::from_millis(20)) {
                Ok((_, Reply::Optimized(outcome))) => return *outcome,
                Ok((_, Reply::Job(_))) => {
                    return Err(SolverError::Function(EvalError::Job(
                        "a job's result where a design was expected".into(),
                    )));
                }
                Err(RecvTimeoutError::Timeout) => {
                    if stop.load(Ordering::Relaxed) {
                        batch.interrupted.store(true, Ordering::Relaxed);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => return Err(gone("a design")),
            }
        }
    }

    /// The runner of `problem` (whose names the caller has checked against the FMU).
    pub fn runner(&self, problem: &Problem) -> Mpi {
        let open = encode(&Order::Open {
            problem: problem.path.clone(),
            text: problem.source.clone(),
            derived: problem.derived.clone(),
            options: Box::new(problem.options.clone()),
            fingerprint: fingerprint(problem),
            isolation: self.isolation.clone(),
        });
        Mpi {
            pool: self.clone(),
            context: Arc::new(Context {
                key: Sha256::digest(&open).into(),
                open,
            }),
        }
    }

    /// Tells the dispatcher that the run is over.
    pub fn finish(&self) {
        let _ = self.to_dispatcher.send(Message::Done);
    }
}

/// A digest of every value of `problem`, the same on every rank for the same problem.
fn fingerprint(problem: &Problem) -> [u8; 32] {
    Sha256::digest(format!("{problem:?}").as_bytes()).into()
}

fn encode(message: &impl Serialize) -> Vec<u8> {
    postcard::to_stdvec(message).expect("postcard encodes orders and answers")
}

fn lost(what: &str) -> EvalError {
    EvalError::Lost(format!("{what}: the MPI dispatcher has ended"))
}

impl Runner for Mpi {
    fn simulate(&self, scenario: usize, kappa: &[f64]) -> Result<Trajectory, EvalError> {
        let job = Job::Simulate {
            scenario,
            kappa: kappa.to_vec(),
        };
        self.run(&[job]).pop().expect("one result")?.trajectory()
    }

    fn linearize(&self, variant: &str, parameters: &[(String, f64)]) -> Result<Linearization, EvalError> {
        let job = Job::Linearize {
            variant: variant.to_owned(),
            parameters: parameters.to_vec(),
        };
        match self.run(&[job]).pop().expect("one result")? {
            Done::Linearization(l) => Ok(*l),
            Done::Trajectory(_) => Err(EvalError::Job(
                "a trajectory where a linearization was expected".into(),
            )),
        }
    }

    /// Every job of `jobs` on the ranks, with the results in job order.
    fn run(&self, jobs: &[Job]) -> Vec<Result<Done, EvalError>> {
        let tasks = jobs.iter().cloned().map(Task::Job).collect();
        let (batch, answers) = Batch::new(self.context.clone(), tasks);
        let mut out: Vec<Option<Result<Done, EvalError>>> = (0..jobs.len()).map(|_| None).collect();
        if self.pool.to_dispatcher.send(Message::Batch(batch)).is_ok() {
            for (i, reply) in answers.iter().take(jobs.len()) {
                out[i] = Some(match reply {
                    Reply::Job(done) => done,
                    Reply::Optimized(_) => Err(EvalError::Job(
                        "a design where a job's result was expected".into(),
                    )),
                });
            }
        }
        out.into_iter()
            .map(|r| r.unwrap_or_else(|| Err(lost("a job"))))
            .collect()
    }
}

/// The dispatcher's view of one rank.
#[derive(Default)]
struct RankState {
    /// The key of the problem the rank has open.
    open: Option<[u8; 32]>,
    /// The task it runs: its batch and position.
    running: Option<(Arc<Batch>, usize)>,
    /// Whether the rank was told to interrupt the run it has.
    interrupted: bool,
}

impl RankState {
    /// Whether the rank runs Algorithm 1 for a batch that is to end, and does not know.
    fn to_interrupt(&self) -> bool {
        let ending =
            (self.running.as_ref()).is_some_and(|(batch, _)| batch.interrupted.load(Ordering::Relaxed));
        !self.interrupted && self.optimizing() && ending
    }

    /// Whether the rank runs Algorithm 1.
    fn optimizing(&self) -> bool {
        (self.running.as_ref()).is_some_and(|(batch, i)| matches!(batch.tasks[*i], Task::Optimize { .. }))
    }
}

/// Rank 0's side: a [`Pool`] whose runners send their batches to the loop that runs
/// here, on the calling thread (the only one that calls MPI). `run` gets the pool and
/// does the design on another thread; when it returns, the ranks are stopped.
pub fn with_ranks<T: Send>(
    world: &SimpleCommunicator,
    isolation: Option<Isolation>,
    run: impl FnOnce(Pool) -> T + Send,
) -> T {
    let (to_dispatcher, messages) = mpsc::channel();
    let pool = Pool::new(to_dispatcher, isolation, world.size() as usize - 1);
    std::thread::scope(|scope| {
        let design = scope.spawn(|| {
            let out = run(pool.clone());
            pool.finish();
            out
        });
        dispatch(world, &messages);
        design
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}

/// Hands out the tasks of every batch on `messages` to the ranks, one task per free
/// rank, until [`Message::Done`] comes and every task in flight is answered; then stops
/// the ranks.
fn dispatch(world: &SimpleCommunicator, messages: &Receiver<Message>) {
    let size = world.size() as usize;
    let mut ranks: Vec<RankState> = (0..size).map(|_| RankState::default()).collect();
    let mut queue: VecDeque<(Arc<Batch>, usize)> = VecDeque::new();
    let mut done = false;
    let enqueue = |queue: &mut VecDeque<(Arc<Batch>, usize)>, done: &mut bool, m: Message| match m {
        Message::Batch(b) => queue.extend((0..b.tasks.len()).map(|i| (b.clone(), i))),
        Message::Done => *done = true,
    };
    loop {
        // Every free rank gets the next task, with its problem first if the rank has
        // another one open.
        for (r, state) in ranks.iter_mut().enumerate().skip(1) {
            if state.running.is_some() {
                continue;
            }
            let Some((batch, i)) = queue.pop_front() else {
                break;
            };
            let rank = world.process_at_rank(r as Rank);
            if state.open != Some(batch.context.key) {
                rank.send(&batch.context.open[..]);
                state.open = Some(batch.context.key);
            }
            rank.send(&encode(&Order::Run(batch.tasks[i].clone()))[..]);
            state.running = Some((batch, i));
            state.interrupted = false;
        }
        for (r, state) in ranks.iter_mut().enumerate().skip(1) {
            if state.to_interrupt() {
                world
                    .process_at_rank(r as Rank)
                    .send(&encode(&Order::Interrupt)[..]);
                state.interrupted = true;
            }
        }
        let busy = ranks.iter().any(|s| s.running.is_some());
        let free = ranks.iter().skip(1).any(|s| s.running.is_none());
        if !busy {
            if done && queue.is_empty() {
                break;
            }
            match messages.recv() {
                Ok(m) => enqueue(&mut queue, &mut done, m),
                Err(_) => done = true,
            }
            continue;
        }
        // With no rank free or no batch to come, only an answer can change anything,
        // unless a run on a rank may have to be interrupted. Runs of Algorithm 1 take
        // seconds, so while only they are out the loop looks less often.
        let optimizing = ranks.iter().filter(|s| s.optimizing()).count();
        let only_runs = ranks.iter().filter(|s| s.running.is_some()).count() == optimizing;
        let nap = Duration::from_micros(if only_runs { 500 } else { 20 });
        let answer = if (!free || done) && optimizing == 0 {
            Some(world.any_process().receive_vec::<u8>())
        } else if let Some(probed) = world.any_process().immediate_matched_probe() {
            Some(probed.matched_receive_vec::<u8>())
        } else {
            match messages.try_recv() {
                Ok(m) => enqueue(&mut queue, &mut done, m),
                Err(TryRecvError::Disconnected) => done = true,
                Err(TryRecvError::Empty) => std::thread::sleep(nap),
            }
            None
        };
        if let Some((bytes, status)) = answer {
            let r = status.source_rank() as usize;
            let Some((batch, i)) = ranks.get_mut(r).and_then(|s| s.running.take()) else {
                continue;
            };
            let reply = postcard::from_bytes::<Reply>(&bytes).unwrap_or_else(|e| {
                batch.tasks[i].failed(EvalError::Lost(format!(
                    "MPI rank {r}: an answer that does not decode ({e})"
                )))
            });
            let _ = batch.results.send((i, reply));
        }
    }
    for r in 1..size {
        world.process_at_rank(r as Rank).send(&encode(&Order::Stop)[..]);
    }
}

/// The side of ranks 1 and up: runs the tasks rank 0 sends until it says stop.
pub fn serve(world: &SimpleCommunicator) -> Result<(), EvalError> {
    let root = world.process_at_rank(0);
    let rank = world.rank();
    let receive = || -> Result<Order, EvalError> {
        let (bytes, _) = root.receive_vec::<u8>();
        postcard::from_bytes(&bytes)
            .map_err(|e| EvalError::Lost(format!("MPI rank {rank}: an order that does not decode ({e})")))
    };
    let mut fmus: HashMap<PathBuf, Fmu> = HashMap::new();
    let mut next = receive()?;
    loop {
        next = match next {
            Order::Stop => return Ok(()),
            Order::Interrupt => receive()?,
            Order::Run(task) => {
                let error = EvalError::Setup(format!("MPI rank {rank}: a task before its problem"));
                root.send(&encode(&task.failed(error))[..]);
                receive()?
            }
            Order::Open {
                problem,
                text,
                derived,
                options,
                fingerprint: expected,
                isolation,
            } => {
                let opened = Problem::from_text(&problem, &text)
                    .and_then(|p| match &derived {
                        Some(how) => derive(&p, how),
                        None => Ok(p),
                    })
                    .map_err(|e| EvalError::Setup(e.to_string()))
                    .and_then(|mut p| {
                        p.options = *options;
                        if fingerprint(&p) == expected {
                            Ok(p)
                        } else {
                            Err(EvalError::Setup(format!(
                                "MPI rank {rank}: {} opens here to another problem than on rank 0",
                                problem.display()
                            )))
                        }
                    });
                // Each FMU is unpacked once per rank, in the rank's own temporary folder.
                let opened = opened.and_then(|p| {
                    if !fmus.contains_key(&p.fmu) {
                        let fmu = Fmu::open(&p.fmu).map_err(|e| EvalError::Setup(e.to_string()))?;
                        fmus.insert(p.fmu.clone(), fmu);
                    }
                    Ok(p)
                });
                let opened = opened.map(|p| {
                    let fmu = &fmus[&p.fmu];
                    (p, fmu)
                });
                serve_problem(&root, &receive, opened, isolation)?
            }
        }
    }
}

/// Runs the tasks of one open problem (or answers each with the error that kept it from
/// opening) until an order of another kind comes, which it returns.
fn serve_problem(
    root: &mpi::topology::Process<'_>,
    receive: &dyn Fn() -> Result<Order, EvalError>,
    opened: Result<(Problem, &Fmu), EvalError>,
    isolation: Option<Isolation>,
) -> Result<Order, EvalError> {
    let (problem, fmu) = match opened {
        Ok(opened) => opened,
        Err(e) => return answer_all(root, receive, &e),
    };
    let runner: Result<Arc<dyn Runner + '_>, EvalError> = match isolation {
        None => InProcess::new(&problem, fmu).map(|r| Arc::new(r) as Arc<dyn Runner>),
        Some(isolation) => check_names(&problem, fmu)
            .map(|_| Arc::new(Workers::new(isolation, &problem, fmu)) as Arc<dyn Runner>),
    };
    let runner = match runner {
        Ok(r) => r,
        Err(e) => return answer_all(root, receive, &e),
    };
    loop {
        let reply = match receive()? {
            Order::Run(Task::Job(job)) => Reply::Job(runner.run_one(&job)),
            Order::Run(Task::Optimize { start, linear }) => {
                let ev = Evaluator::with_runner(&problem, fmu, linear, runner.clone());
                Reply::Optimized(Box::new(match ev {
                    Ok(ev) => optimize(root, &ev, &start)?,
                    Err(e) => Err(SolverError::Function(e)),
                }))
            }
            Order::Interrupt => continue,
            other => return Ok(other),
        };
        root.send(&encode(&reply)[..]);
    }
}

/// A whole run of Algorithm 1 on `ev` from `start`, on a thread of its own while this
/// one (the only one that calls MPI) waits for an interrupt from rank 0.
fn optimize(
    root: &mpi::topology::Process<'_>,
    ev: &Evaluator,
    start: &[f64],
) -> Result<Result<Optimized, SolverError<EvalError>>, EvalError> {
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let run = scope.spawn(|| Optimized::run(ev, start, &stop));
        while !run.is_finished() {
            let Some(probed) = root.immediate_matched_probe() else {
                std::thread::sleep(Duration::from_millis(1));
                continue;
            };
            let (bytes, _) = probed.matched_receive_vec::<u8>();
            match postcard::from_bytes::<Order>(&bytes) {
                Ok(Order::Interrupt) => stop.store(true, Ordering::Relaxed),
                _ => {
                    stop.store(true, Ordering::Relaxed);
                    let _ = run.join();
                    return Err(EvalError::Lost(
                        "MPI: an order other than an interrupt during a design".into(),
                    ));
                }
            }
        }
        Ok(run
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    })
}

/// Answers every task with `error` until an order of another kind comes.
fn answer_all(
    root: &mpi::topology::Process<'_>,
    receive: &dyn Fn() -> Result<Order, EvalError>,
    error: &EvalError,
) -> Result<Order, EvalError> {
    loop {
        match receive()? {
            Order::Run(task) => root.send(&encode(&task.failed(error.clone()))[..]),
            Order::Interrupt => {}
            other => return Ok(other),
        }
    }
}

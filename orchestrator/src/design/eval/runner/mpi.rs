//! The MPI runner (`--mpi`, cargo feature `mpi`). Rank 0 runs the design and writes every
//! file; ranks 1 and up run its FMU jobs. Rank 0's [`dispatch`] hands each job of every
//! batch to whichever rank is free (jobs differ in cost, so the balance is dynamic) and
//! routes each answer back to its batch by position, so results come in job order and
//! the design is the same bits for any number of ranks.
//!
//! Each rank opens the problem and the FMU itself ([`serve`]): the FMU is unpacked into
//! the rank's own temporary folder, and the jobs run on the rank's own instance pool, or
//! in isolated workers on the rank's node if the run is `--isolated`. A rank keeps one
//! problem open and opens another when a job of another problem comes (the problems of a
//! run are few: its stages share one, a sweep's cells differ only in bounds no job reads,
//! a worst-case search derives one per round).
//!
//! Messages are postcard-encoded bytes: an [`Order`] from rank 0, a job's result back.
//! MPI itself is called from one thread only, rank 0's main thread (`Funneled`).

use super::in_process::{InProcess, check_names};
use super::isolated::{Isolation, Workers};
use super::job::{Done, Job, Runner};
use crate::design::eval::EvalError;
use crate::design::problem::Problem;
use crate::design::problem::derived::derive;
use crate::design::problem::worst_case::Derived;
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
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::time::Duration;

/// What rank 0 tells another rank.
#[derive(Serialize, Deserialize)]
enum Order {
    /// The problem of the jobs that follow, and how the rank runs them.
    Open {
        problem: PathBuf,
        text: String,
        derived: Option<Derived>,
        isolation: Option<Isolation>,
    },
    /// One job of the open problem; the rank answers with its result.
    Run(Job),
    /// The run is over.
    Stop,
}

/// A job's result, as a rank sends it back.
type Answer = Result<Done, EvalError>;

/// A problem as the ranks open it: its `Open` order, encoded, and a key that is the same
/// for the same order.
struct Context {
    key: [u8; 32],
    open: Vec<u8>,
}

/// A batch of jobs of one problem, and where their results go (with their positions).
struct Batch {
    context: Arc<Context>,
    jobs: Vec<Job>,
    results: Sender<(usize, Answer)>,
}

/// What the runners of a run send to the dispatcher.
enum Message {
    Batch(Batch),
    /// The run is over: stop the ranks once the jobs in flight are answered.
    Done,
}

/// Rank 0's handle on the other ranks, shared by every runner of a run.
#[derive(Clone, Debug)]
pub struct Pool {
    to_dispatcher: Sender<Message>,
    /// Whether the ranks run the FMU in isolated workers.
    isolation: Option<Isolation>,
}

/// The runner of one problem on the ranks of a [`Pool`].
pub struct Mpi {
    pool: Pool,
    context: Arc<Context>,
}

impl Pool {
    /// A pool on the ranks that `dispatch` serves from `to_dispatcher`; the ranks run
    /// the FMU in isolated workers if `isolation` is given.
    fn new(to_dispatcher: Sender<Message>, isolation: Option<Isolation>) -> Self {
        Pool {
            to_dispatcher,
            isolation,
        }
    }

    /// The runner of `problem` (whose names the caller has checked against the FMU).
    pub fn runner(&self, problem: &Problem) -> Mpi {
        let open = encode(&Order::Open {
            problem: problem.path.clone(),
            text: problem.source.clone(),
            derived: problem.derived.clone(),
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
        let (results, answers) = mpsc::channel();
        let batch = Batch {
            context: self.context.clone(),
            jobs: jobs.to_vec(),
            results,
        };
        let mut out: Vec<Option<Answer>> = (0..jobs.len()).map(|_| None).collect();
        if self.pool.to_dispatcher.send(Message::Batch(batch)).is_ok() {
            for (i, answer) in answers.iter().take(jobs.len()) {
                out[i] = Some(answer);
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
    /// The job it runs: its batch and position.
    running: Option<(Arc<Batch>, usize)>,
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
    let pool = Pool::new(to_dispatcher, isolation);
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

/// Hands out the jobs of every batch on `messages` to the ranks, one job per free rank,
/// until [`Message::Done`] comes and every job in flight is answered; then stops the
/// ranks.
fn dispatch(world: &SimpleCommunicator, messages: &Receiver<Message>) {
    let size = world.size() as usize;
    let mut ranks: Vec<RankState> = (0..size).map(|_| RankState::default()).collect();
    let mut queue: VecDeque<(Arc<Batch>, usize)> = VecDeque::new();
    let mut done = false;
    let enqueue = |queue: &mut VecDeque<(Arc<Batch>, usize)>, done: &mut bool, m: Message| match m {
        Message::Batch(b) => {
            let b = Arc::new(b);
            queue.extend((0..b.jobs.len()).map(|i| (b.clone(), i)));
        }
        Message::Done => *done = true,
    };
    loop {
        // Every free rank gets the next job, with its problem first if the rank has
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
            rank.send(&encode(&Order::Run(batch.jobs[i].clone()))[..]);
            state.running = Some((batch, i));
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
        // With no rank free or no batch to come, only an answer can change anything.
        let answer = if !free || done {
            Some(world.any_process().receive_vec::<u8>())
        } else if let Some(probed) = world.any_process().immediate_matched_probe() {
            Some(probed.matched_receive_vec::<u8>())
        } else {
            match messages.try_recv() {
                Ok(m) => enqueue(&mut queue, &mut done, m),
                Err(TryRecvError::Disconnected) => done = true,
                Err(TryRecvError::Empty) => std::thread::sleep(Duration::from_micros(20)),
            }
            None
        };
        if let Some((bytes, status)) = answer {
            let r = status.source_rank() as usize;
            let Some((batch, i)) = ranks.get_mut(r).and_then(|s| s.running.take()) else {
                continue;
            };
            let result = postcard::from_bytes::<Answer>(&bytes).unwrap_or_else(|e| {
                Err(EvalError::Lost(format!(
                    "MPI rank {r}: an answer that does not decode ({e})"
                )))
            });
            let _ = batch.results.send((i, result));
        }
    }
    for r in 1..size {
        world.process_at_rank(r as Rank).send(&encode(&Order::Stop)[..]);
    }
}

/// The side of ranks 1 and up: runs the jobs rank 0 sends until it says stop.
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
            Order::Run(_) => {
                root.send(
                    &encode(&Answer::Err(EvalError::Setup(format!(
                        "MPI rank {rank}: a job before its problem"
                    ))))[..],
                );
                receive()?
            }
            Order::Open {
                problem,
                text,
                derived,
                isolation,
            } => {
                let opened = Problem::from_text(&problem, &text)
                    .and_then(|p| match &derived {
                        Some(how) => derive(&p, how),
                        None => Ok(p),
                    })
                    .map_err(|e| EvalError::Setup(e.to_string()));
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

/// Runs the jobs of one open problem (or answers each with the error that kept it from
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
    let runner: Result<Box<dyn Runner + '_>, EvalError> = match isolation {
        None => InProcess::new(&problem, fmu).map(|r| Box::new(r) as Box<dyn Runner>),
        Some(isolation) => check_names(&problem, fmu)
            .map(|_| Box::new(Workers::new(isolation, &problem, fmu)) as Box<dyn Runner>),
    };
    let runner = match runner {
        Ok(r) => r,
        Err(e) => return answer_all(root, receive, &e),
    };
    loop {
        match receive()? {
            Order::Run(job) => root.send(&encode(&runner.run_one(&job))[..]),
            other => return Ok(other),
        }
    }
}

/// Answers every job with `error` until an order of another kind comes.
fn answer_all(
    root: &mpi::topology::Process<'_>,
    receive: &dyn Fn() -> Result<Order, EvalError>,
    error: &EvalError,
) -> Result<Order, EvalError> {
    loop {
        match receive()? {
            Order::Run(_) => root.send(&encode(&Answer::Err(error.clone()))[..]),
            other => return Ok(other),
        }
    }
}

//! Isolated evaluation: every FMU call of a design run made in worker processes, so that an
//! FMU that dies from a signal kills its worker and not the run, and one that never returns
//! is killed after a timeout. The run sees either as a failed evaluation.
//!
//! Each worker is the `fmusyn worker` program (any program that calls [`serve_stdio`])
//! talking over a Unix socket on its stdin and stdout: frames of a little-endian `u32`
//! length and a postcard-encoded [`Request`] or [`Reply`]. Numbers travel as their bits,
//! so isolated and in-process runs give the same results. The first request is `Hello`
//! with the problem file's path and text, how the problem run derives from it (the
//! worst-case search's problems), and the parent's unpacked FMU directory (a worker
//! that crashes leaves no files behind); the worker then answers one request at a time,
//! ignores SIGINT (the parent decides when a run ends) and exits when the socket closes
//! or its parent is gone.

use super::in_process::InProcess;
use super::job::{Done, Job, Runner};
use crate::design::eval::EvalError;
use crate::design::problem::Derived;
use crate::design::problem::Problem;
use crate::design::problem::derived::derive;
use crate::fmu::Fmu;
use crate::linearize::Linearization;
use crate::trajectory::Trajectory;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::io::{self, Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::net::UnixStream;
use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// How isolated workers are started and how long they may take.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Isolation {
    /// The worker program (`fmusyn`) and its arguments (`worker`).
    pub program: PathBuf,
    pub args: Vec<String>,
    /// Longest wait for one simulation or linearization; `None` waits for ever.
    pub timeout: Option<Duration>,
}

/// Largest frame accepted (a trajectory of a few million samples).
const MAX_FRAME: usize = 1 << 30;

#[derive(Serialize, Deserialize)]
enum Request {
    Hello {
        problem: PathBuf,
        text: String,
        /// How the problem run derives from the file's, if it does.
        derived: Option<Derived>,
        unpacked: PathBuf,
    },
    Simulate {
        scenario: usize,
        kappa: Vec<f64>,
    },
    Linearize {
        variant: String,
        parameters: Vec<(String, f64)>,
    },
}

#[derive(Serialize, Deserialize)]
enum Reply {
    Ready,
    Trajectory(Trajectory),
    Linearization(Box<Linearization>),
    Error(EvalError),
}

fn write_frame(w: &mut impl Write, message: &impl Serialize) -> io::Result<()> {
    let bytes = postcard::to_stdvec(message).map_err(io::Error::other)?;
    let mut frame = Vec::with_capacity(4 + bytes.len());
    frame.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    frame.extend_from_slice(&bytes);
    w.write_all(&frame)?;
    w.flush()
}

/// The next frame, or `None` at a clean end of the stream.
fn read_frame<T: DeserializeOwned>(r: &mut impl Read) -> io::Result<Option<T>> {
    let mut len = [0u8; 4];
    match r.read_exact(&mut len) {
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        other => other?,
    }
    let len = u32::from_le_bytes(len) as usize;
    if len > MAX_FRAME {
        return Err(io::Error::other(format!("a frame of {len} bytes")));
    }
    let mut bytes = vec![0u8; len];
    r.read_exact(&mut bytes)?;
    postcard::from_bytes(&bytes).map(Some).map_err(io::Error::other)
}

/// Why a worker was lost.
enum Lost {
    TimedOut(Duration),
    Ended(String),
}

/// One worker process.
struct Worker {
    child: Child,
    socket: UnixStream,
}

impl Worker {
    fn spawn(isolation: &Isolation) -> io::Result<Worker> {
        let (ours, theirs) = UnixStream::pair()?;
        let input = OwnedFd::from(theirs.try_clone()?);
        let child = Command::new(&isolation.program)
            .args(&isolation.args)
            .stdin(Stdio::from(input))
            .stdout(Stdio::from(OwnedFd::from(theirs)))
            .stderr(Stdio::inherit())
            .spawn()?;
        ours.set_read_timeout(isolation.timeout)?;
        Ok(Worker { child, socket: ours })
    }

    /// Sends `request` and waits for the reply; a worker that does not answer is killed.
    fn exchange(&mut self, request: &Request, timeout: Option<Duration>) -> Result<Reply, Lost> {
        // A worker that died makes the write fail (sockets never raise SIGPIPE here) or
        // the read end at once.
        let sent = write_frame(&mut self.socket, request);
        match sent.and_then(|()| read_frame::<Reply>(&mut self.socket)) {
            Ok(Some(reply)) => Ok(reply),
            Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {
                self.end();
                Err(Lost::TimedOut(timeout.unwrap_or_default()))
            }
            Ok(None) | Err(_) => Err(Lost::Ended(self.end())),
        }
    }

    /// Kills the worker (if it still runs) and says how it ended.
    fn end(&mut self) -> String {
        let _ = self.child.kill();
        match self.child.wait() {
            Ok(status) => match (status.signal(), status.code()) {
                (Some(signal), _) => format!("died from signal {signal} ({})", signal_name(signal)),
                (None, Some(code)) => format!("exited with status {code}"),
                (None, None) => "ended".to_owned(),
            },
            Err(e) => format!("could not be waited for ({e})"),
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the socket ends an idle worker, which then frees its FMU instances;
        // one that has not ended after 100 ms is killed.
        let _ = self.socket.shutdown(std::net::Shutdown::Both);
        for _ in 0..100 {
            if !matches!(self.child.try_wait(), Ok(None)) {
                return;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        self.end();
    }
}

fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGBUS => "SIGBUS",
        libc::SIGABRT => "SIGABRT",
        libc::SIGFPE => "SIGFPE",
        libc::SIGILL => "SIGILL",
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        _ => "signal",
    }
}

/// A pool of worker processes for one problem, shared by the threads of a run: the
/// isolated [`Runner`].
pub struct Workers {
    isolation: Isolation,
    hello: Request,
    /// The scenarios' names, for messages.
    scenarios: Vec<String>,
    idle: Mutex<Vec<Worker>>,
    started: AtomicUsize,
    lost: AtomicUsize,
}

impl Workers {
    /// Workers for `problem` on `fmu`; none runs before the first request.
    pub fn new(isolation: Isolation, problem: &Problem, fmu: &Fmu) -> Self {
        Workers {
            isolation,
            hello: Request::Hello {
                problem: problem.path.clone(),
                text: problem.source.clone(),
                derived: problem.derived.clone(),
                unpacked: fmu.unpacked().to_path_buf(),
            },
            scenarios: problem.scenarios.iter().map(|s| s.name.clone()).collect(),
            idle: Mutex::new(Vec::new()),
            started: AtomicUsize::new(0),
            lost: AtomicUsize::new(0),
        }
    }

    /// Workers started and workers lost (crashed or killed after the timeout) so far.
    pub fn counts(&self) -> (usize, usize) {
        (
            self.started.load(Ordering::Relaxed),
            self.lost.load(Ordering::Relaxed),
        )
    }

    /// An idle worker, or a new one that has read the problem.
    fn take(&self) -> Result<Worker, Failed> {
        if let Some(w) = self.idle.lock().unwrap_or_else(|e| e.into_inner()).pop() {
            return Ok(w);
        }
        let program = self.isolation.program.display();
        let lost = |m: String| Failed::Lost(EvalError::Lost(m));
        let mut w = Worker::spawn(&self.isolation)
            .map_err(|e| Failed::Lost(EvalError::Setup(format!("starting the worker {program}: {e}"))))?;
        self.started.fetch_add(1, Ordering::Relaxed);
        match w.exchange(&self.hello, self.isolation.timeout) {
            Ok(Reply::Ready) => Ok(w),
            Ok(Reply::Error(e)) => Err(Failed::Lost(e)),
            Ok(_) => Err(lost(format!("the worker {program} answered out of turn"))),
            Err(how) => Err(lost(format!("starting a worker: {}", self.describe(how)))),
        }
    }

    fn describe(&self, lost: Lost) -> String {
        self.lost.fetch_add(1, Ordering::Relaxed);
        match lost {
            Lost::TimedOut(t) => format!(
                "no answer from the FMU within {} s (a step that never returns?); its worker process was killed",
                t.as_secs_f64()
            ),
            Lost::Ended(how) => format!("the FMU's worker process {how}"),
        }
    }

    /// One request on a worker; a lost worker is dropped, a healthy one goes back.
    fn call(&self, request: &Request) -> Result<Reply, Failed> {
        let mut w = self.take()?;
        match w.exchange(request, self.isolation.timeout) {
            Ok(Reply::Error(e)) => {
                self.idle.lock().unwrap_or_else(|e| e.into_inner()).push(w);
                Err(Failed::Answered(e))
            }
            Ok(reply) => {
                self.idle.lock().unwrap_or_else(|e| e.into_inner()).push(w);
                Ok(reply)
            }
            Err(how) => Err(Failed::Lost(EvalError::Lost(self.describe(how)))),
        }
    }
}

/// How a request on a worker failed.
enum Failed {
    /// The worker's own error, which names what failed.
    Answered(EvalError),
    /// No worker could start, or the worker was lost: the error says how, not in which job.
    Lost(EvalError),
}

impl Runner for Workers {
    /// The closed-loop response of scenario `scenario` with design `kappa`.
    fn simulate(&self, scenario: usize, kappa: &[f64]) -> Result<Trajectory, EvalError> {
        let name = self.scenarios.get(scenario).map_or("?", String::as_str);
        let request = Request::Simulate {
            scenario,
            kappa: kappa.to_vec(),
        };
        match self.call(&request) {
            Ok(Reply::Trajectory(t)) => Ok(t),
            Ok(_) => Err(EvalError::Lost(format!(
                "scenario '{name}': the worker answered out of turn"
            ))),
            Err(Failed::Answered(e)) => Err(e),
            Err(Failed::Lost(e)) => Err(e.about(&format!("scenario '{name}'"))),
        }
    }

    /// The linearization of `variant` with the designed `parameters`.
    fn linearize(&self, variant: &str, parameters: &[(String, f64)]) -> Result<Linearization, EvalError> {
        let request = Request::Linearize {
            variant: variant.to_owned(),
            parameters: parameters.to_vec(),
        };
        match self.call(&request) {
            Ok(Reply::Linearization(l)) => Ok(*l),
            Ok(_) => Err(EvalError::Lost(format!(
                "linearizing variant '{variant}': the worker answered out of turn"
            ))),
            Err(Failed::Answered(e)) => Err(e),
            Err(Failed::Lost(e)) => Err(e.about(&format!("linearizing variant '{variant}'"))),
        }
    }

    fn workers(&self) -> Option<(usize, usize)> {
        Some(self.counts())
    }
}

/// The worker's side: answers requests on `input` and `output` until the stream ends.
pub fn serve(mut input: impl Read, mut output: impl Write) -> Result<(), EvalError> {
    let io = |e: io::Error| EvalError::Lost(format!("worker: {e}"));
    let Some(Request::Hello {
        problem,
        text,
        derived,
        unpacked,
    }) = read_frame(&mut input).map_err(io)?
    else {
        return Err(EvalError::Setup("worker: the first request must be Hello".into()));
    };
    let opened = Problem::from_text(&problem, &text)
        .and_then(|p| match &derived {
            Some(how) => derive(&p, how),
            None => Ok(p),
        })
        .map_err(|e| EvalError::Setup(e.to_string()))
        .and_then(|p| {
            let fmu = Fmu::open_unpacked(&p.fmu, &unpacked).map_err(|e| EvalError::Setup(e.to_string()))?;
            Ok((p, fmu))
        });
    let (problem, fmu) = match opened {
        Ok(x) => x,
        Err(e) => return write_frame(&mut output, &Reply::Error(e)).map_err(io),
    };
    let runner = match InProcess::new(&problem, &fmu) {
        Ok(runner) => runner,
        Err(e) => return write_frame(&mut output, &Reply::Error(e)).map_err(io),
    };
    write_frame(&mut output, &Reply::Ready).map_err(io)?;
    while let Some(request) = read_frame::<Request>(&mut input).map_err(io)? {
        let job = match request {
            Request::Simulate { scenario, .. } if scenario >= problem.scenarios.len() => {
                Err(EvalError::Setup(format!("worker: no scenario {scenario}")))
            }
            Request::Simulate { scenario, kappa } => Ok(Job::Simulate { scenario, kappa }),
            Request::Linearize { variant, parameters } => Ok(Job::Linearize { variant, parameters }),
            Request::Hello { .. } => Err(EvalError::Setup("worker: Hello twice".into())),
        };
        let reply = match job.and_then(|job| runner.run_one(&job)) {
            Ok(Done::Trajectory(t)) => Reply::Trajectory(t),
            Ok(Done::Linearization(l)) => Reply::Linearization(l),
            Err(e) => Reply::Error(e),
        };
        write_frame(&mut output, &reply).map_err(io)?;
    }
    Ok(())
}

/// [`serve`] on stdin and stdout, with the FMU's own writes to stdout sent to stderr and
/// SIGINT ignored: the body of `fmusyn worker`.
pub fn serve_stdio() -> Result<(), EvalError> {
    exit_with_parent();
    // SAFETY: dup and dup2 on the standard descriptors, which are open; the duplicates are
    // owned by the files made from them and nothing else uses them. SIG_IGN is a valid
    // disposition.
    let (input, output) = unsafe {
        libc::signal(libc::SIGINT, libc::SIG_IGN);
        let input = libc::dup(0);
        let output = libc::dup(1);
        if input < 0 || output < 0 || libc::dup2(2, 1) < 0 {
            return Err(EvalError::Setup(format!(
                "worker: {}",
                io::Error::last_os_error()
            )));
        }
        (
            std::fs::File::from_raw_fd(input),
            std::fs::File::from_raw_fd(output),
        )
    };
    serve(io::BufReader::new(input), output)
}

/// Ends this worker as soon as its parent is gone, even while the FMU is busy in a call
/// that never returns (an idle worker also ends when the socket closes). A watchdog
/// thread notices that the process was handed to another parent. `PR_SET_PDEATHSIG` is
/// not used: it fires when the parent's spawning *thread* ends, and the threads of a
/// run's pool may end before the run does.
fn exit_with_parent() {
    // SAFETY: getppid has no preconditions.
    let parent = unsafe { libc::getppid() };
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(50));
            // SAFETY: as above; _exit ends the process without touching the FMU's state.
            if unsafe { libc::getppid() } != parent {
                unsafe { libc::_exit(1) }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_round_trip_and_bad_frames_are_errors() {
        let t = Trajectory {
            names: vec!["y".into()],
            time: vec![0.0, 0.1],
            values: vec![f64::MIN_POSITIVE, -0.0],
        };
        let mut bytes = Vec::new();
        write_frame(&mut bytes, &Reply::Trajectory(t.clone())).unwrap();
        match read_frame::<Reply>(&mut bytes.as_slice()).unwrap() {
            Some(Reply::Trajectory(back)) => {
                assert_eq!(back, t);
                assert!(back.values[1].is_sign_negative(), "bits, not values");
            }
            _ => panic!("not the trajectory"),
        }
        assert!(
            read_frame::<Reply>(&mut &b""[..]).unwrap().is_none(),
            "a clean end"
        );
        assert!(
            read_frame::<Reply>(&mut &bytes[..bytes.len() - 1]).is_err(),
            "cut short"
        );
        assert!(
            read_frame::<Reply>(&mut &b"\xff\xff\xff\x7f"[..]).is_err(),
            "too long"
        );
        assert!(
            read_frame::<Reply>(&mut &b"\x01\x00\x00\x00\x09"[..]).is_err(),
            "no such variant"
        );
    }
}

//! The CSV rows of `fmusyn simulate`, written as the simulation makes them, to a file or
//! to fmusyn's stdout. The writer is registered as the command's rescue, so that the
//! rows computed before an FMU ends the process, or before a signal, are flushed.

use super::output;
use anyhow::{Result, anyhow};
use orchestrator::fmu::foreign;
use orchestrator::trajectory::{write_csv_header, write_csv_row};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

type Sink = Arc<Mutex<BufWriter<Box<dyn Write + Send>>>>;

/// The open CSV output of one simulation.
pub struct Rows {
    sink: Sink,
    path: Option<PathBuf>,
    /// The first write error, reported by [`Rows::finish`].
    error: Mutex<Option<std::io::Error>>,
}

/// Opens `path` (stdout if `None`) and writes the header of `names` (the numeric
/// columns, then the text ones).
pub fn open(path: Option<&Path>, names: &[String]) -> Result<Rows> {
    let err = |e: std::io::Error| match path {
        Some(p) => anyhow!("{}: {e}", p.display()),
        None => anyhow!("stdout: {e}"),
    };
    let target: Box<dyn Write + Send> = match path {
        Some(p) => {
            orchestrator::files::create_parent(p).map_err(err)?;
            Box::new(std::fs::File::create(p).map_err(err)?)
        }
        None => Box::new(output::Stdout),
    };
    let mut w = BufWriter::new(target);
    write_csv_header(&mut w, names).map_err(err)?;
    let sink: Sink = Arc::new(Mutex::new(w));
    let rescue = sink.clone();
    foreign::set_rescue(move || {
        if let Ok(mut w) = rescue.try_lock() {
            let _ = w.flush();
        }
        output::flush();
    });
    Ok(Rows {
        sink,
        path: path.map(Path::to_path_buf),
        error: Mutex::new(None),
    })
}

impl Rows {
    /// Appends one row, numbers then texts (a write error shows at [`Rows::finish`]).
    pub fn row(&self, time: f64, values: &[f64], texts: &[String]) {
        let mut w = self.sink.lock().unwrap_or_else(|e| e.into_inner());
        if let Err(e) = write_csv_row(&mut *w, time, values, texts) {
            self.error
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert(e);
        }
    }

    /// Flushes the rows and ends the rescue.
    pub fn finish(self) -> Result<()> {
        foreign::clear_rescue();
        let flushed = self.sink.lock().unwrap_or_else(|e| e.into_inner()).flush();
        let first = self.error.into_inner().unwrap_or_else(|e| e.into_inner());
        first.map_or(flushed, Err).map_err(|e| match &self.path {
            Some(p) => anyhow!("{}: {e}", p.display()),
            None => anyhow!("stdout: {e}"),
        })
    }
}

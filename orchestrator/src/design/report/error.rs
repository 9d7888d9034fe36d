//! Why a report could not be written or a design file read. Each error displays as one
//! line that names the file.

/// What went wrong with a file of a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file of the report (or a plot it shows) cannot be written or read back.
    #[error("{0}")]
    Write(String),
    /// A design file (`--design`, a `result.json`) cannot be read or holds no design of
    /// the problem.
    #[error("{0}")]
    Design(String),
}

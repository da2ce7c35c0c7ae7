//! The one error type of the file jobs: what failed, named so that a caller can map it (the
//! Python bindings raise the same exceptions as for the core and the readers).

use std::path::PathBuf;

/// Why a job did not finish. The output written before the failure stays behind as whole
/// lines (the writer only ever writes whole rows).
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// Reading the input or writing the output failed: the file, the 1-based line and a hint
    /// are in the reader's or writer's error.
    #[error(transparent)]
    Io(#[from] schuler_io::Error),
    /// The navigator refused a sample (or its parameters could not be formed) on this line of
    /// the input file.
    #[error("{}: line {line}: {error}", .path.display())]
    Nav {
        /// The input file.
        path: PathBuf,
        /// 1-based line of the input file (comments and header counted).
        line: usize,
        /// What the core found.
        error: schuler::Error,
    },
    /// The job's set-up was refused by the core before any sample was read: the navigator's
    /// configuration, the compensation, the route, the ESG reference readout.
    #[error(transparent)]
    Setup(schuler::Error),
    /// An option of the job is unusable (an empty or ragged series, an unknown name); `arg`
    /// names the option.
    #[error("{arg}: {message}")]
    BadOption {
        /// The option at fault (`"altitude"`, `"esg"`, `"rate_model"`...).
        arg: &'static str,
        /// What is wrong and what to do.
        message: String,
    },
    /// No initial state was given and the input file's header has none (only PSINS files
    /// carry one).
    #[error("{}: the file has no initial state; give one (--init)", .path.display())]
    NoInitialState {
        /// The input file.
        path: PathBuf,
    },
    /// The input file holds no sample after the initial time, so nothing was navigated.
    #[error(
        "{}: no sample after the initial time {t0} s ({skipped} samples at or before it)",
        .path.display()
    )]
    NoSample {
        /// The input file.
        path: PathBuf,
        /// The initial time \[s\].
        t0: f64,
        /// Samples at or before `t0`.
        skipped: usize,
    },
    /// The smoother's temporary files failed (the disk is full, the file changed under the
    /// run), or the smoother refused an epoch.
    #[error(transparent)]
    Epochs(#[from] crate::EpochFileError),
    /// The progress callback asked to stop (Ctrl-C); the rows navigated before are written.
    #[error("stopped by the caller")]
    Stopped,
}

impl PipelineError {
    /// An unusable option `arg`.
    pub fn bad_option(arg: &'static str, message: impl Into<String>) -> Self {
        PipelineError::BadOption {
            arg,
            message: message.into(),
        }
    }
}

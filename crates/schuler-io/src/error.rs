//! The error type of the I/O layer, and the warnings a reader collects.
//!
//! Every variant that comes from a file names the file and the **row**: the 1-based line
//! number of the (decompressed) file, counting comment and header lines, so that an editor's
//! "go to line" lands on it. Every variant also carries a `hint`: what to do about it. The
//! readers never drop a bad row silently: a row is either read, or the read fails with an
//! error naming it, or (for gaps in time) a [`Warning`] names it.

use std::fmt;
use std::path::{Path, PathBuf};

/// Result type of the I/O layer.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong when reading or writing a file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system could not open, read or write the file (or a gzip stream is
    /// corrupt).
    #[error("{}: {source}; {hint}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
        /// What to do.
        hint: &'static str,
    },
    /// A row that cannot be read: a field that is not a number, the wrong number of fields,
    /// bytes that are not text.
    #[error("{} line {row}: {message}; {hint}", .path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file.
        row: usize,
        /// What is wrong.
        message: String,
        /// What to do.
        hint: String,
    },
    /// A header that does not match the format: unknown, missing or repeated columns, a PSINS
    /// header row out of range, missing pulse quanta.
    #[error("{} line {row}: {message}; {hint}", .path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file (of the header row, or where it was expected).
        row: usize,
        /// What is wrong.
        message: String,
        /// What to do.
        hint: String,
    },
    /// A sample that is NaN or infinite.
    #[error("{} line {row}: {column} is not finite ({value}); {hint}", .path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file.
        row: usize,
        /// Name of the column.
        column: String,
        /// The value read.
        value: f64,
        /// What to do.
        hint: &'static str,
    },
    /// Time that goes backwards or repeats.
    #[error("{} line {row}: {message}; {hint}", .path.display())]
    Time {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file (the later of the two samples).
        row: usize,
        /// What is wrong.
        message: String,
        /// What to do.
        hint: &'static str,
    },
    /// Samples whose magnitudes contradict their declared kind (rates read as increments or
    /// the reverse).
    #[error("{} line {row}: {message}; {hint}", .path.display())]
    Kind {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file (the header row, or the first sample for formats without
        /// one).
        row: usize,
        /// What is wrong.
        message: String,
        /// What to do.
        hint: String,
    },
    /// The format could not be recognised (for [`crate::ImuFormat::Auto`]) or the file has no
    /// samples.
    #[error("{}: {message}; {hint}", .path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
        /// What to do.
        hint: String,
    },
    /// A name (axis convention, file format) that is not known.
    #[error("{what} {name:?} {hint}")]
    UnknownName {
        /// What kind of name (`"axis convention"`, `"IMU format"`).
        what: &'static str,
        /// The name given.
        name: String,
        /// Why it is refused and the names accepted (a phrase that follows the name: "is not
        /// known: use ...").
        hint: String,
    },
    /// Data handed to a writer that cannot be written as asked (mismatched lengths, wrong
    /// number of extra columns).
    #[error("{arg}: {message}")]
    Invalid {
        /// Name of the argument.
        arg: &'static str,
        /// What is wrong and what to do.
        message: String,
    },
}

impl Error {
    /// The 1-based line of the file at fault, if the error has one.
    pub fn row(&self) -> Option<usize> {
        match self {
            Error::Syntax { row, .. }
            | Error::Header { row, .. }
            | Error::NonFinite { row, .. }
            | Error::Time { row, .. }
            | Error::Kind { row, .. } => Some(*row),
            _ => None,
        }
    }

    /// The file at fault, if the error has one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Error::Io { path, .. }
            | Error::Syntax { path, .. }
            | Error::Header { path, .. }
            | Error::NonFinite { path, .. }
            | Error::Time { path, .. }
            | Error::Kind { path, .. }
            | Error::Format { path, .. } => Some(path),
            Error::UnknownName { .. } | Error::Invalid { .. } => None,
        }
    }

    /// What to do about the error, in words.
    pub fn hint(&self) -> &str {
        match self {
            Error::Io { hint, .. } | Error::NonFinite { hint, .. } | Error::Time { hint, .. } => {
                hint
            }
            Error::Syntax { hint, .. }
            | Error::Header { hint, .. }
            | Error::Kind { hint, .. }
            | Error::Format { hint, .. }
            | Error::UnknownName { hint, .. } => hint,
            Error::Invalid { message, .. } => message,
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        let hint = match source.kind() {
            std::io::ErrorKind::NotFound => "check the path",
            std::io::ErrorKind::PermissionDenied => "check the file's permissions",
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => {
                "the gzip stream is corrupt or truncated: decompress it with gzip -t to check"
            }
            std::io::ErrorKind::UnexpectedEof => {
                "the file ends early (a truncated gzip file?): check it with gzip -t"
            }
            _ => "check the file and the disk",
        };
        Error::Io {
            path: path.to_path_buf(),
            source,
            hint,
        }
    }
}

/// Something a reader found suspicious but could read: a gap in time, a row that looks odd.
///
/// Warnings are collected in [`crate::ImuRecords::warnings`], or handed out by
/// [`crate::ImuReader::take_warnings`] as they are found; the caller decides whether to print
/// them, log them or refuse the data.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// 1-based line of the file.
    pub row: usize,
    /// What was found and what to do.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.row, self.message)
    }
}

//! The smoother's epochs on disk: the forward pass appends each
//! [`SmootherEpoch`] to a temporary file, the backward pass
//! ([`schuler::integration::smoother::smooth`]) reads them back from the last, a block of
//! epochs per read, so that memory stays flat whatever the recording's length. The file is
//! removed when the store is dropped, whether the run ended well or not.
//!
//! The layout, its size per epoch and the reads are in the crate docs
//! ("The smoother's epochs on disk").

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{SMatrix, SVector};
use schuler::integration::smoother::{EpochSource, SmootherEpoch};

/// The first 8 bytes of an epoch file.
pub const EPOCH_FILE_MAGIC: [u8; 8] = *b"SCHEPOCH";
/// The version of the layout described in the crate docs.
pub const EPOCH_FILE_VERSION: u32 = 1;
/// Bytes of the header: magic, version, number of states.
pub const EPOCH_HEADER_BYTES: u64 = 16;
/// How much the reader reads at once \[bytes\] (at least one epoch).
pub const READ_BYTES: usize = 1 << 20;

/// The size of one epoch of `n` states in the file \[bytes\]: `8 (1 + 3 n + n (n + 1) + n²)`.
pub const fn epoch_bytes(n: usize) -> usize {
    8 * (1 + 3 * n + n * (n + 1) + n * n)
}

/// Why the epoch store failed.
#[derive(Debug, thiserror::Error)]
pub enum EpochFileError {
    /// Creating, writing or reading the file failed.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The epoch file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not what the store wrote: truncated, foreign, or of another version or
    /// number of states.
    #[error("{}: at byte {offset}: {reason}", .path.display())]
    Format {
        /// The epoch file.
        path: PathBuf,
        /// Where the file departs from the layout \[bytes from its start\].
        offset: u64,
        /// What was found there.
        reason: String,
    },
    /// The smoother refused an epoch (the core's error names the epoch and its time).
    #[error(transparent)]
    Smoother(#[from] schuler::Error),
}

/// A path removed when dropped (the temporary file).
#[derive(Debug)]
pub(crate) struct TempPath(pub(crate) PathBuf);

impl Drop for TempPath {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Distinguishes the stores of one process.
static NEXT_STORE: AtomicU64 = AtomicU64::new(0);

/// A new file `schuler-<what>-<pid>-<n>.bin` in `dir` that did not exist before, open for
/// reading and writing, removed when the path is dropped.
pub(crate) fn create_temp(dir: &Path, what: &str) -> Result<(TempPath, File), EpochFileError> {
    let mut attempts = 0;
    loop {
        let n = NEXT_STORE.fetch_add(1, Ordering::Relaxed);
        let path = dir.join(format!("schuler-{what}-{}-{n}.bin", std::process::id()));
        match OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(file) => return Ok((TempPath(path), file)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempts < 100 => {
                attempts += 1;
            }
            Err(source) => return Err(EpochFileError::Io { path, source }),
        }
    }
}

/// The forward pass's side: epochs appended to a new temporary file. See the [crate
/// docs](crate#the-smoothers-epochs-on-disk) for the layout.
#[derive(Debug)]
pub struct EpochStore<const N: usize> {
    file: BufWriter<File>,
    len: usize,
    // Declared last: the file is closed before it is removed.
    path: TempPath,
}

impl<const N: usize> EpochStore<N> {
    /// A new store in the system's temporary directory ([`std::env::temp_dir`]).
    pub fn create() -> Result<Self, EpochFileError> {
        Self::create_in(&std::env::temp_dir())
    }

    /// A new store in the directory `dir` (say, beside the output, when the temporary
    /// directory is small or held in memory): a file `schuler-epochs-<pid>-<n>.bin` that did
    /// not exist before.
    pub fn create_in(dir: &Path) -> Result<Self, EpochFileError> {
        let (path, file) = create_temp(dir, "epochs")?;
        let mut store = EpochStore {
            file: BufWriter::new(file),
            len: 0,
            path,
        };
        let states = u32::try_from(N).unwrap_or(u32::MAX);
        let mut header = [0u8; EPOCH_HEADER_BYTES as usize];
        header[..8].copy_from_slice(&EPOCH_FILE_MAGIC);
        header[8..12].copy_from_slice(&EPOCH_FILE_VERSION.to_le_bytes());
        header[12..].copy_from_slice(&states.to_le_bytes());
        store.write(&header)?;
        Ok(store)
    }

    /// The file's path (removed when the store, or what it became, is dropped).
    pub fn path(&self) -> &Path {
        &self.path.0
    }

    /// Epochs appended so far.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no epoch was appended.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), EpochFileError> {
        (self.file.write_all(bytes)).map_err(|source| EpochFileError::Io {
            path: self.path.0.clone(),
            source,
        })
    }

    fn write_values<'a>(
        &mut self,
        values: impl IntoIterator<Item = &'a f64>,
    ) -> Result<(), EpochFileError> {
        for v in values {
            self.write(&v.to_le_bytes())?;
        }
        Ok(())
    }

    fn write_upper(&mut self, p: &SMatrix<f64, N, N>) -> Result<(), EpochFileError> {
        for i in 0..N {
            for j in i..N {
                let (a, b) = (p[(i, j)], p[(j, i)]);
                let v = if a == b { a } else { 0.5 * (a + b) };
                self.write(&v.to_le_bytes())?;
            }
        }
        Ok(())
    }

    /// Append the next epoch (through a buffer: nothing is allocated).
    pub fn append(&mut self, epoch: &SmootherEpoch<N>) -> Result<(), EpochFileError> {
        self.write(&epoch.t.to_le_bytes())?;
        self.write_values(epoch.x_prior.iter())?;
        self.write_upper(&epoch.p_prior)?;
        self.write_values(epoch.x_post.iter())?;
        self.write_upper(&epoch.p_post)?;
        self.write_values(epoch.correction.iter())?;
        self.write_values(epoch.phi.iter())?;
        self.len += 1;
        Ok(())
    }

    /// Write out what the buffer holds.
    pub fn flush(&mut self) -> Result<(), EpochFileError> {
        (self.file.flush()).map_err(|source| EpochFileError::Io {
            path: self.path.0.clone(),
            source,
        })
    }

    /// The backward pass's side: the file flushed, its header and length checked, ready to be
    /// read by [`schuler::integration::smoother::smooth`]. A file that is not what was written
    /// is an [`EpochFileError::Format`] naming the byte where it departs (and the file is
    /// removed, as on every drop).
    pub fn into_epochs(mut self) -> Result<StoredEpochs<N>, EpochFileError> {
        self.flush()?;
        let EpochStore { file, len, path } = self;
        let file = file.into_parts().0;
        let mut epochs = StoredEpochs {
            file,
            buffer: Vec::new(),
            first: 0,
            count: 0,
            len,
            per_read: (READ_BYTES / epoch_bytes(N)).max(1),
            path,
            states: PhantomData,
        };
        epochs.check()?;
        epochs.buffer = vec![0; epochs.per_read * epoch_bytes(N)];
        Ok(epochs)
    }
}

/// The epochs of an [`EpochStore`], read back a block at a time (an [`EpochSource`] for the
/// smoother). Made for reading backwards; random access works.
#[derive(Debug)]
pub struct StoredEpochs<const N: usize> {
    file: File,
    /// `per_read` epochs' bytes; `count` of them, from the epoch `first`, are loaded.
    buffer: Vec<u8>,
    first: usize,
    count: usize,
    len: usize,
    per_read: usize,
    path: TempPath,
    states: PhantomData<[(); N]>,
}

impl<const N: usize> StoredEpochs<N> {
    /// The file's path (removed on drop).
    pub fn path(&self) -> &Path {
        &self.path.0
    }

    /// Epochs read from the file at once (`READ_BYTES / epoch_bytes(N)`, at least 1).
    pub fn epochs_per_read(&self) -> usize {
        self.per_read
    }

    fn io(&self, source: std::io::Error) -> EpochFileError {
        EpochFileError::Io {
            path: self.path.0.clone(),
            source,
        }
    }

    fn format(&self, offset: u64, reason: impl Into<String>) -> EpochFileError {
        EpochFileError::Format {
            path: self.path.0.clone(),
            offset,
            reason: reason.into(),
        }
    }

    /// The header and the length against the layout and the epochs written.
    fn check(&mut self) -> Result<(), EpochFileError> {
        let bytes = self.file.metadata().map_err(|e| self.io(e))?.len();
        let mut header = [0u8; EPOCH_HEADER_BYTES as usize];
        let got = read_up_to(&mut self.file, 0, &mut header).map_err(|e| self.io(e))?;
        if got < header.len() {
            return Err(self.format(
                got as u64,
                format!("the file ends inside its {EPOCH_HEADER_BYTES}-byte header"),
            ));
        }
        if header[..8] != EPOCH_FILE_MAGIC {
            return Err(self.format(0, "not an epoch file of schuler (no SCHEPOCH magic)"));
        }
        let word = |at: usize| {
            u32::from_le_bytes([header[at], header[at + 1], header[at + 2], header[at + 3]])
        };
        if word(8) != EPOCH_FILE_VERSION {
            let reason = format!("format version {}, expected {EPOCH_FILE_VERSION}", word(8));
            return Err(self.format(8, reason));
        }
        if word(12) as usize != N {
            return Err(self.format(12, format!("epochs of {} states, expected {N}", word(12))));
        }
        let size = epoch_bytes(N) as u64;
        let whole = bytes.saturating_sub(EPOCH_HEADER_BYTES) / size;
        let end = EPOCH_HEADER_BYTES + whole * size;
        if end != bytes {
            let reason = format!(
                "epoch {whole} is cut short: {} of its {size} bytes",
                bytes - end
            );
            return Err(self.format(end, reason));
        }
        if whole != self.len as u64 {
            let written = self.len;
            let reason = format!("the file ends after {whole} epochs; {written} were written");
            return Err(self.format(end, reason));
        }
        Ok(())
    }

    /// Load the block that holds `index`: the `per_read` epochs ending at it (the first read,
    /// and reading backwards), or starting at it (reading forwards).
    fn load(&mut self, index: usize) -> Result<(), EpochFileError> {
        let first = if self.count == 0 || index < self.first {
            (index + 1).saturating_sub(self.per_read)
        } else {
            index
        };
        let count = self.per_read.min(self.len - first);
        let size = epoch_bytes(N);
        let offset = EPOCH_HEADER_BYTES + (first * size) as u64;
        let bytes = &mut self.buffer[..count * size];
        let got = read_up_to(&mut self.file, offset, bytes).map_err(|e| self.io(e))?;
        if got < count * size {
            let at = offset + got as u64;
            return Err(self.format(at, "the file ends here: it changed after it was written"));
        }
        (self.first, self.count) = (first, count);
        Ok(())
    }
}

/// Read into `bytes` from `offset` until it is full or the file ends; the bytes read.
pub(crate) fn read_up_to(file: &mut File, offset: u64, bytes: &mut [u8]) -> std::io::Result<usize> {
    file.seek(SeekFrom::Start(offset))?;
    let mut got = 0;
    while got < bytes.len() {
        match file.read(&mut bytes[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// The f64 values of `bytes` in order (NaN once they run out, which the layout rules out).
struct Values<'a>(std::slice::ChunksExact<'a, u8>);

impl Values<'_> {
    fn next(&mut self) -> f64 {
        self.0.next().map_or(f64::NAN, |c| {
            f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
        })
    }

    fn vector<const N: usize>(&mut self) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.next())
    }

    fn upper<const N: usize>(&mut self) -> SMatrix<f64, N, N> {
        let mut p = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            for j in i..N {
                let v = self.next();
                (p[(i, j)], p[(j, i)]) = (v, v);
            }
        }
        p
    }
}

impl<const N: usize> EpochSource<N> for StoredEpochs<N> {
    type Error = EpochFileError;

    fn len(&self) -> usize {
        self.len
    }

    fn read(&mut self, index: usize) -> Result<SmootherEpoch<N>, EpochFileError> {
        if index >= self.len {
            let reason = format!("epoch {index} asked for; the file holds {}", self.len);
            let end = EPOCH_HEADER_BYTES + (self.len * epoch_bytes(N)) as u64;
            return Err(self.format(end, reason));
        }
        if !(self.first..self.first + self.count).contains(&index) {
            self.load(index)?;
        }
        let size = epoch_bytes(N);
        let at = (index - self.first) * size;
        let mut values = Values(self.buffer[at..at + size].chunks_exact(8));
        // The fields in the order written (a struct expression evaluates them in source
        // order); phi column by column, as nalgebra stores it and as `append` wrote it.
        Ok(SmootherEpoch {
            t: values.next(),
            x_prior: values.vector(),
            p_prior: values.upper(),
            x_post: values.vector(),
            p_post: values.upper(),
            correction: values.vector(),
            phi: SMatrix::from_iterator(std::iter::repeat_with(|| values.next()).take(N * N)),
        })
    }
}

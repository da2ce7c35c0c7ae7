//! Rows of a fixed number of `f64`s in a temporary file, appended in order and read back from
//! the last, a block at a time: what the smoother's backward pass of `integrate` needs besides
//! the epochs (each output row's pre-feedback nominal, then the smoothed rows, which come out
//! last first and go to the CSV first first). Memory is one read block ([`READ_BYTES`])
//! whatever the number of rows. Little-endian, no header; the file is removed when the
//! [`RowFile`] or [`BackwardRows`] is dropped.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::epochs::{create_temp, read_up_to, TempPath};
use crate::{EpochFileError, READ_BYTES};

/// The writing side: rows of `width` values appended to a new temporary file.
#[derive(Debug)]
pub(crate) struct RowFile {
    file: BufWriter<File>,
    width: usize,
    len: usize,
    // Declared last: the file is closed before it is removed.
    path: TempPath,
}

impl RowFile {
    /// A new file `schuler-<what>-<pid>-<n>.bin` in `dir` for rows of `width` values.
    pub(crate) fn create_in(dir: &Path, what: &str, width: usize) -> Result<Self, EpochFileError> {
        let (path, file) = create_temp(dir, what)?;
        Ok(RowFile {
            file: BufWriter::new(file),
            width: width.max(1),
            len: 0,
            path,
        })
    }

    fn io(&self, source: std::io::Error) -> EpochFileError {
        EpochFileError::Io {
            path: self.path.0.clone(),
            source,
        }
    }

    /// Append whole rows: `values` holds a multiple of the width, row after row.
    pub(crate) fn append(&mut self, values: &[f64]) -> Result<(), EpochFileError> {
        if !values.len().is_multiple_of(self.width) {
            let reason = format!("{} values for rows of {}", values.len(), self.width);
            return Err(EpochFileError::Format {
                path: self.path.0.clone(),
                offset: (self.len * self.width * 8) as u64,
                reason,
            });
        }
        for v in values {
            if let Err(e) = self.file.write_all(&v.to_le_bytes()) {
                return Err(self.io(e));
            }
        }
        self.len += values.len() / self.width;
        Ok(())
    }

    /// Rows appended so far.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// The reading side, from the last row: the file flushed and its length checked.
    pub(crate) fn into_backward(mut self) -> Result<BackwardRows, EpochFileError> {
        if let Err(e) = self.file.flush() {
            return Err(self.io(e));
        }
        let RowFile {
            file,
            width,
            len,
            path,
        } = self;
        let file = file.into_parts().0;
        let bytes = match file.metadata() {
            Ok(m) => m.len(),
            Err(source) => {
                return Err(EpochFileError::Io {
                    path: path.0.clone(),
                    source,
                })
            }
        };
        let expected = (len * width * 8) as u64;
        if bytes != expected {
            return Err(EpochFileError::Format {
                path: path.0.clone(),
                offset: bytes.min(expected),
                reason: format!("{bytes} bytes for {len} rows of {width} values"),
            });
        }
        let per_read = (READ_BYTES / (8 * width)).max(1);
        Ok(BackwardRows {
            file,
            buffer: vec![0; per_read * width * 8],
            loaded: 0,
            width,
            remaining: len,
            path,
        })
    }
}

/// The rows of a [`RowFile`], last first.
#[derive(Debug)]
pub(crate) struct BackwardRows {
    file: File,
    buffer: Vec<u8>,
    /// Rows of the buffer not handed out yet (the first `loaded` of it).
    loaded: usize,
    width: usize,
    /// Rows of the file before those of the buffer.
    remaining: usize,
    path: TempPath,
}

impl BackwardRows {
    /// The previous row into `row` (its width), or `false` after the first row.
    pub(crate) fn next_back(&mut self, row: &mut [f64]) -> Result<bool, EpochFileError> {
        if self.loaded == 0 {
            if self.remaining == 0 {
                return Ok(false);
            }
            let per_read = self.buffer.len() / (8 * self.width);
            let count = per_read.min(self.remaining);
            let first = self.remaining - count;
            let size = self.width * 8;
            let offset = (first * size) as u64;
            let bytes = &mut self.buffer[..count * size];
            let got =
                read_up_to(&mut self.file, offset, bytes).map_err(|source| EpochFileError::Io {
                    path: self.path.0.clone(),
                    source,
                })?;
            if got < count * size {
                return Err(EpochFileError::Format {
                    path: self.path.0.clone(),
                    offset: offset + got as u64,
                    reason: "the file ends here: it changed after it was written".into(),
                });
            }
            (self.loaded, self.remaining) = (count, first);
        }
        self.loaded -= 1;
        let at = self.loaded * self.width * 8;
        let bytes = &self.buffer[at..at + self.width * 8];
        for (v, c) in row.iter_mut().zip(bytes.chunks_exact(8)) {
            *v = f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
        }
        Ok(true)
    }
}

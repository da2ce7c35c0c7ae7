//! The `navigate` job: an IMU file in, the navigation CSV out ([`navigate_file`]).

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use schuler::navigation::{Compensation, NavConfig, NavState, Navigator, RateModel};
use schuler_io::{ImuReader, NavWriter, ReadOptions};

use crate::columns::{state_of_row, Parameters, FLAGS_COLUMN};
use crate::flags::{check_block, stream_checker, FlagStage};
use crate::series::{Aiding, AidingCursor};
use crate::stage::{ImuInput, Increments, NavOutput, NavStage};
use crate::threads::run_threads;
use crate::{PipelineError, RunSummary};

/// Rows per block unless a job says otherwise.
pub const DEFAULT_BLOCK_ROWS: usize = 65_536;

/// Everything a `navigate` run needs, as plain values (SI and radians; the file formats are
/// [`schuler_io`]'s).
#[derive(Debug, Clone, PartialEq)]
pub struct NavigateJob {
    /// The IMU file (any format [`schuler_io::ImuReader`] reads, gzip or not).
    pub imu: PathBuf,
    /// The navigation CSV to write (replaced if it exists).
    pub output: PathBuf,
    /// How to read `imu`. Pulse quanta stored in the compensation's calibration override
    /// these (they are the instrument's).
    pub read: ReadOptions,
    /// How rate samples become increments (unused for increments and counts).
    pub rate_model: RateModel,
    /// The state at the start; `None`: the file header's (PSINS files carry one). Samples at
    /// or before its time are not navigated.
    pub initial: Option<NavState>,
    /// The navigator.
    pub config: NavConfig,
    /// The sensor compensation applied to every sample.
    pub compensation: Compensation,
    /// What aids the navigator besides the IMU.
    pub aiding: Aiding,
    /// The extra columns of the output.
    pub parameters: Parameters,
    /// Samples per block (memory is a few blocks; at least 1).
    pub block_rows: usize,
}

impl NavigateJob {
    /// A job reading `imu` with the default options (format from the content, the sampled
    /// rate model, the file header's initial state, no compensation, no aiding, the
    /// parameter and flags columns, [`DEFAULT_BLOCK_ROWS`]).
    pub fn new(imu: impl Into<PathBuf>, output: impl Into<PathBuf>, config: NavConfig) -> Self {
        NavigateJob {
            imu: imu.into(),
            output: output.into(),
            read: ReadOptions::default(),
            rate_model: RateModel::Sampled,
            initial: None,
            config,
            compensation: Compensation::none(),
            aiding: Aiding::None,
            parameters: Parameters::WithoutRoute,
            block_rows: DEFAULT_BLOCK_ROWS,
        }
    }
}

/// How far a run has come, after each block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Samples read so far.
    pub rows_read: usize,
    /// Bytes of the input consumed so far (compressed bytes for gzip).
    pub bytes_read: u64,
    /// Size of the input \[bytes\], `None` for a pipe.
    pub file_len: Option<u64>,
}

/// The rate model named `"sampled"` (the rate at each time stamp) or `"mean"` (the average
/// over the interval ending there).
pub fn rate_model_named(name: &str) -> Result<RateModel, PipelineError> {
    match name {
        "sampled" => Ok(RateModel::Sampled),
        "mean" => Ok(RateModel::Mean),
        other => Err(PipelineError::bad_option(
            "rate_model",
            format!(
                "unknown {other:?}; use \"sampled\" (rate at each time stamp) or \"mean\" \
                 (average over the interval ending there)"
            ),
        )),
    }
}

/// The reader of the IMU file at `path` as `read` says, the pulse quanta stored in
/// `compensation`'s calibration overriding the file's.
pub(crate) fn imu_reader(
    path: &Path,
    read: &ReadOptions,
    compensation: &Compensation,
) -> Result<ImuReader, PipelineError> {
    let mut options = *read;
    // The calibration's stored scale factors turn a counts CSV's counts into increments
    // (seed eq 20); they override the file's comment (PSINS files keep their own header's).
    let stored = compensation.calibration();
    let (gyro, accel) = (stored.gyro_quantum, stored.accel_quantum);
    options.gyro_quantum = gyro.map(Into::into).or(options.gyro_quantum);
    options.accel_quantum = accel.map(Into::into).or(options.accel_quantum);
    Ok(ImuReader::open(path, &options)?)
}

/// The IMU file at `path` opened with `read` (pulse quanta stored in the compensation's
/// calibration override the options': they are the instrument's) and the initial state:
/// `initial`, or the file header's (PSINS files carry one).
pub(crate) fn open_imu(
    path: &Path,
    read: &ReadOptions,
    compensation: &Compensation,
    initial: Option<NavState>,
) -> Result<(ImuReader, NavState), PipelineError> {
    let reader = imu_reader(path, read, compensation)?;
    let initial = match (initial, reader.initial()) {
        (Some(s), _) => s,
        (None, Some(row)) => state_of_row(row),
        (None, None) => {
            return Err(PipelineError::NoInitialState {
                path: path.to_path_buf(),
            })
        }
    };
    Ok((reader, initial))
}

/// Navigate the IMU file of `job` into its navigation CSV.
///
/// Per block of `job.block_rows` samples, on three threads: read and validate
/// ([`ImuReader`]) and check every sample with the self-test's streaming checker (reader
/// thread); turn rates into increments
/// ([`RateIncrements`](schuler::navigation::RateIncrements)), navigate ([`Navigator`]) and
/// form the rows of the completed updates (this thread); write them ([`NavWriter`], whole
/// lines only; writer thread). Then `progress` is called: [`ControlFlow::Break`] stops the
/// run with [`PipelineError::Stopped`], the rows navigated so far written as whole lines.
/// Memory is a few blocks, whatever the file's length.
///
/// The last column, `flags` (with the parameters, [`Parameters`]), is the bitwise OR of the
/// [`Flags`](schuler::init::selftest::Flags) of the samples of each update.
///
/// Errors: the reader's and the writer's ([`PipelineError::Io`], naming the file line), the
/// navigator's on a sample ([`PipelineError::Nav`], with its line), a set-up the core refuses
/// ([`PipelineError::Setup`]), no initial state, no ESG readout at the initial time, no
/// sample after the initial time. On every error the output holds whole lines.
pub fn navigate_file(
    job: &NavigateJob,
    mut progress: impl FnMut(&Progress) -> ControlFlow<()>,
) -> Result<RunSummary, PipelineError> {
    let (mut reader, initial) = open_imu(&job.imu, &job.read, &job.compensation, job.initial)?;
    let mut navigator =
        Navigator::new(initial, job.config, job.compensation).map_err(PipelineError::Setup)?;
    let aiding = job.aiding.cursor();
    if let Aiding::Esg(series) = &job.aiding {
        let Some((a_b, b_b)) = series.at(initial.t) else {
            return Err(PipelineError::bad_option(
                "esg",
                format!(
                    "no readout at the initial time {} s (the spin axes' inertial directions \
                     are fixed from it)",
                    initial.t
                ),
            ));
        };
        navigator
            .set_esg_reference(&a_b, &b_b)
            .map_err(PipelineError::Setup)?;
    }
    let guidance = job
        .parameters
        .guidance(&initial)
        .map_err(PipelineError::Setup)?;
    let columns = job.parameters.columns();
    let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
    let mut writer = NavWriter::create(&job.output, &columns)?;
    if guidance.is_some() {
        writer = writer.integer_column(FLAGS_COLUMN)?;
    }
    let kind = reader.kind();
    let mut checker = stream_checker(kind);
    let mut stage = NavStage {
        navigator,
        checks: FlagStage::new(guidance.is_some()),
        guidance,
        aiding,
        increments: Increments::new(job.rate_model, kind, initial.t),
        used: 0,
    };
    let block_rows = job.block_rows.max(1);
    let file_len = reader.file_len();
    let mut warnings = Vec::new();
    let run = run_threads(
        |input: &mut ImuInput| {
            let read = reader.read_block(&mut input.block, block_rows);
            input.carry = check_block(&mut checker, &input.block, &mut input.flags);
            input.warnings = reader.take_warnings();
            input.rows_read = reader.rows_read();
            input.bytes_read = reader.bytes_read();
            read.map(|n| n > 0)
        },
        |input: &ImuInput, out: &mut NavOutput| {
            let navigated = stage.block(input, out);
            navigated.map_err(|(error, line)| PipelineError::Nav {
                path: job.imu.clone(),
                line,
                error,
            })
        },
        |out: &NavOutput| writer.write_rows(&out.rows, &out.extra),
        |input: &ImuInput| {
            warnings.extend_from_slice(&input.warnings);
            progress(&Progress {
                rows_read: input.rows_read,
                bytes_read: input.bytes_read,
                file_len,
            })
        },
    );
    if let Err(e) = run {
        // Everything written so far is whole lines: leave a valid CSV behind.
        let _ = writer.flush();
        return Err(e);
    }
    let NavStage {
        navigator,
        aiding,
        increments,
        used,
        checks,
        ..
    } = stage;
    let (t0, skipped) = (increments.t0, increments.skipped);
    if used == 0 {
        let _ = writer.flush();
        return Err(PipelineError::NoSample {
            path: job.imu.clone(),
            t0,
            skipped,
        });
    }
    let samples_outside_altitude = match aiding {
        AidingCursor::Altitude(cursor) => cursor.outside,
        _ => 0,
    };
    let updates = writer.rows();
    writer.finish()?;
    Ok(RunSummary {
        rows_read: reader.rows_read(),
        samples_used: used,
        samples_skipped: skipped,
        updates,
        format: reader.format(),
        axes: reader.axes(),
        kind,
        warnings,
        samples_outside_altitude,
        flags: checks.summary(),
        final_state: navigator.state(),
    })
}

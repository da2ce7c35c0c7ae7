//! Helpers shared by the integration tests: scratch files, IMU files made from the core's
//! simulator (exact increments), the reference output of a navigator fed directly, and the
//! process's memory figures.
#![allow(dead_code)]

pub mod drive;

use std::fmt::Write as _;
use std::io::Write as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use flate2::write::GzEncoder;
use flate2::Compression;
use nalgebra::Vector3;
use schuler::navigation::{Compensation, NavConfig, NavState, Navigator, Sample};
use schuler::sim::aiding::{EsgRotors, EsgSim};
use schuler::sim::trajectory::{InitialState, Segment, Trajectory};
use schuler::sim::{ExactSample, TruthState};
use schuler_io::{NavWriter, INCREMENT_COLUMNS};
use schuler_pipeline::{nav_row, Progress, SpinAxes};

/// The scratch directory of one test (made afresh) and the files written into it.
pub struct Scratch(PathBuf);

impl Scratch {
    /// A fresh directory for `test`, under the system's temporary directory.
    pub fn new(test: &str) -> Scratch {
        let dir = std::env::temp_dir()
            .join("schuler-pipeline-tests")
            .join(format!("{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// The path of `name` in the directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// `text` as the file `name` (gzip-compressed with `gzip`).
    pub fn file(&self, name: &str, text: &str, gzip: bool) -> PathBuf {
        let path = self.path(name);
        let bytes = if gzip {
            let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
            encoder.write_all(text.as_bytes()).unwrap();
            encoder.finish().unwrap()
        } else {
            text.as_bytes().to_vec()
        };
        std::fs::write(&path, bytes).unwrap();
        path
    }

    /// `rows` as the increments CSV `name`.
    pub fn increments(&self, name: &str, rows: &[(f64, [f64; 6])]) -> PathBuf {
        self.file(name, &csv(&INCREMENT_COLUMNS, rows), false)
    }
}

/// A progress callback that never stops the run.
pub fn go_on(_: &Progress) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// A short flight of `seconds` at `rate_hz` from the simulator (hold, accelerate, turn,
/// climb), written as the increments CSV `imu.csv`.
pub struct Flight {
    /// The truth at the start.
    pub truth0: TruthState,
    /// The exact samples, with the truth at their time.
    pub samples: Vec<(ExactSample, TruthState)>,
    /// The increments of the samples, as in the file.
    pub rows: Vec<(f64, [f64; 6])>,
    /// The file.
    pub imu: PathBuf,
}

impl Flight {
    /// The flight, its file in `scratch`.
    pub fn new(scratch: &Scratch, rate_hz: f64, seconds: f64) -> Flight {
        let initial = InitialState {
            lat: 40.0_f64.to_radians(),
            lon: (-3.7_f64).to_radians(),
            h: 800.0,
            v_n: Vector3::zeros(),
            heading: 20.0_f64.to_radians(),
            pitch: 1.0_f64.to_radians(),
            roll: 0.0,
        };
        let quarter = seconds / 4.0;
        let segments = [
            Segment::Hold { duration: quarter },
            Segment::Accelerate {
                duration: quarter,
                acceleration: 2.0,
            },
            Segment::Turn {
                duration: quarter,
                rate: 4.0_f64.to_radians(),
            },
            Segment::Climb {
                duration: quarter,
                flight_path_angle: 8.0_f64.to_radians(),
            },
        ];
        let trajectory = Trajectory::new(initial, &segments, &[]).unwrap();
        let samples: Vec<_> = trajectory.imu(rate_hz).unwrap().collect();
        let rows: Vec<_> = samples
            .iter()
            .map(|(s, _)| (s.t, six(&s.delta_theta_b, &s.delta_v_b)))
            .collect();
        Flight {
            truth0: trajectory.initial_truth(),
            imu: scratch.increments("imu.csv", &rows),
            samples,
            rows,
        }
    }

    /// The initial state.
    pub fn initial(&self) -> NavState {
        self.truth0
    }

    /// The states of the completed updates of a navigator of `config` fed the flight's
    /// increments directly, and its state after the last sample.
    pub fn navigated(&self, config: NavConfig) -> (Vec<NavState>, NavState) {
        let mut navigator = Navigator::new(self.initial(), config, Compensation::none()).unwrap();
        let states = (self.rows.iter())
            .filter_map(|(t, v)| {
                let (dtheta, dv) = halves(v);
                navigator.push(&Sample::increments(*t, dtheta, dv)).unwrap()
            })
            .collect();
        (states, navigator.state())
    }

    /// ESG readouts of the flight (two rotors about 58 deg apart, readout noise `noise`
    /// \[rad\]): times and `(a_b, b_b)`, the first at the initial time.
    pub fn esg(&self, noise: f64) -> (Vec<f64>, Vec<SpinAxes>) {
        let mut sim = EsgSim::new(EsgRotors {
            axis_a_i: Vector3::new(0.0, 0.6, 0.8),
            axis_b_i: Vector3::new(0.8, 0.0, 0.6),
            readout_noise: noise,
            drift_rate: 0.0,
            seed: 3,
        })
        .unwrap();
        let truths = std::iter::once(&self.truth0).chain(self.samples.iter().map(|(_, t)| t));
        truths
            .map(|truth| (truth.t, sim.readout(truth.t, truth)))
            .unzip()
    }
}

/// A CSV with `header` (comma-joined) and one row per sample: the time, then six numbers,
/// each in Rust's shortest round-trip form (so that the file holds exactly these `f64`s).
pub fn csv(header: &[&str], rows: &[(f64, [f64; 6])]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for (t, v) in rows {
        let _ = writeln!(
            s,
            "{t},{},{},{},{},{},{}",
            v[0], v[1], v[2], v[3], v[4], v[5]
        );
    }
    s
}

/// Two vectors as six numbers.
pub fn six(a: &Vector3<f64>, b: &Vector3<f64>) -> [f64; 6] {
    [a.x, a.y, a.z, b.x, b.y, b.z]
}

/// The first three and the last three of six numbers as vectors.
pub fn halves(v: &[f64; 6]) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}

/// The navigation CSV (the contract's ten columns) of `states`, as `schuler_io`'s writer
/// writes it.
pub fn reference_csv(states: &[NavState]) -> String {
    let mut writer = NavWriter::new(Vec::new(), &[]).unwrap();
    for s in states {
        writer.write_row(&nav_row(s), &[]).unwrap();
    }
    String::from_utf8(writer.finish().unwrap()).unwrap()
}

/// The text of `path`.
pub fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// The data rows of a navigation CSV (header left out), as numbers.
pub fn numbers(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|line| line.split(',').map(|f| f.parse().unwrap()).collect())
        .collect()
}

/// The figure `key` (`"VmRSS"`, `"VmHWM"`) of this process's memory \[bytes\] (Linux), or
/// `None` elsewhere.
pub fn memory(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kib = (status.lines())
        .find_map(|line| line.strip_prefix(key)?.strip_prefix(':'))?
        .split_whitespace()
        .next()?;
    Some(kib.parse::<u64>().ok()? * 1024)
}

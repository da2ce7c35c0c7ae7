//! A simulated land drive for the `integrate` tests: the exact truth of `sim::trajectory`, a
//! tactical IMU (`sim::sensors`) and a GNSS receiver at a lever arm (`sim::gnss`), written as
//! the increments CSV (streamed, so that an hour costs no memory) and the contract GNSS CSV
//! (`schuler_io::write_table_csv`, degrees).

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use schuler::analysis::covariance::ErrorSpec;
use schuler::sim::gnss::{Gnss, GnssSim};
use schuler::sim::sensors::{grade, ImuSimulator};
use schuler::sim::trajectory::{InitialState, Segment, Trajectory};
use schuler::sim::TruthState;
use schuler_io::{write_table_csv, GNSS_COLUMNS, GNSS_VELOCITY_COLUMNS, INCREMENT_COLUMNS};

use super::Scratch;

/// The antenna from the IMU, body FRD \[m\].
pub const LEVER_ARM: Vector3<f64> = Vector3::new(0.6, -0.2, -1.2);

/// A drive's files and, when kept, its truth at every sample.
pub struct Drive {
    /// The truth at the start.
    pub truth0: TruthState,
    /// The truth at each sample's time (empty unless kept).
    pub truths: Vec<TruthState>,
    /// The increments CSV.
    pub imu: PathBuf,
    /// The GNSS CSV.
    pub gnss: PathBuf,
    /// The errors the IMU was simulated with and the filter's initial sigmas.
    pub spec: ErrorSpec,
}

/// A land drive of about `seconds`: a stand, a start, turns both ways at speed, a stop; the
/// pattern repeats for long drives.
pub fn trajectory(seconds: f64) -> Trajectory {
    let initial = InitialState {
        lat: 0.8,
        lon: 0.2,
        h: 120.0,
        v_n: Vector3::zeros(),
        heading: 0.4,
        pitch: 0.0,
        roll: 0.0,
    };
    let pattern = [
        Segment::Hold { duration: 10.0 },
        Segment::Accelerate {
            duration: 8.0,
            acceleration: 1.5,
        },
        Segment::Turn {
            duration: 15.0,
            rate: 0.1,
        },
        Segment::Hold { duration: 10.0 },
        Segment::Turn {
            duration: 15.0,
            rate: -0.1,
        },
        Segment::Accelerate {
            duration: 8.0,
            acceleration: -1.5,
        },
        Segment::Hold { duration: 4.0 },
    ];
    let period: f64 = 70.0;
    let repeats = (seconds / period).ceil().max(1.0) as usize;
    let segments: Vec<Segment> = (0..repeats).flat_map(|_| pattern).collect();
    Trajectory::new(initial, &segments, &[]).unwrap()
}

/// The drive of `seconds` at `imu_hz` with 1 Hz fixes (1 m horizontal, 1.5 m vertical, 0.05
/// m/s) at [`LEVER_ARM`], files `<name>.imu.csv` and `<name>.gnss.csv` in `scratch`.
pub fn drive(scratch: &Scratch, name: &str, seconds: f64, imu_hz: f64, keep_truth: bool) -> Drive {
    let trajectory = trajectory(seconds);
    let spec = ErrorSpec {
        position: Vector3::repeat(2.0),
        velocity: Vector3::repeat(0.1),
        attitude: Vector3::new(1e-3, 1e-3, 5e-3),
        imu: grade("tactical").unwrap(),
    };
    // The terms the 21-state filter estimates (biases, scale factors, noise) and not those it
    // does not (misalignment, g-sensitivity, quantisation): three sigma tests the filter,
    // not the model's omissions.
    let mut model = spec.imu;
    model.gyro.misalignment = Matrix3::zeros();
    model.accel.misalignment = Matrix3::zeros();
    model.g_sensitivity = Matrix3::zeros();
    model.gyro.quantum = None;
    model.accel.quantum = None;
    let mut imu = ImuSimulator::new(model.with_seed(11)).unwrap();
    let gnss = Gnss {
        lever_arm_b: LEVER_ARM,
        ..Gnss::white(1.0, 1.0, 1.5, 0.05, 12)
    };
    let mut receiver = GnssSim::new(gnss).unwrap();
    let imu_path = scratch.path(&format!("{name}.imu.csv"));
    let mut out = BufWriter::new(File::create(&imu_path).unwrap());
    writeln!(out, "{}", INCREMENT_COLUMNS.join(",")).unwrap();
    let mut fixes = Vec::new();
    let mut truths = Vec::new();
    for (exact, truth) in trajectory.imu(imu_hz).unwrap() {
        if exact.t > seconds {
            break;
        }
        let m = imu.apply(&exact).unwrap();
        let (a, b) = (m.delta_theta_b, m.delta_v_b);
        writeln!(
            out,
            "{},{},{},{},{},{},{}",
            m.t, a.x, a.y, a.z, b.x, b.y, b.z
        )
        .unwrap();
        let omega = trajectory.motion(truth.t).kinematics.omega_nb_b;
        if let Some(f) = receiver.measure(&truth, &omega) {
            let (sp, sv) = (f.sigma_position_n, f.sigma_velocity_n);
            fixes.extend_from_slice(&[f.t, f.lat.to_degrees(), f.lon.to_degrees(), f.h]);
            fixes.extend_from_slice(&[sp.x, sp.y, sp.z, f.v_n.x, f.v_n.y, f.v_n.z]);
            fixes.extend_from_slice(&[sv.x, sv.y, sv.z]);
        }
        if keep_truth {
            truths.push(truth);
        }
    }
    out.flush().unwrap();
    let columns: Vec<&str> = GNSS_COLUMNS
        .iter()
        .chain(&GNSS_VELOCITY_COLUMNS)
        .copied()
        .collect();
    let gnss_path = scratch.path(&format!("{name}.gnss.csv"));
    write_table_csv(&gnss_path, &[], &columns, &fixes, &[false; 13]).unwrap();
    Drive {
        truth0: trajectory.initial_truth(),
        truths,
        imu: imu_path,
        gnss: gnss_path,
        spec,
    }
}

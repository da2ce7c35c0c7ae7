//! What the tests on the real recordings of `../shared/data` share (`integration_real.rs`,
//! `integration_real_clock.rs`; read each recording's `SOURCE.md`): the readers of the Katwijk
//! and eNAV files (a MAT v5 reader for `imu_planetary.mat`), the filter's start on each, and
//! [`drive`], which runs the filter through a recording with the aids of an [`Aids`] and
//! records what the tests compare. The figures are in `docs/derivations/integration.md`,
//! section "Real recordings".
//!
//! Each test crate that declares this module uses only part of it, hence `dead_code` is
//! allowed here.
#![allow(dead_code)]

use std::io::Read;
use std::path::Path;

use nalgebra::Vector3;
use schuler::analysis::covariance::ErrorSpec;
use schuler::analysis::outages::{outage_drift, OutageMetric, Outages};
use schuler::earth::{normal_gravity, WGS84};
use schuler::integration::measurements::predict_gnss_position;
use schuler::integration::rest::{RestConfig, RestDetector};
use schuler::integration::states::{ned_scale, Block, SensorEstimates, StateLayout};
use schuler::integration::{Integrator, IntegratorConfig, Measurement};
use schuler::navigation::{Compensation, NavConfig, NavState, Navigator, Sample};
use schuler::rotation::quat_from_euler;
use schuler::sim::sensors::{grade, ImuErrorModel};

use crate::common;

/// The filter's 15 core states.
pub const N: usize = 15;

/// An IMU recording in FRD: times \[s\], rates \[rad/s\], specific forces \[m/s²\].
pub struct Imu {
    pub t: Vec<f64>,
    pub omega: Vec<Vector3<f64>>,
    pub f: Vec<Vector3<f64>>,
}

impl Imu {
    /// The sample interval \[s\] (both recordings are on a uniform grid, `SOURCE.md`).
    pub fn dt(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }

    /// Means of the rates and forces over `[t0, t1)`.
    pub fn means(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>, usize) {
        let (a, b) = (self.index(t0), self.index(t1));
        let n = (b - a) as f64;
        let w = self.omega[a..b].iter().sum::<Vector3<f64>>() / n;
        let f = self.f[a..b].iter().sum::<Vector3<f64>>() / n;
        (w, f, b - a)
    }

    /// Per-axis standard deviations of the rates and forces over `[t0, t1)`.
    pub fn stds(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (w, f, n) = self.means(t0, t1);
        let (a, b) = (self.index(t0), self.index(t1));
        let var = |xs: &[Vector3<f64>], m: &Vector3<f64>| {
            xs.iter()
                .map(|x| (x - m).component_mul(&(x - m)))
                .sum::<Vector3<f64>>()
                / (n as f64 - 1.0)
        };
        (
            var(&self.omega[a..b], &w).map(f64::sqrt),
            var(&self.f[a..b], &f).map(f64::sqrt),
        )
    }

    pub fn index(&self, t: f64) -> usize {
        self.t.partition_point(|&x| x < t)
    }
}

/// A position fix on the IMU clock: `[L, λ, h]` \[rad, rad, m\], one-sigmas NED \[m\].
#[derive(Debug, Clone, Copy)]
pub struct Fix {
    pub t: f64,
    pub position: Vector3<f64>,
    pub sigma_ned: Vector3<f64>,
}

/// The header and the numeric rows of a gzip CSV (a field that is not a number reads NaN).
pub fn read_csv_gz(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let file = std::fs::File::open(path).unwrap();
    let text = std::io::read_to_string(flate2::read::GzDecoder::new(file)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let number = |x: &str| x.parse().unwrap_or(f64::NAN);
    let rows = lines.map(|l| l.split(',').map(number).collect()).collect();
    (header, rows)
}

pub fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// The NED offset \[m\] of `a` from `b` (both `[L, λ, h]`).
pub fn ned_offset(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    (a - b).component_mul(&ned_scale(&WGS84, b.x, b.z))
}

/// The level attitude from the mean specific force at rest `f` (FRD) and a heading \[rad\]:
/// `f = C_n^b (0, 0, −g)` gives roll `atan2(−f_y, −f_z)` and pitch `atan2(f_x, √(f_y²+f_z²))`.
pub fn levelled(t: f64, position: &Vector3<f64>, f: &Vector3<f64>, heading: f64) -> NavState {
    let roll = (-f.y).atan2(-f.z);
    let pitch = f.x.atan2(f.y.hypot(f.z));
    NavState {
        t,
        lat: position.x,
        lon: position.y,
        h: position.z,
        v_n: Vector3::zeros(),
        q_nb: quat_from_euler(heading, pitch, roll),
    }
}

/// Consumer-grade MEMS errors with the white-noise densities measured at rest: the standard
/// deviation of the raw samples times `√dt` (the vibration the rover's motors make while it
/// stands is part of what the filter sees while it drives), when larger than the grade's.
pub fn mems_spec(imu: &Imu, rest: (f64, f64), attitude: Vector3<f64>) -> ErrorSpec {
    let mut model: ImuErrorModel = grade("consumer").unwrap();
    let (sw, sf) = imu.stds(rest.0, rest.1);
    let root_dt = imu.dt().sqrt();
    model.gyro.noise_density = model.gyro.noise_density.sup(&(sw * root_dt));
    model.accel.noise_density = model.accel.noise_density.sup(&(sf * root_dt));
    ErrorSpec {
        position: Vector3::repeat(0.1),
        velocity: Vector3::repeat(0.02),
        attitude,
        imu: model,
    }
}

/// What a run does besides the GNSS fixes.
#[derive(Debug, Clone, Copy)]
pub struct Aids {
    /// Zero velocity and zero rate (every 10th navigator update) before this IMU time \[s\]
    /// (the rest `SOURCE.md` states).
    pub rest_until: f64,
    /// The non-holonomic constraint at every 5th navigator update, with this one-sigma
    /// \[m/s\], when no zero-motion update is made.
    pub nhc: Option<f64>,
    /// GNSS outages (the fixes inside are references, not measurements).
    pub outages: Option<Outages>,
    /// Fix sigmas inflated by this lag uncertainty times the speed \[s\].
    pub clock_sigma: f64,
    /// Zero velocity and zero rate whenever this detector reports rest.
    pub detector: Option<RestConfig>,
    /// The GNSS antenna's lever arm, body FRD \[m\] (the initial estimate when the layout
    /// has [`Block::GnssLeverArm`]).
    pub lever_arm: Vector3<f64>,
    /// The optional state blocks after the 15 core states ([`drive`] runs 15, 16, 18 or 21).
    pub blocks: &'static [Block],
    /// The initial one-sigma of the time-offset state \[s\] (with [`Block::TimeOffset`]).
    pub sigma_time_offset: f64,
    /// The initial one-sigma of the lever-arm state \[m\] (with [`Block::GnssLeverArm`]).
    pub sigma_lever_arm: f64,
}

/// The errors at the fix times (estimate minus fix, NED \[m\]), the filter's one-sigmas, the
/// free navigators' errors in the outages, the NIS of the applied fixes.
#[derive(Default)]
pub struct Run {
    pub t: Vec<f64>,
    pub error: Vec<Vector3<f64>>,
    pub sigma: Vec<Vector3<f64>>,
    /// Errors of the uncalibrated free navigator (no compensation) started at each outage.
    pub free_raw: Vec<Vector3<f64>>,
    /// Errors of the filter's navigator left free (its calibration, no aid) in each outage.
    pub free_calibrated: Vec<Vector3<f64>>,
    /// `(t, NIS)` of the fixes handed to the filter.
    pub nis: Vec<(f64, f64)>,
    pub rejected: Vec<f64>,
    /// `(t, heading, σ_ψ)` at the checkpoints.
    pub heading: Vec<(f64, f64, f64)>,
    /// Positions at the checkpoints.
    pub checkpoints: Vec<Vector3<f64>>,
    /// The filter's position one-sigmas NED at the checkpoints \[m\].
    pub checkpoint_sigma: Vec<Vector3<f64>>,
    /// Zero-motion updates made.
    pub rest_updates: usize,
    /// The sensor and installation estimates at the end.
    pub sensors: SensorEstimates,
    /// The one-sigmas of the states after the core 15 at the end, in layout order.
    pub installation_sigma: Vec<f64>,
    /// `(t, τ, σ_τ)` after each applied fix, when the layout has the time offset.
    pub time_offset: Vec<(f64, f64, f64)>,
}

/// The antenna's position `[L, λ, h]` `lag` before the estimate.
pub fn antenna_at<const M: usize>(integ: &Integrator<M>, lag: f64) -> Vector3<f64> {
    predict_gnss_position(&integ.corrected(), lag)
}

/// The IMU's position `[L, λ, h]` `lag` before the estimate.
pub fn position_at<const M: usize>(integ: &Integrator<M>, lag: f64) -> Vector3<f64> {
    let mut est = integ.corrected();
    est.sensors.gnss_lever_arm = Vector3::zeros();
    predict_gnss_position(&est, lag)
}

/// Drive the filter through the recording: every fix outside an outage is an update, every
/// fix inside is a reference; `checkpoints` (sorted IMU times) record position and heading.
/// The filter has the 15 core states and `aids.blocks`: 15, 16, 18 or 21 states.
pub fn drive(
    imu: &Imu,
    fixes: &[Fix],
    initial: NavState,
    spec: ErrorSpec,
    aids: Aids,
    checkpoints: &[f64],
) -> Run {
    let recording = Recording {
        imu,
        fixes,
        initial,
        spec,
        checkpoints,
    };
    match StateLayout::new(aids.blocks).unwrap().dim() {
        15 => drive_states::<15>(&recording, aids),
        16 => drive_states::<16>(&recording, aids),
        18 => drive_states::<18>(&recording, aids),
        21 => drive_states::<21>(&recording, aids),
        n => panic!("no filter of {n} states in these tests"),
    }
}

/// What [`drive`] runs through.
struct Recording<'a> {
    imu: &'a Imu,
    fixes: &'a [Fix],
    initial: NavState,
    spec: ErrorSpec,
    checkpoints: &'a [f64],
}

/// [`drive`] with `M` states.
fn drive_states<const M: usize>(recording: &Recording, aids: Aids) -> Run {
    let Recording {
        imu,
        fixes,
        initial,
        spec,
        checkpoints,
    } = *recording;
    let nav_config = NavConfig::default();
    let mut config = IntegratorConfig::new(spec);
    config.propagation_interval = 0.1;
    config.max_lag = 1.0;
    config.sensors.gnss_lever_arm = aids.lever_arm;
    config.layout = StateLayout::new(aids.blocks).unwrap();
    config.sigma_time_offset = aids.sigma_time_offset;
    config.sigma_gnss_lever_arm = aids.sigma_lever_arm;
    let time_offset = config.layout.offset(Block::TimeOffset);
    let mut integ: Integrator<M> =
        Integrator::new(initial, nav_config, Compensation::none(), &config).unwrap();
    let sigma_omega = spec.imu.gyro.noise_density.amax() / (2.0 * imu.dt()).sqrt();
    let mut run = Run::default();
    let mut free: Option<(Navigator, Integrator<M>)> = None;
    let mut detector = aids
        .detector
        .map(|c| RestDetector::new(c, normal_gravity(initial.lat, initial.h)).unwrap());
    let mut rest_updates = 0usize;
    let mut next_fix = fixes.partition_point(|f| f.t <= initial.t);
    let (mut next_check, mut updates) = (0, 0usize);
    for k in 1..imu.t.len() {
        let dt = imu.t[k] - imu.t[k - 1];
        let sample = Sample::increments(imu.t[k], imu.omega[k] * dt, imu.f[k] * dt);
        if let Some(d) = detector.as_mut() {
            d.push(dt, &(imu.omega[k] * dt), &(imu.f[k] * dt)).unwrap();
        }
        if let Some((nav, cal)) = free.as_mut() {
            nav.push(&sample).unwrap();
            cal.push(&sample).unwrap();
        }
        let Some(state) = integ.push(&sample).unwrap() else {
            continue;
        };
        updates += 1;
        let t_nav = state.t;
        let in_outage = |t: f64| aids.outages.is_some_and(|o| o.contains(t));
        if in_outage(t_nav) && free.is_none() {
            free = Some((
                Navigator::new(integ.corrected().nav, nav_config, Compensation::none()).unwrap(),
                integ.clone(),
            ));
        } else if !in_outage(t_nav) {
            free = None;
        }
        while next_check < checkpoints.len() && checkpoints[next_check] <= t_nav {
            let lag = t_nav - checkpoints[next_check];
            run.checkpoints.push(position_at(&integ, lag));
            run.checkpoint_sigma.push(integ.nav_sigmas()[0]);
            let (psi, _, _) = integ.corrected().nav.heading_pitch_roll();
            run.heading
                .push((checkpoints[next_check], psi, integ.nav_sigmas()[2].z));
            next_check += 1;
        }
        while next_fix < fixes.len() && fixes[next_fix].t <= t_nav {
            let fix = fixes[next_fix];
            next_fix += 1;
            let lag = t_nav - fix.t;
            let error = ned_offset(&antenna_at(&integ, lag), &fix.position);
            run.t.push(fix.t);
            run.error.push(error);
            run.sigma.push(integ.nav_sigmas()[0]);
            if let Some((nav, cal)) = free.as_ref() {
                let s = nav.state();
                let p = Vector3::new(s.lat, s.lon, s.h);
                let raw = ned_offset(&p, &fix.position) - s.v_n * lag;
                run.free_raw.push(raw);
                run.free_calibrated
                    .push(ned_offset(&antenna_at(cal, lag), &fix.position));
            } else {
                run.free_raw.push(Vector3::zeros());
                run.free_calibrated.push(Vector3::zeros());
            }
            if in_outage(fix.t) {
                continue;
            }
            let speed = state.v_n.norm();
            let sigma_ned = fix
                .sigma_ned
                .zip_map(&Vector3::repeat(aids.clock_sigma * speed), f64::hypot);
            let outcome = integ
                .update(&Measurement::GnssPosition {
                    t: fix.t,
                    lat: fix.position.x,
                    lon: fix.position.y,
                    h: fix.position.z,
                    sigma_ned,
                })
                .unwrap();
            run.nis.push((fix.t, outcome.nis));
            if !outcome.accepted {
                run.rejected.push(fix.t);
            }
            if let Some(k) = time_offset {
                let tau = integ.corrected().sensors.time_offset;
                run.time_offset
                    .push((fix.t, tau, integ.filter().p[(k, k)].sqrt()));
            }
        }
        let detected = detector
            .as_ref()
            .is_some_and(|d| d.at_rest(state.v_n.norm()));
        if (t_nav < aids.rest_until || detected) && updates % 10 == 0 {
            integ.zero_motion(0.01, sigma_omega).unwrap();
            rest_updates += 1;
        } else if let Some(sigma) = aids.nhc {
            if updates % 5 == 0 {
                integ
                    .update(&Measurement::NonHolonomic { t: t_nav, sigma })
                    .unwrap();
            }
        }
    }
    integ.finish().unwrap();
    run.rest_updates = rest_updates;
    run.sensors = *integ.sensors();
    run.installation_sigma = (N..M).map(|k| integ.filter().p[(k, k)].sqrt()).collect();
    run
}

/// The outage metric of one error series of `run` (only the fixes inside outages count).
pub fn metric(outages: &Outages, run: &Run, series: &[Vector3<f64>]) -> OutageMetric {
    outage_drift(outages, &run.t, series).unwrap()
}

pub fn print_metric(name: &str, m: &OutageMetric) {
    let per: Vec<String> = m
        .outages
        .iter()
        .map(|d| format!("[{:.0},{:.0}) {:.2}", d.start, d.end, d.horizontal))
        .collect();
    println!(
        "  {name:<28} RMS {:6.2} m; per outage {}",
        m.rms_horizontal,
        per.join(", ")
    );
}

/// Katwijk (`shared/data/katwijk/SOURCE.md`): the file's axes are x backward, y right, z up,
/// so FRD = (−x, y, −z); the fix stamped `t` is the rover at IMU time `t − 2.7 s`.
pub fn katwijk(clock_offset: f64) -> Option<(Imu, Vec<Fix>)> {
    let imu_path = common::shared_data("katwijk/imu.csv.gz")?;
    let gnss_path = common::shared_data("katwijk/gnss.csv.gz")?;
    let (_, rows) = read_csv_gz(&imu_path);
    let frd = |x: f64, y: f64, z: f64| Vector3::new(-x, y, -z);
    let imu = Imu {
        t: rows.iter().map(|r| r[0]).collect(),
        omega: rows.iter().map(|r| frd(r[1], r[2], r[3])).collect(),
        f: rows.iter().map(|r| frd(r[4], r[5], r[6])).collect(),
    };
    let (header, rows) = read_csv_gz(&gnss_path);
    let c = |name| column(&header, name);
    let fixes = rows
        .iter()
        .map(|r| Fix {
            t: r[c("t")] - clock_offset,
            position: Vector3::new(
                r[c("lat")].to_radians(),
                r[c("lon")].to_radians(),
                r[c("alt")],
            ),
            sigma_ned: Vector3::new(r[c("std_lat_m")], r[c("std_lon_m")], r[c("std_alt_m")]),
        })
        .collect();
    Some((imu, fixes))
}

/// `SOURCE.md`: the fix stamped `t` describes the rover at IMU time `t − 2.7 s` (±0.3 s).
pub const KATWIJK_CLOCK_OFFSET: f64 = 2.7;

/// The heading at IMU time `t0` \[rad\]: the course of the RTK track over the first fixes
/// 1 m or more from the start, carried back to `t0` by the integrated yaw rate (the gyro z of
/// FRD minus its mean at rest, the body nearly level).
pub fn heading_from_track(imu: &Imu, fixes: &[Fix], t0: f64, gyro_bias_z: f64) -> f64 {
    let start = fixes[0].position;
    let a = fixes
        .iter()
        .position(|f| ned_offset(&f.position, &start).xy().norm() > 1.0)
        .unwrap();
    let d = ned_offset(&fixes[a + 1].position, &fixes[a].position);
    let t_course = 0.5 * (fixes[a].t + fixes[a + 1].t);
    carried_back(imu, d.y.atan2(d.x), t_course, t0, gyro_bias_z)
}

/// `heading` \[rad\] at `t1` carried back to `t0 < t1` by the integrated yaw rate (the FRD
/// gyro z minus `gyro_bias_z`, the body nearly level).
pub fn carried_back(imu: &Imu, heading: f64, t1: f64, t0: f64, gyro_bias_z: f64) -> f64 {
    let (i0, i1) = (imu.index(t0), imu.index(t1));
    let turned: f64 = (i0 + 1..i1)
        .map(|k| (imu.omega[k].z - gyro_bias_z) * (imu.t[k] - imu.t[k - 1]))
        .sum();
    heading - turned
}

/// A MATLAB v5 MAT-file's fields of the 1×1 struct stored in its one compressed element, as
/// `(name, rows, columns, column-major values)`: what `imu_planetary.mat` needs (numeric
/// classes only, the MAT-File Format's tags and "small data elements").
pub fn read_mat_struct(path: &Path) -> Vec<(String, usize, usize, Vec<f64>)> {
    let bytes = std::fs::read(path).unwrap();
    let (kind, body, _) = mat_element(&bytes[128..]);
    assert_eq!(kind, MI_COMPRESSED, "one compressed element");
    let mut inflated = Vec::new();
    flate2::read::ZlibDecoder::new(body)
        .read_to_end(&mut inflated)
        .unwrap();
    let (kind, matrix, _) = mat_element(&inflated);
    assert_eq!(kind, MI_MATRIX);
    let (_, _, rest) = mat_element(matrix); // array flags
    let (_, _, rest) = mat_element(rest); // dimensions
    let (_, _, rest) = mat_element(rest); // name
    let (_, len, rest) = mat_element(rest);
    let len = i32::from_le_bytes(len[..4].try_into().unwrap()) as usize;
    let (_, names, mut rest) = mat_element(rest);
    let mut fields = Vec::new();
    for name in names.chunks(len) {
        let name = String::from_utf8_lossy(name)
            .trim_end_matches('\0')
            .to_string();
        let (kind, field, next) = mat_element(rest);
        rest = next;
        assert_eq!(kind, MI_MATRIX);
        if field.is_empty() {
            continue;
        }
        let (_, flags, after) = mat_element(field);
        let class = flags[0];
        let (_, dims, after) = mat_element(after);
        let dim = |k: usize| i32::from_le_bytes(dims[4 * k..4 * k + 4].try_into().unwrap());
        let (_, _, after) = mat_element(after);
        if !(4..=15).contains(&class) {
            continue; // not numeric (a char or cell array: none of the fields read here)
        }
        let (kind, data, _) = mat_element(after);
        fields.push((
            name,
            dim(0) as usize,
            dim(1) as usize,
            mat_numbers(kind, data),
        ));
    }
    fields
}

pub const MI_MATRIX: u32 = 14;
pub const MI_COMPRESSED: u32 = 15;

/// One data element: its type, its data and what follows it (8-byte alignment).
pub fn mat_element(b: &[u8]) -> (u32, &[u8], &[u8]) {
    let word = |k: usize| u32::from_le_bytes(b[k..k + 4].try_into().unwrap());
    let first = word(0);
    if first >> 16 != 0 {
        let n = (first >> 16) as usize;
        return (first & 0xffff, &b[4..4 + n], &b[8..]);
    }
    let n = word(4) as usize;
    let end = (8 + n).div_ceil(8) * 8;
    (first, &b[8..8 + n], &b[end.min(b.len())..])
}

/// The numbers of a numeric element of MAT type `kind` (MATLAB stores doubles in a smaller
/// integer type when that is exact).
pub fn mat_numbers(kind: u32, d: &[u8]) -> Vec<f64> {
    macro_rules! as_f64 {
        ($t:ty) => {
            d.chunks_exact(std::mem::size_of::<$t>())
                .map(|c| <$t>::from_le_bytes(c.try_into().unwrap()) as f64)
                .collect()
        };
    }
    match kind {
        1 => as_f64!(i8),
        2 => as_f64!(u8),
        3 => as_f64!(i16),
        4 => as_f64!(u16),
        5 => as_f64!(i32),
        6 => as_f64!(u32),
        7 => as_f64!(f32),
        9 => as_f64!(f64),
        12 => as_f64!(i64),
        13 => as_f64!(u64),
        _ => panic!("MAT type {kind} is not numeric"),
    }
}

/// eNAV Canada run 3 (`shared/data/enav-canada-run3/SOURCE.md`): FRD = (−y, x, z) of the
/// stored axes; the GPS and reference times are already IMU seconds. Returns the IMU, the GPS
/// fixes (sigma `sigma_gps`) and the reference `(t, [L, λ, h], heading)`.
#[allow(clippy::type_complexity)]
pub fn enav(sigma_gps: Vector3<f64>) -> Option<(Imu, Vec<Fix>, Vec<(f64, Vector3<f64>, f64)>)> {
    let mat = common::shared_data("enav-canada-run3/imu_planetary.mat")?;
    let gnss = common::shared_data("enav-canada-run3/gnss.csv.gz")?;
    let reference = common::shared_data("enav-canada-run3/reference.csv.gz")?;
    let fields = read_mat_struct(&mat);
    let field = |name: &str| fields.iter().find(|f| f.0 == name).unwrap();
    let (t, wb, fb) = (field("t"), field("wb"), field("fb"));
    let rows = wb.1;
    assert_eq!((wb.2, fb.1, fb.2), (3, rows, 3));
    let frd = |m: &[f64], i: usize| Vector3::new(-m[i + rows], m[i], m[i + 2 * rows]);
    let imu = Imu {
        t: t.3.clone(),
        omega: (0..rows).map(|i| frd(&wb.3, i)).collect(),
        f: (0..rows).map(|i| frd(&fb.3, i)).collect(),
    };
    let (header, rows) = read_csv_gz(&gnss);
    let c = |name| column(&header, name);
    let fixes = rows
        .iter()
        .map(|r| Fix {
            t: r[c("t")],
            position: Vector3::new(
                r[c("lat")].to_radians(),
                r[c("lon")].to_radians(),
                r[c("alt")],
            ),
            sigma_ned: sigma_gps,
        })
        .collect();
    let (header, rows) = read_csv_gz(&reference);
    let c = |name| column(&header, name);
    let reference = rows
        .iter()
        .map(|r| {
            (
                r[c("t")],
                Vector3::new(
                    r[c("lat")].to_radians(),
                    r[c("lon")].to_radians(),
                    r[c("alt")],
                ),
                r[c("heading")].to_radians(),
            )
        })
        .collect();
    Some((imu, fixes, reference))
}

/// The heading errors \[rad\] of a run's checkpoints against `truth`, wrapped.
pub fn heading_errors(run: &Run, truth: impl Iterator<Item = f64>) -> Vec<f64> {
    run.heading
        .iter()
        .zip(truth)
        .map(|(h, psi)| common::angle_diff(h.1, psi))
        .collect()
}

pub fn rms(xs: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (sum / n as f64).sqrt()
}

/// eNAV run 3 ready to drive: the IMU, the 20 Hz GPS and the fixes used (one a second),
/// the reference, the levelled initial state and the errors.
pub struct EnavStart {
    pub imu: Imu,
    pub gps: Vec<Fix>,
    pub fixes: Vec<Fix>,
    pub reference: Vec<(f64, Vector3<f64>, f64)>,
    pub initial: NavState,
    pub spec: ErrorSpec,
    /// The reference's epochs \[s\]: the checkpoints of [`EnavStart::run`].
    pub checkpoints: Vec<f64>,
}

impl EnavStart {
    /// [`drive`] from the start with `fixes`, the checkpoints at the reference's epochs.
    pub fn run(&self, fixes: &[Fix], aids: Aids) -> Run {
        drive(
            &self.imu,
            fixes,
            self.initial,
            self.spec,
            aids,
            &self.checkpoints,
        )
    }
}

/// The rest of eNAV's start \[s\] (IMU clock).
pub const ENAV_REST: (f64, f64) = (0.0, 2.0);

pub fn enav_start() -> Option<EnavStart> {
    // SOURCE.md: the GPS differs from the reference by 1.7 m RMS horizontally (3.1 m at most)
    // once a constant is removed; its errors are slow (metre-level, correlated over many
    // epochs), so one fix a second with the whole 1.7 m on each axis, and 3 m vertically.
    let (imu, gps, reference) = enav(Vector3::new(1.7, 1.7, 3.0))?;
    let fixes: Vec<Fix> = gps.iter().step_by(20).copied().collect();
    let rest = ENAV_REST;
    let (w_rest, f_rest, _) = imu.means(rest.0, rest.1);
    // The heading of the reference's first pose (degree-level, SOURCE.md) carried back to
    // t = 0 with the gyro: the GPS alone (1.7 m) gives no usable course before the rover has
    // driven tens of metres.
    let (t_ref, _, psi_ref) = reference[0];
    let heading = carried_back(&imu, psi_ref, t_ref, imu.t[0], w_rest.z);
    let start: Vector3<f64> = fixes
        .iter()
        .take_while(|f| f.t < rest.1)
        .map(|f| f.position)
        .sum::<Vector3<f64>>()
        / fixes.iter().take_while(|f| f.t < rest.1).count() as f64;
    let initial = levelled(imu.t[0], &start, &f_rest, heading);
    let mut spec = mems_spec(&imu, rest, Vector3::new(0.02, 0.02, 3f64.to_radians()));
    spec.position = Vector3::new(1.7, 1.7, 3.0);
    let checkpoints = reference.iter().map(|r| r.0).collect();
    Some(EnavStart {
        imu,
        gps,
        fixes,
        reference,
        initial,
        spec,
        checkpoints,
    })
}

/// The Katwijk filter's start with the fixes moved by `clock_offset`: the IMU, the fixes, the
/// levelled initial state with the track's heading, the errors.
pub fn katwijk_start(clock_offset: f64) -> Option<(Imu, Vec<Fix>, NavState, ErrorSpec)> {
    let (imu, fixes) = katwijk(clock_offset)?;
    let rest = (0.0, 19.0);
    let (w_rest, f_rest, _) = imu.means(rest.0, rest.1);
    let t0 = imu.t[0];
    let heading = heading_from_track(&imu, &fixes, t0, w_rest.z);
    let initial = levelled(t0, &fixes[0].position, &f_rest, heading);
    let spec = mems_spec(&imu, rest, Vector3::new(0.02, 0.02, 10f64.to_radians()));
    Some((imu, fixes, initial, spec))
}

/// The mean NIS of the fixes after `after` (the IMU clock), rejected ones included.
pub fn mean_nis(run: &Run, after: f64) -> f64 {
    let moving: Vec<f64> = run
        .nis
        .iter()
        .filter(|n| n.0 > after)
        .map(|n| n.1)
        .collect();
    moving.iter().sum::<f64>() / moving.len() as f64
}

/// The horizontal RMS \[m\] of a run's checkpoints against the reference, its heading error's
/// RMS and largest \[rad\], and its heading σ's RMS \[rad\].
pub fn enav_errors(run: &Run, reference: &[(f64, Vector3<f64>, f64)]) -> (f64, f64, f64, f64) {
    let horizontal = rms(run
        .checkpoints
        .iter()
        .zip(reference)
        .map(|(p, r)| ned_offset(p, &r.1).xy().norm()));
    let heading = heading_errors(run, reference.iter().map(|r| r.2));
    (
        horizontal,
        rms(heading.iter().copied()),
        heading.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        rms(run.heading.iter().map(|h| h.2)),
    )
}

/// The scale-factor layouts tried: none (15 states), the gyro's (18), both (21).
pub const SCALE_LAYOUTS: [&[Block]; 3] = [
    &[],
    &[Block::GyroScale],
    &[Block::GyroScale, Block::AccelScale],
];

/// Fixes only: no rest, no constraint, no outage, no installation state.
pub fn fixes_only() -> Aids {
    Aids {
        rest_until: 0.0,
        nhc: None,
        outages: None,
        clock_sigma: 0.0,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    }
}

/// The course \[rad\] of an RTK track between consecutive fixes 0.3 m or more apart (a
/// rover does not slip), at their mid-time \[s\].
pub fn rtk_courses(fixes: &[Fix]) -> Vec<(f64, f64)> {
    fixes
        .windows(2)
        .filter_map(|w| {
            let d = ned_offset(&w[1].position, &w[0].position);
            (d.xy().norm() > 0.3).then(|| (0.5 * (w[0].t + w[1].t), d.y.atan2(d.x)))
        })
        .collect()
}

/// The NED errors \[m\] of a run's checkpoints against the reference positions.
pub fn reference_errors(run: &Run, reference: &[(f64, Vector3<f64>, f64)]) -> Vec<Vector3<f64>> {
    run.checkpoints
        .iter()
        .zip(reference)
        .map(|(p, r)| ned_offset(p, &r.1))
        .collect()
}

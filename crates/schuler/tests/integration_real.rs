//! The integration filter on the real recordings of `../shared/data` (read their `SOURCE.md`):
//! the Katwijk beach rover (MEMS IMU at 125 Hz, RTK fixes every 3 s) and eNAV Canada run 3
//! (MEMS IMU at 200 Hz, raw GPS at 20 Hz, a reference pose at 2.2 Hz). Both tests skip with a
//! message when the data is absent. Run:
//! `cargo test -p schuler --release --test integration_real -- --nocapture` (under a second).
//!
//! The filter: the 15 core states, consumer-grade errors (`grade("consumer")`) with the white
//! noise densities raised to what the IMU shows at rest (std × √dt: the rover's vibration),
//! propagation every 0.1 s, the default gate (χ² at 0.9999).
//!
//! **Katwijk** (`katwijk_rtk_outages_drift_less_than_a_free_mems_navigator`): axes FRD =
//! (−x, y, −z), the fixes moved to IMU time `t − 2.7 s`, their sigmas widened by 0.3 s (the
//! offset's uncertainty) times the speed; level from the accelerometers over the rest (0-19 s),
//! heading from the RTK course of the first metres carried back by the gyro; ZUPT and ZARU
//! during the rest. Measured (numbers printed by the test):
//! * all fixes: none rejected; mean NIS 0.17 after 30 s (3 expected: the consumer spec is
//!   pessimistic for this IMU; 1.37 without the clock widening); heading against the RTK
//!   course 2.3° RMS over 90 intervals, the filter's sigma 6.7° RMS;
//! * outages 30 s every 90 s from 60 s, the fixes inside as the reference, largest horizontal
//!   error per outage and its RMS: filter 2.02 m (the predicted sigma 16.0 m), the same with
//!   the non-holonomic constraint (0.02 m/s, 12.5 Hz) 1.70 m (sigma 5.7 m), an uncalibrated
//!   free navigator started at each outage from the filter's state 12.7 m.
//!
//! **eNAV run 3** (`enav_gps_aided_track_is_no_worse_than_the_gps`): axes FRD = (−y, x, z) of
//! the stored ones, the IMU read from `imu_planetary.mat` (a MAT v5 reader below); one GPS fix
//! a second with 1.7 m per axis (SOURCE.md's horizontal RMS against the reference; the errors
//! are slow, so not the 1.2 m per axis a white 1.7 m would give), level over 0-2 s, heading
//! from the reference's first pose carried back by the gyro. Against the reference's 800 poses
//! (horizontal RMS; heading RMS, the filter's heading sigma RMS): the GPS 0.98 m; the IMU
//! alone 5.2 km, 7.7°; the filter with the GPS 0.96 m, 10.2° (σ 8.1°: a heading that 0.4 m/s
//! and metre fixes cannot observe); with the non-holonomic constraint at 0.2 m/s 0.93 m, 4.4°
//! (σ 2.4°); the constraint at 0.05 m/s 1.10 m, 8.7° (σ 1.4°: overconfident, the rover slips);
//! with ZUPT/ZARU from `RestDetector` (speed limit 0.1 m/s) 1.20 m, 10.5°; NHC and ZUPT/ZARU
//! 1.08 m, 4.2°.

mod common;

use std::io::Read;
use std::path::Path;

use nalgebra::Vector3;
use schuler::analysis::covariance::ErrorSpec;
use schuler::analysis::outages::{outage_drift, outage_drift_predicted, OutageMetric, Outages};
use schuler::earth::{normal_gravity, WGS84};
use schuler::integration::measurements::predict_gnss_position;
use schuler::integration::rest::{RestConfig, RestDetector};
use schuler::integration::states::{ned_scale, Block, SensorEstimates, StateLayout};
use schuler::integration::{chi_square_quantile, Integrator, IntegratorConfig, Measurement};
use schuler::navigation::{Compensation, NavConfig, NavState, Navigator, Sample};
use schuler::rotation::quat_from_euler;
use schuler::sim::sensors::{grade, ImuErrorModel};

/// The filter's 15 core states.
const N: usize = 15;

/// An IMU recording in FRD: times \[s\], rates \[rad/s\], specific forces \[m/s²\].
struct Imu {
    t: Vec<f64>,
    omega: Vec<Vector3<f64>>,
    f: Vec<Vector3<f64>>,
}

impl Imu {
    /// The sample interval \[s\] (both recordings are on a uniform grid, `SOURCE.md`).
    fn dt(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }

    /// Means of the rates and forces over `[t0, t1)`.
    fn means(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>, usize) {
        let (a, b) = (self.index(t0), self.index(t1));
        let n = (b - a) as f64;
        let w = self.omega[a..b].iter().sum::<Vector3<f64>>() / n;
        let f = self.f[a..b].iter().sum::<Vector3<f64>>() / n;
        (w, f, b - a)
    }

    /// Per-axis standard deviations of the rates and forces over `[t0, t1)`.
    fn stds(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>) {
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

    fn index(&self, t: f64) -> usize {
        self.t.partition_point(|&x| x < t)
    }
}

/// A position fix on the IMU clock: `[L, λ, h]` \[rad, rad, m\], one-sigmas NED \[m\].
#[derive(Debug, Clone, Copy)]
struct Fix {
    t: f64,
    position: Vector3<f64>,
    sigma_ned: Vector3<f64>,
}

/// The header and the numeric rows of a gzip CSV (a field that is not a number reads NaN).
fn read_csv_gz(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let file = std::fs::File::open(path).unwrap();
    let text = std::io::read_to_string(flate2::read::GzDecoder::new(file)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let number = |x: &str| x.parse().unwrap_or(f64::NAN);
    let rows = lines.map(|l| l.split(',').map(number).collect()).collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// The NED offset \[m\] of `a` from `b` (both `[L, λ, h]`).
fn ned_offset(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    (a - b).component_mul(&ned_scale(&WGS84, b.x, b.z))
}

/// The level attitude from the mean specific force at rest `f` (FRD) and a heading \[rad\]:
/// `f = C_n^b (0, 0, −g)` gives roll `atan2(−f_y, −f_z)` and pitch `atan2(f_x, √(f_y²+f_z²))`.
fn levelled(t: f64, position: &Vector3<f64>, f: &Vector3<f64>, heading: f64) -> NavState {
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
fn mems_spec(imu: &Imu, rest: (f64, f64), attitude: Vector3<f64>) -> ErrorSpec {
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
struct Aids {
    /// Zero velocity and zero rate (every 10th navigator update) before this IMU time \[s\]
    /// (the rest `SOURCE.md` states).
    rest_until: f64,
    /// The non-holonomic constraint at every 5th navigator update, with this one-sigma
    /// \[m/s\], when no zero-motion update is made.
    nhc: Option<f64>,
    /// GNSS outages (the fixes inside are references, not measurements).
    outages: Option<Outages>,
    /// Fix sigmas inflated by this lag uncertainty times the speed \[s\].
    clock_sigma: f64,
    /// Zero velocity and zero rate whenever this detector reports rest.
    detector: Option<RestConfig>,
    /// The GNSS antenna's lever arm, body FRD \[m\] (the initial estimate when the layout
    /// has [`Block::GnssLeverArm`]).
    lever_arm: Vector3<f64>,
    /// The optional state blocks after the 15 core states (the filter's `M` must match).
    blocks: &'static [Block],
    /// The initial one-sigma of the time-offset state \[s\] (with [`Block::TimeOffset`]).
    sigma_time_offset: f64,
    /// The initial one-sigma of the lever-arm state \[m\] (with [`Block::GnssLeverArm`]).
    sigma_lever_arm: f64,
}

/// The errors at the fix times (estimate minus fix, NED \[m\]), the filter's one-sigmas, the
/// free navigators' errors in the outages, the NIS of the applied fixes.
#[derive(Default)]
struct Run {
    t: Vec<f64>,
    error: Vec<Vector3<f64>>,
    sigma: Vec<Vector3<f64>>,
    /// Errors of the uncalibrated free navigator (no compensation) started at each outage.
    free_raw: Vec<Vector3<f64>>,
    /// Errors of the filter's navigator left free (its calibration, no aid) in each outage.
    free_calibrated: Vec<Vector3<f64>>,
    /// `(t, NIS)` of the fixes handed to the filter.
    nis: Vec<(f64, f64)>,
    rejected: Vec<f64>,
    /// `(t, heading, σ_ψ)` at the checkpoints.
    heading: Vec<(f64, f64, f64)>,
    /// Positions at the checkpoints.
    checkpoints: Vec<Vector3<f64>>,
    /// The filter's position one-sigmas NED at the checkpoints \[m\].
    checkpoint_sigma: Vec<Vector3<f64>>,
    /// Zero-motion updates made.
    rest_updates: usize,
    /// The sensor and installation estimates at the end.
    sensors: SensorEstimates,
    /// The one-sigmas of the states after the core 15 at the end, in layout order.
    installation_sigma: Vec<f64>,
    /// `(t, τ, σ_τ)` after each applied fix, when the layout has the time offset.
    time_offset: Vec<(f64, f64, f64)>,
}

/// The antenna's position `[L, λ, h]` `lag` before the estimate.
fn antenna_at<const M: usize>(integ: &Integrator<M>, lag: f64) -> Vector3<f64> {
    predict_gnss_position(&integ.corrected(), lag)
}

/// The IMU's position `[L, λ, h]` `lag` before the estimate.
fn position_at<const M: usize>(integ: &Integrator<M>, lag: f64) -> Vector3<f64> {
    let mut est = integ.corrected();
    est.sensors.gnss_lever_arm = Vector3::zeros();
    predict_gnss_position(&est, lag)
}

/// Drive the filter through the recording: every fix outside an outage is an update, every
/// fix inside is a reference; `checkpoints` (sorted IMU times) record position and heading.
fn drive<const M: usize>(
    imu: &Imu,
    fixes: &[Fix],
    initial: NavState,
    spec: ErrorSpec,
    aids: Aids,
    checkpoints: &[f64],
) -> Run {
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
fn metric(outages: &Outages, run: &Run, series: &[Vector3<f64>]) -> OutageMetric {
    outage_drift(outages, &run.t, series).unwrap()
}

fn print_metric(name: &str, m: &OutageMetric) {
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
fn katwijk(clock_offset: f64) -> Option<(Imu, Vec<Fix>)> {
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
const KATWIJK_CLOCK_OFFSET: f64 = 2.7;

/// The heading at IMU time `t0` \[rad\]: the course of the RTK track over the first fixes
/// 1 m or more from the start, carried back to `t0` by the integrated yaw rate (the gyro z of
/// FRD minus its mean at rest, the body nearly level).
fn heading_from_track(imu: &Imu, fixes: &[Fix], t0: f64, gyro_bias_z: f64) -> f64 {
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
fn carried_back(imu: &Imu, heading: f64, t1: f64, t0: f64, gyro_bias_z: f64) -> f64 {
    let (i0, i1) = (imu.index(t0), imu.index(t1));
    let turned: f64 = (i0 + 1..i1)
        .map(|k| (imu.omega[k].z - gyro_bias_z) * (imu.t[k] - imu.t[k - 1]))
        .sum();
    heading - turned
}

#[test]
fn katwijk_rtk_outages_drift_less_than_a_free_mems_navigator() {
    let Some((imu, fixes)) = katwijk(KATWIJK_CLOCK_OFFSET) else {
        return;
    };
    let rest = (0.0, 19.0);
    let (w_rest, f_rest, _) = imu.means(rest.0, rest.1);
    let (sw, sf) = imu.stds(rest.0, rest.1);
    println!(
        "Katwijk at rest (0-19 s, FRD): gyro mean {:.5?} std {:.5?} rad/s, accel mean {:.3?} \
         std {:.3?} m/s^2",
        w_rest.as_slice(),
        sw.as_slice(),
        f_rest.as_slice(),
        sf.as_slice()
    );
    let t0 = imu.t[0];
    let heading = heading_from_track(&imu, &fixes, t0, w_rest.z);
    let initial = levelled(t0, &fixes[0].position, &f_rest, heading);
    println!(
        "initial heading from the track {:.1} deg",
        heading.to_degrees()
    );
    let spec = mems_spec(&imu, rest, Vector3::new(0.02, 0.02, 10f64.to_radians()));
    let outages = Outages::new(60.0, 30.0, 90.0).unwrap();
    let base = Aids {
        rest_until: rest.1,
        nhc: None,
        outages: None,
        clock_sigma: 0.3,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    };
    let started = std::time::Instant::now();
    // The course of the RTK track between consecutive fixes 0.3 m or more apart (a rover
    // does not slip) at their mid-time, for the heading.
    let courses: Vec<(f64, f64)> = fixes
        .windows(2)
        .filter_map(|w| {
            let d = ned_offset(&w[1].position, &w[0].position);
            (d.xy().norm() > 0.3).then(|| (0.5 * (w[0].t + w[1].t), d.y.atan2(d.x)))
        })
        .collect();
    let times: Vec<f64> = courses.iter().map(|c| c.0).collect();
    let all = drive::<N>(&imu, &fixes, initial, spec, base, &times);
    let heading_error = heading_errors(&all, courses.iter().map(|c| c.1));
    let heading_rms = rms(heading_error.iter().copied());
    let sigma_psi = rms(all.heading.iter().map(|h| h.2));
    println!(
        "heading against the RTK course ({} intervals): RMS {:.1} deg, max {:.1}, filter sigma \
         RMS {:.1} deg",
        courses.len(),
        heading_rms.to_degrees(),
        heading_error
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .to_degrees(),
        sigma_psi.to_degrees()
    );
    let moving: Vec<f64> = all.nis.iter().filter(|n| n.0 > 30.0).map(|n| n.1).collect();
    let mean_nis = moving.iter().sum::<f64>() / moving.len() as f64;
    println!(
        "all fixes: {} applied, {} rejected {:?}; mean NIS after 30 s {mean_nis:.2} (3 expected)",
        all.nis.len(),
        all.rejected.len(),
        all.rejected
    );
    // The heading follows the course within its sigma and within twice the 2.2 deg by which
    // the integrated gyro heading follows it (SOURCE.md, course noise and crab included).
    assert!(
        heading_rms < sigma_psi,
        "{heading_rms} vs sigma {sigma_psi}"
    );
    assert!(heading_rms < 4.4f64.to_radians(), "{heading_rms}");
    // The gate passes every fix, and the filter is not overconfident: the mean NIS of the
    // moving fixes is below the 97.5 % quantile of the mean of as many chi-squares of 3 dof.
    assert!(all.rejected.is_empty(), "{:?}", all.rejected);
    let n = moving.len() as f64;
    let upper = chi_square_quantile(0.975, 3 * moving.len() as u32).unwrap() / n;
    assert!(mean_nis < upper, "mean NIS {mean_nis} >= {upper}");
    let mut drift_rms = Vec::new();
    // The constraint at 0.1 m/s, half the rover's speed (`katwijk_nhc_per_outage`: at 0.02
    // m/s its heading is overconfident and it costs in the first outage).
    for nhc in [None, Some(0.1)] {
        let aids = Aids {
            nhc,
            outages: Some(outages),
            ..base
        };
        let run = drive::<N>(&imu, &fixes, initial, spec, aids, &times);
        let filter = metric(&outages, &run, &run.error);
        let predicted = outage_drift_predicted(&outages, &run.t, &run.sigma).unwrap();
        let raw = metric(&outages, &run, &run.free_raw);
        let cal = metric(&outages, &run, &run.free_calibrated);
        let heading = heading_errors(&run, courses.iter().map(|c| c.1));
        let horizontal: Vec<f64> = run.error.iter().map(|e| e.xy().norm()).collect();
        let sigma_h: Vec<f64> = run.sigma.iter().map(|s| s.xy().norm()).collect();
        println!(
            "outages {outages}, NHC {nhc:?}: horizontal error at every fix RMS {:.2} m, max {:.2} \
             (σ RMS {:.2}); heading against the course RMS {:.1} deg, max {:.1} (σ RMS {:.1})",
            rms(horizontal.iter().copied()),
            horizontal.iter().fold(0.0f64, |m, x| m.max(*x)),
            rms(sigma_h.iter().copied()),
            rms(heading.iter().copied()).to_degrees(),
            heading
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .to_degrees(),
            rms(run.heading.iter().map(|h| h.2)).to_degrees()
        );
        print_metric("filter", &filter);
        print_metric("filter's predicted sigma", &predicted);
        print_metric("free navigator, raw", &raw);
        print_metric("free navigator, calibrated", &cal);
        assert!(run.rejected.is_empty(), "{:?}", run.rejected);
        // The heading through the outages: within twice its sigma plus the 2.2 deg residual
        // of the course itself (measured: 2.8 deg, σ 7.9; with the NHC 2.3 deg, σ 1.9).
        let sigma_psi = rms(run.heading.iter().map(|h| h.2));
        assert!(
            rms(heading.iter().copied()) < 2.0 * sigma_psi + 2.2f64.to_radians(),
            "{sigma_psi}"
        );
        // The filter's calibration must buy at least a factor 2 over the free MEMS navigator
        // (measured: 6 to 8), and its sigma must not claim less than a third of the drift.
        assert!(
            filter.rms_horizontal < 0.5 * raw.rms_horizontal,
            "{} vs {}",
            filter.rms_horizontal,
            raw.rms_horizontal
        );
        for (d, s) in filter.outages.iter().zip(&predicted.outages) {
            assert!(s.horizontal >= d.horizontal / 3.0, "{d:?} {s:?}");
        }
        drift_rms.push(filter.rms_horizontal);
    }
    // The constraint bounds the lateral and vertical velocity in the outages: a third of the
    // drift (measured: 0.59 m with it, 2.02 m without; the margin a factor 1.7).
    assert!(drift_rms[1] < 0.5 * drift_rms[0], "{drift_rms:?}");
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

/// A MATLAB v5 MAT-file's fields of the 1×1 struct stored in its one compressed element, as
/// `(name, rows, columns, column-major values)`: what `imu_planetary.mat` needs (numeric
/// classes only, the MAT-File Format's tags and "small data elements").
fn read_mat_struct(path: &Path) -> Vec<(String, usize, usize, Vec<f64>)> {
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

const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;

/// One data element: its type, its data and what follows it (8-byte alignment).
fn mat_element(b: &[u8]) -> (u32, &[u8], &[u8]) {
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
fn mat_numbers(kind: u32, d: &[u8]) -> Vec<f64> {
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
fn enav(sigma_gps: Vector3<f64>) -> Option<(Imu, Vec<Fix>, Vec<(f64, Vector3<f64>, f64)>)> {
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
fn heading_errors(run: &Run, truth: impl Iterator<Item = f64>) -> Vec<f64> {
    run.heading
        .iter()
        .zip(truth)
        .map(|(h, psi)| common::angle_diff(h.1, psi))
        .collect()
}

fn rms(xs: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (sum / n as f64).sqrt()
}

/// eNAV run 3 ready to drive: the IMU, the 20 Hz GPS and the fixes used (one a second),
/// the reference, the levelled initial state and the errors.
struct EnavStart {
    imu: Imu,
    gps: Vec<Fix>,
    fixes: Vec<Fix>,
    reference: Vec<(f64, Vector3<f64>, f64)>,
    initial: NavState,
    spec: ErrorSpec,
}

/// The rest of eNAV's start \[s\] (IMU clock).
const ENAV_REST: (f64, f64) = (0.0, 2.0);

fn enav_start() -> Option<EnavStart> {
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
    Some(EnavStart {
        imu,
        gps,
        fixes,
        reference,
        initial,
        spec,
    })
}

#[test]
fn enav_gps_aided_track_is_no_worse_than_the_gps() {
    let Some(EnavStart {
        imu,
        gps,
        fixes,
        reference,
        initial,
        spec,
    }) = enav_start()
    else {
        return;
    };
    // The default speed limit (0.5 m/s) is above the rover's driving speed (about 0.4 m/s):
    // it declares rest while the rover drives evenly (RMS 1.83 m instead of 0.96 m); 0.1.
    let mut detector = RestConfig::from_model(&spec.imu, imu.dt(), 0.5).unwrap();
    detector.speed_limit = 0.1;
    let checkpoints: Vec<f64> = reference.iter().map(|r| r.0).collect();
    // The GPS against the reference: the fix nearest each reference epoch.
    let gps_error: Vec<Vector3<f64>> = reference
        .iter()
        .map(|(t, p, _)| {
            let k = gps.partition_point(|f| f.t < *t).min(gps.len() - 1);
            ned_offset(&gps[k].position, p)
        })
        .collect();
    let mean_offset = |e: &[Vector3<f64>]| e.iter().sum::<Vector3<f64>>() / e.len() as f64;
    let horizontal =
        |e: &[Vector3<f64>], offset: Vector3<f64>| rms(e.iter().map(|x| (x - offset).xy().norm()));
    let gps_offset = mean_offset(&gps_error);
    let gps_rms = horizontal(&gps_error, Vector3::zeros());
    println!(
        "eNAV GPS vs reference: RMS {:.2} m, {:.2} m with its mean offset {:.2?} removed",
        horizontal(&gps_error, Vector3::zeros()),
        horizontal(&gps_error, gps_offset),
        gps_offset.as_slice()
    );
    let base = Aids {
        rest_until: 0.0,
        nhc: None,
        outages: None,
        clock_sigma: 0.0,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    };
    let started = std::time::Instant::now();
    // A skid-steered rover slips sideways in its turns: the constraint gets 0.2 m/s, half the
    // driving speed (0.05 m/s makes the heading overconfident: the variant below).
    let nhc = |sigma: f64, rest: bool| Aids {
        nhc: Some(sigma),
        detector: rest.then_some(detector),
        ..base
    };
    let variants = [
        ("IMU alone", base),
        ("GPS", base),
        ("GPS + NHC", nhc(0.2, false)),
        ("GPS + NHC at 0.05 m/s", nhc(0.05, false)),
        (
            "GPS + ZUPT/ZARU",
            Aids {
                detector: Some(detector),
                ..base
            },
        ),
        ("GPS + NHC + ZUPT/ZARU", nhc(0.2, true)),
    ];
    let mut results = Vec::new();
    for (name, aids) in variants {
        let used = if name == "IMU alone" {
            &fixes[..0]
        } else {
            &fixes[..]
        };
        let run = drive::<N>(&imu, used, initial, spec, aids, &checkpoints);
        let error: Vec<Vector3<f64>> = run
            .checkpoints
            .iter()
            .zip(&reference)
            .map(|(p, r)| ned_offset(p, &r.1))
            .collect();
        let heading_error = heading_errors(&run, reference.iter().map(|r| r.2));
        println!(
            "  {name:<22} RMS {:.2} m, {:.2} m offset removed; heading RMS {:.1} deg, max {:.1}, \
             its sigma RMS {:.1}; rejected {}, rest updates {}",
            horizontal(&error, Vector3::zeros()),
            horizontal(&error, mean_offset(&error)),
            rms(heading_error.iter().copied()).to_degrees(),
            heading_error
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .to_degrees(),
            rms(run.heading.iter().map(|h| h.2)).to_degrees(),
            run.rejected.len(),
            run.rest_updates
        );
        results.push((
            horizontal(&error, Vector3::zeros()),
            rms(heading_error.iter().copied()),
            rms(run.heading.iter().map(|h| h.2)),
        ));
    }
    // The GPS-aided track is no worse than the GPS against the reference, with a margin of
    // the reference's own accuracy (decimetres, SOURCE.md: 0.1 m on the GPS's 0.98 m RMS);
    // every aid keeps it within 1.5 times the GPS's error (measured 0.93 to 1.23 m).
    let (free, gps_only, with_nhc) = (results[0], results[1], results[2]);
    for (k, r) in results.iter().enumerate().skip(1) {
        assert!(r.0 < 1.5 * gps_rms, "variant {k}: {}", r.0);
    }
    for r in [gps_only, with_nhc] {
        assert!(r.0 < gps_rms + 0.1, "{} vs GPS {gps_rms}", r.0);
    }
    // The free navigator runs away (km) while its heading holds to the gyro's drift (7.7 deg
    // RMS). The GPS alone cannot see the heading of a rover at 0.4 m/s: its error (10.2 deg)
    // stays within twice its growing sigma (8.1 deg RMS). The constraint makes the heading
    // observable: better than the gyro's alone (4.4 deg), within twice its sigma (2.4 deg)
    // plus the reference's degree.
    assert!(free.0 > 100.0 * gps_rms, "{}", free.0);
    assert!(gps_only.1 < 2.0 * gps_only.2, "{gps_only:?}");
    assert!(with_nhc.1 < free.1, "{with_nhc:?} vs {free:?}");
    assert!(
        with_nhc.1 < 2.0 * with_nhc.2 + 1f64.to_radians(),
        "{with_nhc:?}"
    );
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

/// The Katwijk filter's start with the fixes moved by `clock_offset`: the IMU, the fixes, the
/// levelled initial state with the track's heading, the errors.
fn katwijk_start(clock_offset: f64) -> Option<(Imu, Vec<Fix>, NavState, ErrorSpec)> {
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
fn mean_nis(run: &Run, after: f64) -> f64 {
    let moving: Vec<f64> = run
        .nis
        .iter()
        .filter(|n| n.0 > after)
        .map(|n| n.1)
        .collect();
    moving.iter().sum::<f64>() / moving.len() as f64
}

#[test]
fn katwijk_time_offset_estimated_by_the_filter() {
    if katwijk_start(0.0).is_none() {
        return;
    }
    let base = Aids {
        rest_until: 19.0,
        nhc: None,
        outages: None,
        clock_sigma: 0.0,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[Block::TimeOffset],
        sigma_time_offset: 3.0,
        sigma_lever_arm: 0.0,
    };
    let started = std::time::Instant::now();
    let report = |name: &str, prior: f64, run: &Run| {
        let last = run.time_offset.last().unwrap();
        let at = |t: f64| {
            let k = run.time_offset.partition_point(|x| x.0 < t);
            let (_, tau, s) = run.time_offset[k.min(run.time_offset.len() - 1)];
            format!("{:.2} ± {:.2}", prior + tau, s)
        };
        println!(
            "  {name:<32} τ at 40 s {}, 100 s {}, 200 s {}, end {:.3} ± {:.3} s; rejected {}, \
             mean NIS after 30 s {:.2}",
            at(40.0),
            at(100.0),
            at(200.0),
            prior + last.1,
            last.2,
            run.rejected.len(),
            mean_nis(run, 30.0)
        );
    };
    println!("Katwijk GNSS-to-IMU time offset (SOURCE.md: 2.7 ± 0.3 s):");
    let (source, source_sigma) = (KATWIJK_CLOCK_OFFSET, 0.3);
    for nhc in [None, Some(0.05), Some(0.02)] {
        println!(" NHC {nhc:?}");
        let base = Aids { nhc, ..base };
        let estimate = |prior: f64, sigma: f64| {
            let (imu, fixes, initial, spec) = katwijk_start(prior).unwrap();
            let aids = Aids {
                sigma_time_offset: sigma,
                ..base
            };
            let run = drive::<16>(&imu, &fixes, initial, spec, aids, &[]);
            report(
                &format!("the state from {prior:.1} (σ {sigma:.1} s)"),
                prior,
                &run,
            );
            let last = run.time_offset.last().unwrap();
            (prior + last.1, last.2)
        };
        // From the files' own clocks (offset 0) the state does not find the offset: the
        // rover stands for the first 20 s, and where it sets off the fixes and the IMU
        // disagree by 0.5 m, which the filter explains with its velocity as much as with τ.
        let (zero, zero_sigma) = estimate(0.0, 3.0);
        assert!(
            (zero - source).abs() > 3.0 * zero_sigma + source_sigma,
            "{zero} ± {zero_sigma}"
        );
        // The pre-estimate: the 15-state filter with the fixes moved by each offset of a
        // grid, scored by the mean NIS of the moving fixes.
        let step = 0.2;
        let grid: Vec<(f64, f64)> = (0..=25)
            .map(|k| {
                let prior = step * k as f64;
                let (imu, fixes, initial, spec) = katwijk_start(prior).unwrap();
                let aids = Aids {
                    blocks: &[],
                    ..base
                };
                let run = drive::<N>(&imu, &fixes, initial, spec, aids, &[]);
                (prior, mean_nis(&run, 30.0))
            })
            .collect();
        let line: Vec<String> = grid
            .iter()
            .map(|g| format!("{:.1}:{:.2}", g.0, g.1))
            .collect();
        println!("  grid of offsets: mean NIS {}", line.join(" "));
        let best = grid
            .iter()
            .fold(grid[0], |b, g| if g.1 < b.1 { *g } else { b });
        println!("  grid minimum {:.1} s (mean NIS {:.2})", best.0, best.1);
        // Refined by the state from the grid's minimum (σ: a grid step and a half).
        let (refined, sigma) = estimate(best.0, 1.5 * step);
        assert!(
            (refined - source).abs() < 3.0 * sigma + source_sigma,
            "{refined} ± {sigma}"
        );
        // The spread of the state's result over starts around it: the uncertainty that
        // its own σ leaves out.
        let others: Vec<f64> = [2.7, 4.0].map(|p| estimate(p, 1.0).0).to_vec();
        println!(
            "  refined {refined:.2} ± {sigma:.2} s; from 2.7 and 4.0: {:.2?}",
            others
        );
        if nhc.is_some() {
            // With the constraint, the heading ties the gyro to the course of the fixes
            // (the signal SOURCE.md's 2.7 s comes from): the grid finds it within a step.
            assert!((best.0 - source).abs() <= source_sigma + step, "{best:?}");
        }
    }
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

/// The horizontal RMS \[m\] of a run's checkpoints against the reference, its heading error's
/// RMS and largest \[rad\], and its heading σ's RMS \[rad\].
fn enav_errors(run: &Run, reference: &[(f64, Vector3<f64>, f64)]) -> (f64, f64, f64, f64) {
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

#[test]
fn enav_time_offset_and_lever_arm() {
    let Some(EnavStart {
        imu,
        fixes,
        reference,
        initial,
        spec,
        ..
    }) = enav_start()
    else {
        return;
    };
    let checkpoints: Vec<f64> = reference.iter().map(|r| r.0).collect();
    let started = std::time::Instant::now();
    let base = Aids {
        rest_until: 0.0,
        nhc: None,
        outages: None,
        clock_sigma: 0.0,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[Block::TimeOffset],
        sigma_time_offset: 1.0,
        sigma_lever_arm: 0.0,
    };
    let shifted = |prior: f64| -> Vec<Fix> {
        fixes
            .iter()
            .map(|f| Fix {
                t: f.t - prior,
                ..*f
            })
            .filter(|f| f.t > imu.t[0])
            .collect()
    };
    println!("eNAV GPS-to-IMU time offset (SOURCE.md: the GPS lags by 0.3-0.6 s):");
    let mut taus = Vec::new();
    for nhc in [None, Some(0.2)] {
        let base = Aids { nhc, ..base };
        let grid: Vec<(f64, f64, f64)> = (0..=12)
            .map(|k| {
                let prior = 0.1 * k as f64;
                let aids = Aids {
                    blocks: &[],
                    ..base
                };
                let run = drive::<N>(&imu, &shifted(prior), initial, spec, aids, &checkpoints);
                (prior, mean_nis(&run, 10.0), enav_errors(&run, &reference).0)
            })
            .collect();
        let line: Vec<String> = grid
            .iter()
            .map(|g| format!("{:.1}:{:.3}/{:.2}", g.0, g.1, g.2))
            .collect();
        println!("  NHC {nhc:?}, grid: mean NIS/RMS m {}", line.join(" "));
        let run = drive::<16>(&imu, &fixes, initial, spec, base, &checkpoints);
        let (_, tau, sigma) = *run.time_offset.last().unwrap();
        let e = enav_errors(&run, &reference);
        println!(
            "  NHC {nhc:?}, the state from 0 (σ 1 s): τ {tau:.3} ± {sigma:.3} s; RMS {:.2} m, \
             heading RMS {:.1} deg",
            e.0,
            e.1.to_degrees()
        );
        // SOURCE.md's lag, 0.45 ± 0.15 s, within 3 σ of the state's estimate. Without the
        // constraint the state barely learns (σ 0.55 s from 1 s: metre fixes at 0.4 m/s);
        // with it, the heading ties the gyro's turns to the course of the fixes (σ 0.32 s).
        assert!((tau - 0.45).abs() < 3.0 * sigma + 0.15, "{tau} ± {sigma}");
        taus.push(sigma);
    }
    assert!(taus[1] < 0.7 * taus[0], "{taus:?}");
    // NaveGo's lever arm (-0.156, 0.511, 0.004) m is given on the stored axes (which it takes
    // for FRD): on FRD = (-y, x, z) it is (-0.511, -0.156, 0.004).
    let navego = Vector3::new(-0.156, 0.511, 0.004);
    let mapped = Vector3::new(-navego.y, navego.x, navego.z);
    println!("eNAV GNSS lever arm (NHC 0.2 m/s, no time offset):");
    let mut nis = Vec::new();
    let nhc = Aids {
        nhc: Some(0.2),
        blocks: &[],
        ..base
    };
    for (name, arm) in [
        ("zero", Vector3::zeros()),
        ("NaveGo's, mapped to FRD", mapped),
        ("its mirror", -mapped),
        ("NaveGo's, as if FRD", navego),
    ] {
        let aids = Aids {
            lever_arm: arm,
            ..nhc
        };
        let run = drive::<N>(&imu, &fixes, initial, spec, aids, &checkpoints);
        let e = enav_errors(&run, &reference);
        println!(
            "  {name:<24} {:.3?}: mean NIS {:.4}, RMS {:.3} m, heading RMS {:.2} deg",
            arm.as_slice(),
            mean_nis(&run, 10.0),
            e.0,
            e.1.to_degrees()
        );
        nis.push(mean_nis(&run, 10.0));
    }
    // The fixes fit worse with the mirror than with NaveGo's mapped arm or none (measured:
    // mean NIS 0.183 against 0.131 and 0.127; the margin is a fifth).
    assert!(nis[2] > 1.2 * nis[1].max(nis[0]), "{nis:?}");
    for (name, aids) in [("GPS", Aids { nhc: None, ..nhc }), ("GPS + NHC", nhc)] {
        let aids = Aids {
            blocks: &[Block::GnssLeverArm],
            sigma_lever_arm: 1.0,
            ..aids
        };
        let run = drive::<18>(&imu, &fixes, initial, spec, aids, &checkpoints);
        let e = enav_errors(&run, &reference);
        println!(
            "  the state from zero (σ 1 m), {name}: {:.3?} ± {:.3?} m; RMS {:.2} m, heading RMS \
             {:.1} deg",
            run.sensors.gnss_lever_arm.as_slice(),
            run.installation_sigma,
            e.0,
            e.1.to_degrees()
        );
        if name == "GPS + NHC" {
            // The forward component: the mirror's +0.511 m lies beyond 3 σ of the estimate,
            // NaveGo's mapped -0.511 m within it.
            let (x, sigma) = (run.sensors.gnss_lever_arm.x, run.installation_sigma[0]);
            assert!((x - mapped.x).abs() < 3.0 * sigma, "{x} ± {sigma}");
            assert!((x + mapped.x).abs() > 3.0 * sigma, "{x} ± {sigma}");
        }
    }
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn enav_outages_drift_and_heading() {
    let Some(EnavStart {
        imu,
        fixes,
        reference,
        initial,
        spec,
        ..
    }) = enav_start()
    else {
        return;
    };
    let checkpoints: Vec<f64> = reference.iter().map(|r| r.0).collect();
    let times: Vec<f64> = checkpoints.clone();
    let started = std::time::Instant::now();
    let outages = Outages::new(60.0, 30.0, 120.0).unwrap();
    let base = Aids {
        rest_until: 0.0,
        nhc: None,
        outages: None,
        clock_sigma: 0.0,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    };
    println!("eNAV against the reference, outages {outages}:");
    for nhc in [None, Some(0.2)] {
        for cut in [None, Some(outages)] {
            let aids = Aids {
                nhc,
                outages: cut,
                ..base
            };
            let run = drive::<N>(&imu, &fixes, initial, spec, aids, &checkpoints);
            let error: Vec<Vector3<f64>> = run
                .checkpoints
                .iter()
                .zip(&reference)
                .map(|(p, r)| ned_offset(p, &r.1))
                .collect();
            let horizontal: Vec<f64> = error.iter().map(|e| e.xy().norm()).collect();
            let sigma_h: Vec<f64> = run.checkpoint_sigma.iter().map(|s| s.xy().norm()).collect();
            let e = enav_errors(&run, &reference);
            println!(
                " NHC {nhc:?}, outages {}: horizontal RMS {:.2} m, max {:.2} (σ RMS {:.2}); heading \
                 RMS {:.1} deg, max {:.1} (σ RMS {:.1}); rejected {}",
                cut.is_some(),
                e.0,
                horizontal.iter().fold(0.0f64, |m, x| m.max(*x)),
                rms(sigma_h.iter().copied()),
                e.1.to_degrees(),
                e.2.to_degrees(),
                e.3.to_degrees(),
                run.rejected.len()
            );
            let filter = outage_drift(&outages, &times, &error).unwrap();
            let predicted =
                outage_drift_predicted(&outages, &times, &run.checkpoint_sigma).unwrap();
            print_metric("vs reference", &filter);
            print_metric("predicted sigma", &predicted);
            if cut.is_some() {
                let raw = metric(&outages, &run, &run.free_raw);
                let vs_fixes = metric(&outages, &run, &run.error);
                print_metric("vs the GPS fixes", &vs_fixes);
                print_metric("free navigator vs the fixes", &raw);
                // Each outage's drift within 3 predicted sigmas (the σ before the outage is
                // the GPS's 1.7 m; measured: 0.2 to 0.7 of one sigma).
                for (d, s) in filter.outages.iter().zip(&predicted.outages) {
                    assert!(d.horizontal < 3.0 * s.horizontal, "{d:?} {s:?}");
                }
                if nhc.is_some() {
                    // The constraint keeps aiding in the outage: a tenth of the drift of the
                    // free navigator (measured 2.7 against 26.2 m; the margin 2.5 times).
                    assert!(
                        vs_fixes.rms_horizontal < 0.25 * raw.rms_horizontal,
                        "{vs_fixes:?} {raw:?}"
                    );
                    // And the heading stays within twice its sigma plus the reference's
                    // degree (4.5 against σ 2.9 deg).
                    assert!(e.1 < 2.0 * e.3 + 1f64.to_radians(), "{e:?}");
                } else {
                    assert!(e.1 < 2.0 * e.3, "{e:?}");
                }
            }
        }
    }
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

/// The scale-factor layouts tried: none (15 states), the gyro's (18), both (21).
const SCALE_LAYOUTS: [&[Block]; 3] = [
    &[],
    &[Block::GyroScale],
    &[Block::GyroScale, Block::AccelScale],
];

/// [`drive`] with one of [`SCALE_LAYOUTS`].
fn drive_scaled(
    imu: &Imu,
    fixes: &[Fix],
    initial: NavState,
    spec: ErrorSpec,
    aids: Aids,
    checkpoints: &[f64],
) -> Run {
    match aids.blocks.len() {
        0 => drive::<N>(imu, fixes, initial, spec, aids, checkpoints),
        1 => drive::<18>(imu, fixes, initial, spec, aids, checkpoints),
        _ => drive::<21>(imu, fixes, initial, spec, aids, checkpoints),
    }
}

#[test]
fn scale_factors_on_the_turning_rover() {
    let Some(EnavStart {
        imu,
        fixes,
        reference,
        initial,
        spec,
        ..
    }) = enav_start()
    else {
        return;
    };
    let checkpoints: Vec<f64> = reference.iter().map(|r| r.0).collect();
    let outages = Outages::new(60.0, 30.0, 120.0).unwrap();
    let started = std::time::Instant::now();
    let base = Aids {
        rest_until: 0.0,
        nhc: None,
        outages: None,
        clock_sigma: 0.0,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    };
    println!("eNAV with the scale factors (consumer: 3 % one-sigma):");
    let mut results = Vec::new();
    for nhc in [None, Some(0.2)] {
        for blocks in SCALE_LAYOUTS {
            for cut in [None, Some(outages)] {
                let aids = Aids {
                    nhc,
                    outages: cut,
                    blocks,
                    ..base
                };
                let run = drive_scaled(&imu, &fixes, initial, spec, aids, &checkpoints);
                let e = enav_errors(&run, &reference);
                let error: Vec<Vector3<f64>> = run
                    .checkpoints
                    .iter()
                    .zip(&reference)
                    .map(|(p, r)| ned_offset(p, &r.1))
                    .collect();
                let drift = outage_drift(&outages, &checkpoints, &error).unwrap();
                let scale = if blocks.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; gyro scale {:.4?} ± {:.4?}",
                        run.sensors.gyro_scale.as_slice(),
                        &run.installation_sigma[..3]
                    )
                };
                println!(
                    "  NHC {nhc:?}, {} states, outages {}: RMS {:.2} m, outage drift RMS {:.2} m; \
                     heading RMS {:.1} deg (σ {:.1}){scale}",
                    N + 3 * blocks.len(),
                    cut.is_some(),
                    e.0,
                    drift.rms_horizontal,
                    e.1.to_degrees(),
                    e.3.to_degrees()
                );
                let sigma_k = run.installation_sigma.get(2).copied();
                results.push((nhc, blocks.len(), cut, drift.rms_horizontal, e.1, sigma_k));
            }
        }
    }
    let find = |nhc: Option<f64>, layout: usize| {
        results
            .iter()
            .find(|r| r.0 == nhc && r.1 == layout && r.2.is_some())
            .unwrap()
    };
    // With the constraint, the turns (several full circles) make the yaw gyro's scale factor
    // observable: its σ falls from the grade's 3 % below 1 % (measured 0.75 %, the estimate
    // -0.8 %), and the outages drift less (1.84 against 2.18 m) with a heading no worse
    // (4.1 against 4.5 deg). Without the constraint the heading is not observed, nor is the
    // scale factor (σ 1.7 %).
    let (with, without) = (find(Some(0.2), 1), find(Some(0.2), 0));
    assert!(with.5.unwrap() < 0.01, "{with:?}");
    assert!(with.3 < without.3, "{with:?} vs {without:?}");
    assert!(
        with.4 < without.4 + 0.5f64.to_radians(),
        "{with:?} vs {without:?}"
    );
    assert!(find(None, 1).5.unwrap() > 0.01, "{:?}", find(None, 1));
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn katwijk_nhc_per_outage() {
    let Some((imu, fixes, initial, spec)) = katwijk_start(KATWIJK_CLOCK_OFFSET) else {
        return;
    };
    let outages = Outages::new(60.0, 30.0, 90.0).unwrap();
    let courses: Vec<(f64, f64)> = fixes
        .windows(2)
        .filter_map(|w| {
            let d = ned_offset(&w[1].position, &w[0].position);
            (d.xy().norm() > 0.3).then(|| (0.5 * (w[0].t + w[1].t), d.y.atan2(d.x)))
        })
        .collect();
    let times: Vec<f64> = courses.iter().map(|c| c.0).collect();
    let base = Aids {
        rest_until: 19.0,
        nhc: None,
        outages: Some(outages),
        clock_sigma: 0.3,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    };
    let mut results = Vec::new();
    for blocks in SCALE_LAYOUTS {
        // The 21 states with the constraint below 0.1 m/s stop at 220 s: the accelerometer's
        // y scale factor runs to 0.5 (σ 0.02), which the compensation refuses.
        for nhc in [None, Some(0.02), Some(0.05), Some(0.1), Some(0.2)] {
            if blocks.len() == 2 && nhc.is_some_and(|s| s < 0.1) {
                continue;
            }
            let aids = Aids {
                nhc,
                blocks,
                ..base
            };
            let run = drive_scaled(&imu, &fixes, initial, spec, aids, &times);
            let heading = heading_errors(&run, courses.iter().map(|c| c.1));
            let inside: Vec<f64> = heading
                .iter()
                .zip(&times)
                .filter(|(_, t)| outages.contains(**t))
                .map(|(h, _)| *h)
                .collect();
            let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
            let filter = metric(&outages, &run, &run.error);
            let sigma = rms(run.heading.iter().map(|h| h.2));
            println!(
                "{} states, NHC {nhc:?}: heading mean {:+.2} deg RMS {:.2} (σ {:.2}), in the outages \
                 mean {:+.2}",
                N + 3 * blocks.len(),
                mean(&heading).to_degrees(),
                rms(heading.iter().copied()).to_degrees(),
                rms(run.heading.iter().map(|h| h.2)).to_degrees(),
                mean(&inside).to_degrees()
            );
            print_metric("filter", &filter);
            results.push((
                blocks.len(),
                nhc,
                filter,
                rms(heading.iter().copied()),
                sigma,
            ));
        }
    }
    let find = |layout: usize, nhc: Option<f64>| {
        results
            .iter()
            .find(|r| r.0 == layout && r.1 == nhc)
            .unwrap()
    };
    let (none, tight, loose) = (find(0, None), find(0, Some(0.02)), find(0, Some(0.1)));
    // At 0.02 m/s the constraint is overconfident: the heading's σ (1.2 deg) is half its
    // error against the course (2.3 deg). At 0.1 m/s (half the rover's speed) it is not
    // (1.9 deg against 2.3, the course's own residual being 2.2), and it shortens every
    // outage's drift (measured: 0.77, 0.26, 0.62 m against 1.39, 2.64, 1.83 without).
    assert!(tight.3 > 1.5 * tight.4, "{} {}", tight.3, tight.4);
    assert!(
        loose.3 < loose.4 + 1f64.to_radians(),
        "{} {}",
        loose.3,
        loose.4
    );
    for (a, b) in loose.2.outages.iter().zip(&none.2.outages) {
        assert!(a.horizontal < 0.75 * b.horizontal, "{a:?} vs {b:?}");
    }
    // The gyro scale factors (18 states) change little on a rover that barely turns
    // (measured: 2.15 against 2.02 m without the NHC, 0.57 against 0.59 with it).
    for nhc in [None, Some(0.1)] {
        let (a, b) = (find(1, nhc).2.rms_horizontal, find(0, nhc).2.rms_horizontal);
        assert!(a < 1.15 * b, "NHC {nhc:?}: {a} vs {b}");
    }
}

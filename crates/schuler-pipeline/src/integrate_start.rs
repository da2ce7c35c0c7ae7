//! The in-motion start of an `integrate` job ([`InMotion`]): before the forward pass, the head
//! of the IMU file and the GNSS fixes with velocity go through the core's
//! [`InMotionStart`] until it finds the attitude; the job then starts there, its initial
//! one-sigmas from what was found (the samples before are not navigated).

use nalgebra::{SMatrix, Vector3};
use schuler::integration::start::{AntennaFix, InMotionStart, Started};
use schuler::integration::{IntegratorConfig, Measurement};
use schuler::navigation::{RateIncrements, Sample};
use schuler_io::{ImuBlock, ImuKind};

use crate::integrate_inputs::Measurements;
use crate::navigate::imu_reader;
use crate::{IntegrateJob, PipelineError};

/// Settings of the in-motion start (for sensors that cannot gyrocompass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InMotion {
    /// The GNSS speed from which the heading is taken \[m/s\].
    pub min_speed: f64,
    /// The largest mean body rate between the two fixes \[rad/s\].
    pub max_rate: f64,
    /// One-sigma of the sideslip: the body x axis off the velocity \[rad\].
    pub sigma_slip: f64,
}

impl Default for InMotion {
    /// 5 m/s, 0.02 rad/s (about 1 deg/s), a sideslip of 0.01 rad.
    fn default() -> Self {
        InMotion {
            min_speed: 5.0,
            max_rate: 0.02,
            sigma_slip: 0.01,
        }
    }
}

/// Rows per block of the head's read.
const BLOCK: usize = 8192;

/// The start of `job`'s IMU file from the GNSS measurements `measurements` (positions
/// followed by their velocities) with `settings`, the lever arm and the accelerometer bias of
/// the job's filter.
///
/// # Errors
/// [`PipelineError::BadOption`] naming `in_motion` when the GNSS file has no velocities; the
/// reader's; the core's on a sample or fix ([`PipelineError::Nav`] with the IMU file's line);
/// [`PipelineError::Setup`] with the core's explanation when the file ends before a start.
pub(crate) fn find(
    job: &IntegrateJob,
    measurements: &Measurements,
    settings: &InMotion,
) -> Result<Started, PipelineError> {
    let (imu, filter, rate_model) = (job.imu.as_path(), &job.filter, job.rate_model);
    let fixes = velocity_fixes(measurements);
    if fixes.is_empty() {
        return Err(PipelineError::bad_option(
            "in_motion",
            "the in-motion start takes its heading from the GNSS velocity, and the GNSS file has \
             none (contract CSV: v_n, v_e, v_d with sigma_v_n...; NMEA: RMC or VTG): give --init \
             with a heading or --align-first",
        ));
    }
    let a = &filter.spec.imu.accel;
    let accel_bias = a.bias.amax().hypot(a.bias_instability.amax());
    let mut start = InMotionStart::new(
        settings.min_speed,
        settings.max_rate,
        settings.sigma_slip,
        accel_bias,
        &filter.sensors.gnss_lever_arm,
    )
    .map_err(PipelineError::Setup)?;
    let mut reader = imu_reader(imu, &job.read, &job.compensation)?;
    let kind = reader.kind();
    let mut block = ImuBlock::default();
    let mut rates: Option<RateIncrements> = None;
    let mut next = 0;
    loop {
        let n = reader.read_block(&mut block, BLOCK)?;
        if n == 0 {
            return Err(PipelineError::Setup(start.finish()));
        }
        for k in 0..block.len() {
            let (t, line) = (block.t[k], block.rows[k]);
            let (gyro, accel) = (Vector3::from(block.gyro[k]), Vector3::from(block.accel[k]));
            let (dtheta, dv) = match (kind, rates.as_mut()) {
                (ImuKind::Rates, None) => {
                    let mut r = RateIncrements::new(rate_model, t);
                    r.observe(t, &gyro, &accel);
                    rates = Some(r);
                    continue;
                }
                (ImuKind::Rates, Some(r)) => r.increments(t, &gyro, &accel),
                _ => (gyro, accel),
            };
            while next < fixes.len() && fixes[next].t <= t {
                start
                    .fix(&fixes[next])
                    .map_err(|error| nav(imu, line, error))?;
                next += 1;
            }
            let sample = Sample::increments(t, dtheta, dv);
            if let Some(found) = start.push(&sample).map_err(|error| nav(imu, line, error))? {
                return Ok(found);
            }
        }
    }
}

fn nav(path: &std::path::Path, line: usize, error: schuler::Error) -> PipelineError {
    PipelineError::Nav {
        path: path.to_path_buf(),
        line,
        error,
    }
}

/// The GNSS fixes that have a velocity, in time order.
fn velocity_fixes(measurements: &Measurements) -> Vec<AntennaFix> {
    let mut out = Vec::new();
    let items = &measurements.items;
    for (k, m) in items.iter().enumerate() {
        let Measurement::GnssPosition {
            t,
            lat,
            lon,
            h,
            sigma_ned,
        } = m.measurement
        else {
            continue;
        };
        let velocity = items[k + 1..]
            .iter()
            .take_while(|n| n.measurement.t() == t)
            .find_map(|n| match n.measurement {
                Measurement::GnssVelocity { v_n, sigma, .. } => Some((v_n, sigma)),
                _ => None,
            });
        if let Some((v_n, sigma)) = velocity {
            out.push(AntennaFix {
                t,
                position: Vector3::new(lat, lon, h),
                sigma_position: sigma_ned,
                v_n,
                sigma_velocity: sigma,
            });
        }
    }
    out
}

/// `filter` started from `found`: the position and velocity one-sigmas found, the attitude
/// covariance with the biases' own (uncorrelated) beside it.
pub(crate) fn started_filter(filter: &IntegratorConfig, found: &Started) -> IntegratorConfig {
    let mut f = *filter;
    f.spec.position = found.sigma_position;
    f.spec.velocity = found.sigma_velocity;
    let mut p = SMatrix::<f64, 9, 9>::zeros();
    p.fixed_view_mut::<3, 3>(0, 0).copy_from(&found.p_attitude);
    let (g, a) = (&filter.spec.imu.gyro, &filter.spec.imu.accel);
    for k in 0..3 {
        p[(3 + k, 3 + k)] = g.bias[k].hypot(g.bias_instability[k]).powi(2);
        p[(6 + k, 6 + k)] = a.bias[k].hypot(a.bias_instability[k]).powi(2);
    }
    f.initial_attitude_bias_covariance = Some(p);
    f
}

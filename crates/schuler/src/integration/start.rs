//! [`InMotionStart`]: the start of a run from the IMU and GNSS streams alone, for sensors that
//! cannot gyrocompass — [`super::init::InMotionInit`] fed sample by sample with the GNSS
//! velocity fixes as they fall between the samples, and the filter's initial one-sigmas from
//! what it found.
//!
//! A fix at `t_f` is taken at the first sample at or after it, `t_s` (`t_s − t_f` below one
//! sampling interval): its position moved by `v (t_s − t_f)`. The fix is of the antenna; the
//! lever arm cannot be removed before the attitude is known, so the initial position's
//! one-sigma is the fix's combined with the lever arm's length (`hypot`), and the filter takes
//! it from there. The velocity's one-sigma is the fix's (the lever arm's rotation term
//! `ω × l` is small on the straight interval the start waits for), the attitude's covariance
//! the two-vector solution's.
//! If the stream ends before the vehicle has moved fast and straight enough, [`InMotionStart::
//! finish`] says so and what to give instead.

use nalgebra::{Matrix3, Vector3};

use super::init::{InMotionInit, InitialAttitude, VelocityFix};
use crate::error::{Error, Result};
use crate::navigation::{NavState, Sample};

/// What the in-motion start found: the initial state and its one-sigmas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Started {
    /// The state at the sample the start was found at.
    pub state: NavState,
    /// One-sigmas of the position north, east, down \[m\].
    pub sigma_position: Vector3<f64>,
    /// One-sigmas of the velocity NED \[m/s\].
    pub sigma_velocity: Vector3<f64>,
    /// Covariance of the attitude error `φ` NED \[rad²\].
    pub p_attitude: Matrix3<f64>,
}

/// A GNSS fix with velocity at the antenna, for [`InMotionStart::fix`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntennaFix {
    /// Time \[s\] in the IMU's clock.
    pub t: f64,
    /// Latitude, longitude \[rad\], height \[m\].
    pub position: Vector3<f64>,
    /// One-sigmas of the position north, east, down \[m\].
    pub sigma_position: Vector3<f64>,
    /// NED velocity \[m/s\].
    pub v_n: Vector3<f64>,
    /// One-sigmas of the velocity \[m/s\].
    pub sigma_velocity: Vector3<f64>,
}

/// The in-motion start (module docs).
#[derive(Debug, Clone)]
pub struct InMotionStart {
    init: InMotionInit,
    lever_arm: f64,
    pending: Option<AntennaFix>,
    fixes: usize,
    fastest: f64,
    samples: usize,
}

impl InMotionStart {
    /// A start waiting for `min_speed` \[m/s\] and a mean body rate below `max_rate` \[rad/s\]
    /// between two fixes (sideslip one-sigma `sigma_slip` \[rad\], accelerometer bias one-sigma
    /// `accel_bias` \[m/s²\]), the antenna `lever_arm` \[m\] from the IMU.
    ///
    /// # Errors
    /// Those of [`InMotionInit::new`]; [`Error::NonFinite`] naming `"lever_arm"`.
    pub fn new(
        min_speed: f64,
        max_rate: f64,
        sigma_slip: f64,
        accel_bias: f64,
        lever_arm: &Vector3<f64>,
    ) -> Result<Self> {
        crate::error::check_all_finite("lever_arm", lever_arm.iter())?;
        Ok(InMotionStart {
            init: InMotionInit::new(min_speed, max_rate, sigma_slip, accel_bias)?,
            lever_arm: lever_arm.norm(),
            pending: None,
            fixes: 0,
            fastest: 0.0,
            samples: 0,
        })
    }

    /// Take a fix (time order; before the sample it falls before is pushed).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `"fix"` when a fix is still waiting for its sample (two fixes
    /// within one sampling interval).
    pub fn fix(&mut self, fix: &AntennaFix) -> Result<()> {
        if self.pending.is_some() {
            return Err(Error::invalid(
                "fix",
                format!(
                    "the fix at {} s comes before the sample of the previous one: fixes closer \
                     than the IMU's sampling interval",
                    fix.t
                ),
            ));
        }
        self.pending = Some(*fix);
        Ok(())
    }

    /// Take the next IMU sample; returns the start once found (the state at this sample).
    ///
    /// # Errors
    /// Those of [`InMotionInit::push`] and [`InMotionInit::fix`] (naming the fix's field).
    pub fn push(&mut self, sample: &Sample) -> Result<Option<Started>> {
        self.init.push(sample)?;
        self.samples += 1;
        let Some(fix) = self.pending else {
            return Ok(None);
        };
        if fix.t > sample.t {
            return Ok(None);
        }
        self.pending = None;
        self.fixes += 1;
        self.fastest = self.fastest.max(fix.v_n.norm());
        let dt = sample.t - fix.t;
        let moved = crate::earth::WGS84.radii(fix.position.x);
        let position = Vector3::new(
            fix.position.x + fix.v_n.x * dt / (moved.0 + fix.position.z),
            fix.position.y + fix.v_n.y * dt / ((moved.1 + fix.position.z) * fix.position.x.cos()),
            fix.position.z - fix.v_n.z * dt,
        );
        let found = self.init.fix(&VelocityFix {
            t: sample.t,
            position,
            v_n: fix.v_n,
            sigma_v: fix.sigma_velocity.amax(),
        })?;
        Ok(found.map(|a: InitialAttitude| Started {
            state: a.state,
            sigma_position: fix.sigma_position.map(|s| s.hypot(self.lever_arm)),
            sigma_velocity: fix.sigma_velocity,
            p_attitude: a.p_attitude,
        }))
    }

    /// After the last sample without a start: the error that says why and what to give.
    pub fn finish(&self) -> Error {
        Error::invalid(
            "in_motion",
            format!(
                "no in-motion start in {} samples and {} GNSS velocity fixes (fastest {:.2} \
                 m/s): the vehicle never moved fast and straight enough for a heading from \
                 the GNSS velocity; give an initial state with its heading (--init), align at \
                 rest (--align-first, for an IMU that can gyrocompass), or lower the minimum \
                 speed",
                self.samples, self.fixes, self.fastest
            ),
        )
    }
}

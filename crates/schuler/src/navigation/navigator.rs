//! The streaming navigator: one IMU sample per call, a navigation state per completed update.

use nalgebra::{Matrix3, Vector3};

use super::body::BodyAccumulator;
use super::compensation::{Compensation, RateHistory};
use super::config::{AltitudeReference, Mechanization, NavConfig, PositionUpdate, Vertical};
use super::esg::EsgFrame;
use super::inertial::InertialFrame;
use super::local_level::{LocalLevel, Settings};
use super::state::NavState;
use super::vertical::{vertical_gradient, DampingGains};
use super::wander::WanderAzimuth;
use crate::attitude::double_vector_covariance;
use crate::earth::position_matrix;
use crate::error::{check_finite, Error, Result, Row};

/// The geographic-frame (NED) strapdown navigator of the [module docs](super).
///
/// [`NavConfig::mechanization`] selects the navigation frame the same increments are
/// integrated in ([`Mechanization::Inertial`]: the inertial frame of [`super::inertial`]);
/// every one gives the same [`NavState`]. [`Mechanization::Esg`] takes the accelerometers and
/// two spin-axis readouts instead of the gyros ([`Navigator::set_esg_reference`],
/// [`Navigator::step_esg_at`]; [`super::esg`]).
///
/// Feed it one sample at a time with [`Navigator::step`] (or [`Navigator::step_at`],
/// [`Navigator::step_with_altitude`], [`Navigator::step_counts`]); every
/// `config.algorithm.samples()` samples it completes an update and returns the new state. The
/// whole navigator is a plain `Copy` value of about 1.9 kB with no heap storage, and a step
/// allocates nothing (only an error message does).
///
/// A step that fails (bad input, or an update that would reach the pole) leaves the navigator
/// exactly as it was.
///
/// ```
/// use nalgebra::{Quaternion, Vector3};
/// use schuler::earth::{normal_gravity, omega_ie_n, WGS84};
/// use schuler::navigation::{NavConfig, NavState, Navigator, Compensation};
/// let lat = 55_f64.to_radians();
/// let initial = NavState {
///     t: 0.0, lat, lon: 0.2, h: 0.0, v_n: Vector3::zeros(), q_nb: Quaternion::identity(),
/// };
/// let mut nav = Navigator::new(initial, NavConfig::default(), Compensation::none())?;
/// // At rest, level and pointing north, the body axes are the NED axes.
/// let dt = 0.01;
/// let dtheta = omega_ie_n(&WGS84, lat) * dt;
/// let dv = Vector3::new(0.0, 0.0, -normal_gravity(lat, 0.0) * dt);
/// for _ in 0..1000 {
///     nav.step(dt, &dtheta, &dv)?;
/// }
/// let s = nav.state();
/// assert!((s.t - 10.0).abs() < 1e-9 && s.v_n.norm() < 1e-12 && (s.lat - lat).abs() < 1e-15);
/// # Ok::<(), schuler::Error>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Navigator {
    settings: Settings,
    compensation: Compensation,
    /// The compensated mean rates of the previous samples, for the size effect's angular
    /// acceleration ([`Compensation::apply_tracked`]).
    previous_rate: RateHistory,
    body: BodyAccumulator,
    mech: Mech,
    /// Latest external altitude \[m\].
    altitude: Option<f64>,
    /// Time of the last completed update and of the last sample \[s\].
    t_update: f64,
    t_sample: f64,
    updates: u64,
    /// `υ = ΣΔv` of the samples since the last completed update \[m/s\].
    upsilon: Vector3<f64>,
    /// `α`, `υ` and `T` of the last completed update (zeros before the first).
    last_sums: UpdateSums,
}

/// The compensated sums `α = ΣΔθ` \[rad\], `υ = ΣΔv` \[m/s\] and the length `T` \[s\] of an
/// update.
#[derive(Debug, Clone, Copy, PartialEq)]
struct UpdateSums {
    alpha: Vector3<f64>,
    upsilon: Vector3<f64>,
    interval: f64,
}

impl Navigator {
    /// A navigator starting from `initial` at time `initial.t`, configured by `config`, with
    /// the instrument errors of `compensation` removed from every sample.
    ///
    /// With [`Vertical::Hold`] the initial height and down velocity are replaced by the held
    /// height and 0. The damping gains of [`Vertical::Damped2`] and [`Vertical::Damped3`] use
    /// the vertical gravity gradient at the initial position ([`vertical_gradient`]).
    ///
    /// # Errors
    /// Those of [`NavState::checked_for`] the configured mechanization (for the geographic
    /// frame, naming `"lat"` within 0.1 deg of a pole: use the wander-azimuth or inertial
    /// navigator) and [`NavConfig::check`].
    pub fn new(initial: NavState, config: NavConfig, compensation: Compensation) -> Result<Self> {
        let initial = initial.checked_for(config.mechanization)?;
        config.check()?;
        let (gains, time_constant) = match config.vertical {
            Vertical::Damped2 { time_constant, .. } => (
                Some(DampingGains::second_order(
                    time_constant,
                    vertical_gradient(&config.gravity, initial.lat, initial.h),
                )?),
                time_constant,
            ),
            Vertical::Damped3 { time_constant, .. } => (
                Some(DampingGains::third_order(
                    time_constant,
                    vertical_gradient(&config.gravity, initial.lat, initial.h),
                )?),
                time_constant,
            ),
            _ => (None, f64::INFINITY),
        };
        Ok(Navigator {
            settings: Settings {
                config,
                gains,
                time_constant,
            },
            compensation,
            previous_rate: RateHistory::new(),
            body: BodyAccumulator::new(&config.algorithm)?,
            mech: Mech::new(&initial, &config),
            altitude: None,
            t_update: initial.t,
            t_sample: initial.t,
            updates: 0,
            upsilon: Vector3::zeros(),
            last_sums: UpdateSums {
                alpha: Vector3::zeros(),
                upsilon: Vector3::zeros(),
                interval: 0.0,
            },
        })
    }

    /// Take the next IMU sample: increments `dtheta_b` \[rad\] and `dv_b` \[m/s\] over the
    /// interval `(t, t + dt]` after the previous sample, as computed by the IMU (compensated
    /// here by the navigator's [`Compensation`]). Returns the new state when the sample
    /// completes an update, else `None`. The sample time advances by `dt`.
    ///
    /// # Errors
    /// - [`Error::Invalid`] naming `"dt"` unless it is positive and finite;
    /// - [`Error::NonFinite`] naming `"dtheta"` or `"dv"`;
    /// - those of the update: [`Error::Invalid`] naming `"lat"` when it would come within
    ///   0.1 deg of a pole (use the wander-azimuth or inertial navigator), `"altitude"` when a
    ///   damped channel with an external reference has none, `"time_constant"` when the
    ///   damping time constant is below 10 update intervals.
    ///
    /// On error nothing changes.
    pub fn step(
        &mut self,
        dt: f64,
        dtheta_b: &Vector3<f64>,
        dv_b: &Vector3<f64>,
    ) -> Result<Option<NavState>> {
        check_dt(dt)?;
        self.advance(dt, self.t_sample + dt, dtheta_b, dv_b, self.altitude)
    }

    /// [`Navigator::step`] for the sample ending at time `t` \[s\]: `dt = t - t_prev` with
    /// `t_prev` the previous sample's time (the initial time before the first), and the sample
    /// time becomes exactly `t`. The batch functions ([`Navigator::run`],
    /// [`super::navigate`]) call this for every row.
    ///
    /// # Errors
    /// As [`Navigator::step`]; `"t"` when it is not finite or not after the previous sample.
    pub fn step_at(
        &mut self,
        t: f64,
        dtheta_b: &Vector3<f64>,
        dv_b: &Vector3<f64>,
    ) -> Result<Option<NavState>> {
        let dt = self.check_time(t)?;
        self.advance(dt, t, dtheta_b, dv_b, self.altitude)
    }

    /// [`Navigator::step`] with the external altitude `altitude` \[m\] (a barometer reading at
    /// the end of the sample) for a damped vertical channel with
    /// [`AltitudeReference::External`].
    ///
    /// # Errors
    /// As [`Navigator::step`]; [`Error::NonFinite`] naming `"altitude"`, or [`Error::Invalid`]
    /// naming `"altitude"` when the vertical channel takes no external altitude (free, held,
    /// or damped to a constant).
    pub fn step_with_altitude(
        &mut self,
        dt: f64,
        dtheta_b: &Vector3<f64>,
        dv_b: &Vector3<f64>,
        altitude: f64,
    ) -> Result<Option<NavState>> {
        check_dt(dt)?;
        self.check_altitude(altitude)?;
        self.advance(dt, self.t_sample + dt, dtheta_b, dv_b, Some(altitude))
    }

    /// [`Navigator::step_at`] with the external altitude, as
    /// [`Navigator::step_with_altitude`].
    ///
    /// # Errors
    /// As [`Navigator::step_at`] and [`Navigator::step_with_altitude`].
    pub fn step_at_with_altitude(
        &mut self,
        t: f64,
        dtheta_b: &Vector3<f64>,
        dv_b: &Vector3<f64>,
        altitude: f64,
    ) -> Result<Option<NavState>> {
        self.check_altitude(altitude)?;
        let dt = self.check_time(t)?;
        self.advance(dt, t, dtheta_b, dv_b, Some(altitude))
    }

    /// [`Navigator::step`] from pulse counts `gyro_counts` and `accel_counts` (per axis; see
    /// [`Compensation::from_counts`]: counts times the stored scale factors, then the
    /// compensation).
    ///
    /// # Errors
    /// As [`Navigator::step`]; those of [`Compensation::from_counts`] (no stored scale
    /// factors); [`Error::NonFinite`] naming `"gyro_counts"` or `"accel_counts"`.
    pub fn step_counts(
        &mut self,
        dt: f64,
        gyro_counts: &Vector3<f64>,
        accel_counts: &Vector3<f64>,
    ) -> Result<Option<NavState>> {
        check_dt(dt)?;
        check_vector("gyro_counts", gyro_counts)?;
        check_vector("accel_counts", accel_counts)?;
        let (dtheta, dv) = self.compensation.from_counts_tracked(
            gyro_counts,
            accel_counts,
            dt,
            &mut self.previous_rate,
        )?;
        self.advance_compensated(dt, self.t_sample + dt, &dtheta, &dv, self.altitude)
    }

    /// [`Navigator::step_counts`] for the sample ending at time `t`, with an optional external
    /// altitude (the batch path).
    ///
    /// # Errors
    /// As [`Navigator::step_at`], [`Navigator::step_counts`] and, with an altitude,
    /// [`Navigator::step_with_altitude`].
    pub fn step_counts_at(
        &mut self,
        t: f64,
        gyro_counts: &Vector3<f64>,
        accel_counts: &Vector3<f64>,
        altitude: Option<f64>,
    ) -> Result<Option<NavState>> {
        let dt = self.check_time(t)?;
        if let Some(h) = altitude {
            self.check_altitude(h)?;
        }
        check_vector("gyro_counts", gyro_counts)?;
        check_vector("accel_counts", accel_counts)?;
        let (dtheta, dv) = self.compensation.from_counts_tracked(
            gyro_counts,
            accel_counts,
            dt,
            &mut self.previous_rate,
        )?;
        self.advance_compensated(dt, t, &dtheta, &dv, altitude.or(self.altitude))
    }

    /// Fix the inertial directions of the ESG spin axes ([`Mechanization::Esg`],
    /// [`super::esg`]) from their body-frame readouts `a_b0`, `b_b0` (unit) at the initial
    /// time: `a_i = C_b^i(t_0) a_b0`, `b_i = C_b^i(t_0) b_b0` with
    /// `C_b^i(t_0) = C_e^n(t_0)^T C_b^n(t_0)` of the initial state (the `i` frame is `e` at
    /// `t_0`). Must be called before the first sample.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `"mechanization"` for another mechanization,
    /// `"esg_reference"` after the first sample; those of
    /// [`crate::attitude::double_vector_attitude`] naming `"a_b"` or `"b_b"` (not finite,
    /// not unit, or the two within 1 deg of parallel). On error nothing changes.
    pub fn set_esg_reference(&mut self, a_b0: &Vector3<f64>, b_b0: &Vector3<f64>) -> Result<()> {
        let started = self.updates > 0 || self.body.buffered() > 0;
        match &mut self.mech {
            Mech::Esg(m) => {
                if started {
                    return Err(Error::invalid(
                        "esg_reference",
                        "the spin-axis reference is fixed at the initial time, before the first \
                         sample",
                    ));
                }
                m.set_reference(a_b0, b_b0)
            }
            _ => Err(not_esg(self.settings.config.mechanization)),
        }
    }

    /// Take the next sample of the ESG navigator ([`Mechanization::Esg`], [`super::esg`]):
    /// the accelerometers' velocity increment `dv_b` \[m/s\] over `(t_prev, t]` and the spin
    /// axes `a_b`, `b_b` (unit, body axes) read at the sample's end `t` \[s\]. The attitude
    /// `C_b^i(t)` is the double-vector solution of the readouts; the rotation from the last
    /// readout attitude drives the inertial-frame velocity update as the gyro increment would,
    /// and after each completed update the attitude is reset to the readout attitude. Returns
    /// the new state when the sample completes an update.
    ///
    /// # Errors
    /// - [`Error::Invalid`] naming `"mechanization"` for another mechanization,
    ///   `"esg_reference"` before [`Navigator::set_esg_reference`];
    /// - those of [`crate::attitude::double_vector_attitude`] naming `"a_b"` or `"b_b"` (not
    ///   finite, not unit to 1e-6, or the two within 1 deg of parallel or antiparallel);
    /// - as [`Navigator::step_at`] for `"t"`, `"dv"` and the update.
    ///
    /// On error nothing changes.
    pub fn step_esg_at(
        &mut self,
        t: f64,
        dv_b: &Vector3<f64>,
        a_b: &Vector3<f64>,
        b_b: &Vector3<f64>,
    ) -> Result<Option<NavState>> {
        let (q_ib, dtheta) = match &self.mech {
            Mech::Esg(m) => m.attitude(a_b, b_b)?,
            _ => return Err(not_esg(self.settings.config.mechanization)),
        };
        let dt = self.check_time(t)?;
        check_vector("dv", dv_b)?;
        let (_, dv) = self.compensation.apply(&Vector3::zeros(), dv_b, dt);
        if let Mech::Esg(m) = &mut self.mech {
            m.set_pending(&q_ib);
        }
        let result = self.advance_body(dt, t, &dtheta, &dv, self.altitude)?;
        if let Mech::Esg(m) = &mut self.mech {
            m.commit();
        }
        Ok(result)
    }

    /// The covariance \[rad²\] of the ESG attitude error (a small rotation in body axes) for
    /// readout noise `sigma` \[rad\] per axis of tilt on both rotors, at the geometry of the
    /// last readout attitude (the spin axes' reference directions turned into body axes by
    /// it): [`crate::attitude::double_vector_covariance`]. `None` for another
    /// mechanization or before the reference is set.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `"sigma"` unless it is positive and finite.
    pub fn esg_covariance(&self, sigma: f64) -> Result<Option<Matrix3<f64>>> {
        match &self.mech {
            Mech::Esg(m) => match m.axes_b() {
                Some((a_b, b_b)) => double_vector_covariance(&a_b, &b_b, sigma, sigma).map(Some),
                None => Ok(None),
            },
            _ => Ok(None),
        }
    }

    /// The state after the last completed update (the initial state before the first).
    pub fn state(&self) -> NavState {
        self.mech.state(self.t_update)
    }

    /// The position matrix `C_e^n` (seed eq 4) of the current state: the propagated matrix with
    /// [`PositionUpdate::PositionMatrix`], else built from latitude and longitude; for the
    /// wander-azimuth mechanization `C_w^n C_e^w` with the propagated `C_e^w` and the wander
    /// angle of [`Navigator::wander_angle`] (at a pole, the `n` frame of longitude 0); for the
    /// inertial mechanization built from the latitude and longitude of its output.
    pub fn position_matrix(&self) -> Matrix3<f64> {
        match &self.mech {
            Mech::LocalLevel(m) => match self.settings.config.position {
                PositionUpdate::PositionMatrix => m.c_ne,
                PositionUpdate::LatLon => position_matrix(m.lat, m.lon),
            },
            Mech::Wander(m) => {
                let (s, c) = m.wander_angle().sin_cos();
                let c_nw = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
                c_nw * m.c_we()
            }
            Mech::Inertial(m) => position_matrix(m.lat, m.lon),
            Mech::Esg(m) => position_matrix(m.inertial.lat, m.inertial.lon),
        }
    }

    /// The wander angle `α` \[rad\] in `(-pi, pi]` of the wander-azimuth mechanization: the
    /// azimuth of the wander frame's x axis east of north, 0 at the initial time (at a pole,
    /// from the meridian of longitude 0); `None` for the other mechanizations. The true heading
    /// is the wander-frame heading plus `α`.
    pub fn wander_angle(&self) -> Option<f64> {
        match &self.mech {
            Mech::Wander(m) => Some(m.wander_angle()),
            _ => None,
        }
    }

    /// The third-order damping loop's correction to the down acceleration `a_c` \[m/s^2\]
    /// (0 for the other vertical modes): the estimate of the vertical accelerometer (or
    /// gravity) error, see [`super::vertical`].
    pub fn accel_correction(&self) -> f64 {
        match &self.mech {
            Mech::LocalLevel(m) => m.accel_correction,
            Mech::Wander(m) => m.accel_correction,
            Mech::Inertial(m) => m.accel_correction,
            Mech::Esg(m) => m.inertial.accel_correction,
        }
    }

    /// The mean body rate `ω_ib^b = α/T` \[rad/s\] and mean specific force `f^b = υ/T`
    /// \[m/s^2\] over the last completed update, from the compensated increments
    /// (`α = ΣΔθ`, `υ = ΣΔv` of its samples, `T` its length; body axes of each instant, as the
    /// sensors integrate). NaN before the first update. The control information of
    /// [`super::ControlParameters`].
    pub fn last_update_means(&self) -> (Vector3<f64>, Vector3<f64>) {
        if self.updates == 0 {
            return (Vector3::repeat(f64::NAN), Vector3::repeat(f64::NAN));
        }
        let inv = 1.0 / self.last_sums.interval;
        (self.last_sums.alpha * inv, self.last_sums.upsilon * inv)
    }

    /// The damping gains in use (`None` unless the vertical channel is damped).
    pub fn damping_gains(&self) -> Option<DampingGains> {
        self.settings.gains
    }

    /// The configuration.
    pub fn config(&self) -> &NavConfig {
        &self.settings.config
    }

    /// The instrument-error compensation.
    pub fn compensation(&self) -> &Compensation {
        &self.compensation
    }

    /// Time of the last sample taken \[s\].
    pub fn sample_time(&self) -> f64 {
        self.t_sample
    }

    /// Number of completed updates.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Samples per update.
    pub fn samples_per_update(&self) -> usize {
        self.body.samples()
    }

    /// Samples taken since the last completed update.
    pub fn buffered_samples(&self) -> usize {
        self.body.buffered()
    }

    /// How many updates `samples` more samples will complete.
    pub fn updates_after(&self, samples: usize) -> usize {
        (self.body.buffered() + samples) / self.body.samples()
    }

    fn check_time(&self, t: f64) -> Result<f64> {
        let dt = t - self.t_sample;
        if t.is_finite() && dt > 0.0 {
            Ok(dt)
        } else {
            Err(Error::invalid(
                "t",
                format!(
                    "sample time {t} s must be finite and after the previous sample at {} s",
                    self.t_sample
                ),
            ))
        }
    }

    fn check_altitude(&self, altitude: f64) -> Result<()> {
        check_finite("altitude", altitude)?;
        match self.settings.config.vertical {
            Vertical::Damped2 {
                reference: AltitudeReference::External,
                ..
            }
            | Vertical::Damped3 {
                reference: AltitudeReference::External,
                ..
            } => Ok(()),
            other => Err(Error::invalid(
                "altitude",
                format!(
                    "the vertical channel ({other:?}) takes no external altitude; configure a \
                     damped loop with AltitudeReference::External"
                ),
            )),
        }
    }

    #[inline]
    fn advance(
        &mut self,
        dt: f64,
        t_sample: f64,
        dtheta_b: &Vector3<f64>,
        dv_b: &Vector3<f64>,
        altitude: Option<f64>,
    ) -> Result<Option<NavState>> {
        check_vector("dtheta", dtheta_b)?;
        check_vector("dv", dv_b)?;
        let (dtheta, dv) =
            self.compensation
                .apply_tracked(dtheta_b, dv_b, dt, &mut self.previous_rate);
        self.advance_compensated(dt, t_sample, &dtheta, &dv, altitude)
    }

    /// The gyro path of every `step*` method: refused for the ESG mechanization, which takes
    /// its rotation from the readouts ([`Navigator::step_esg_at`]).
    #[inline]
    fn advance_compensated(
        &mut self,
        dt: f64,
        t_sample: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
        altitude: Option<f64>,
    ) -> Result<Option<NavState>> {
        if let Mech::Esg(_) = self.mech {
            return Err(gyro_step_on_esg());
        }
        self.advance_body(dt, t_sample, dtheta, dv, altitude)
    }

    #[inline]
    fn advance_body(
        &mut self,
        dt: f64,
        t_sample: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
        altitude: Option<f64>,
    ) -> Result<Option<NavState>> {
        let pending = self.body.prepare(dt, dtheta, dv);
        let upsilon = self.upsilon + dv;
        let result = match &pending.update {
            Some(update) => {
                self.mech.update(&self.settings, update, altitude)?;
                self.t_update = t_sample;
                self.updates += 1;
                self.last_sums = UpdateSums {
                    alpha: update.alpha,
                    upsilon,
                    interval: update.interval,
                };
                self.upsilon = Vector3::zeros();
                Some(self.mech.state(t_sample))
            }
            None => {
                self.upsilon = upsilon;
                None
            }
        };
        self.body.commit(&pending);
        self.t_sample = t_sample;
        self.altitude = altitude;
        Ok(result)
    }
}

/// The mechanization of [`NavConfig::mechanization`]: one state per navigation frame, the same
/// interface (`update` with the body increments of an update, `state` as a [`NavState`]).
#[derive(Debug, Clone, Copy)]
enum Mech {
    LocalLevel(LocalLevel),
    Wander(WanderAzimuth),
    Inertial(InertialFrame),
    Esg(EsgFrame),
}

impl Mech {
    fn new(initial: &NavState, config: &NavConfig) -> Self {
        match config.mechanization {
            Mechanization::LocalLevel => Mech::LocalLevel(LocalLevel::new(initial, config)),
            Mechanization::WanderAzimuth => Mech::Wander(WanderAzimuth::new(initial, config)),
            Mechanization::Inertial => Mech::Inertial(InertialFrame::new(initial, config)),
            Mechanization::Esg => Mech::Esg(EsgFrame::new(initial, config)),
        }
    }

    /// The geographic frame's update is inlined into the step; the others are called out of
    /// line ([`out_of_line`]) with their own copy of the increments. Passing them the address
    /// of the accumulator's result instead (or inlining them) keeps the step from holding its
    /// sample in registers and costs the geographic frame 3-4 % per sample
    /// (`benches/navigation.rs`).
    #[inline]
    fn update(
        &mut self,
        settings: &Settings,
        body: &super::body::BodyUpdate,
        altitude: Option<f64>,
    ) -> Result<()> {
        let copy = *body;
        match self {
            Mech::LocalLevel(m) => m.update(settings, body, altitude),
            Mech::Wander(m) => out_of_line(move || m.update(settings, &copy, altitude)),
            Mech::Inertial(m) => out_of_line(move || m.update(settings, &copy, altitude)),
            Mech::Esg(m) => out_of_line(move || m.update(settings, &copy, altitude)),
        }
    }

    #[inline]
    fn state(&self, t: f64) -> NavState {
        match self {
            Mech::LocalLevel(m) => m.state(t),
            Mech::Wander(m) => out_of_line(|| m.state(t)),
            Mech::Inertial(m) => out_of_line(|| m.state(t)),
            Mech::Esg(m) => out_of_line(|| m.state(t)),
        }
    }
}

#[cold]
#[inline(never)]
fn gyro_step_on_esg() -> Error {
    Error::invalid(
        "mechanization",
        "the esg mechanization takes its attitude from the spin-axis readouts: use \
         Navigator::step_esg_at, not the gyro steps",
    )
}

#[cold]
#[inline(never)]
fn not_esg(mechanization: Mechanization) -> Error {
    Error::invalid(
        "mechanization",
        format!(
            "spin-axis readouts are for the esg mechanization, this navigator is \
             {mechanization}"
        ),
    )
}

/// `f()`, never inlined, and marked cold so that the step keeps the geographic frame's path
/// free of the spills a call needs; the call itself costs a few nanoseconds per update of the
/// other mechanizations (their own code is compiled as usual).
#[cold]
#[inline(never)]
fn out_of_line<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[inline]
fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(bad_dt(dt))
    }
}

#[cold]
#[inline(never)]
fn bad_dt(dt: f64) -> Error {
    Error::invalid(
        "dt",
        format!("the sample interval must be positive and finite, got {dt} s"),
    )
}

#[inline]
fn check_vector(arg: &'static str, v: &Vector3<f64>) -> Result<()> {
    if v.x.is_finite() && v.y.is_finite() && v.z.is_finite() {
        Ok(())
    } else {
        Err(non_finite(arg, v))
    }
}

#[cold]
#[inline(never)]
fn non_finite(arg: &'static str, v: &Vector3<f64>) -> Error {
    let value = v
        .iter()
        .copied()
        .find(|x| !x.is_finite())
        .unwrap_or(f64::NAN);
    Error::NonFinite {
        arg,
        row: Row(None),
        value,
    }
}

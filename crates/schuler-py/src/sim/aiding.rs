//! The aiding sensors simulated beside the IMU: barometer, ESG readouts, GNSS fixes and the
//! wheel odometer, from their dicts or tuples, and the GNSS and odometer columns.

use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use schuler::analysis::outages::Outages;
use schuler::sim::aiding::{Barometer, BarometerSim, EsgRotors, EsgSim};
use schuler::sim::gnss::{Gnss, GnssSim};
use schuler::sim::odometer::{Odometer, OdometerSim};
use schuler::sim::trajectory::Trajectory;
use schuler::sim::TruthState;

use super::{array2, vec3};
use crate::convert::{get_vec3, unknown_keys};
use crate::errors::to_py;

/// ESG arguments: spin axes a and b in i, readout noise [rad], drift rate [rad/s], seed.
pub(crate) type EsgArgs = ([f64; 3], [f64; 3], f64, f64, u64);

/// The aiding sensors simulated beside the IMU.
#[derive(Default)]
pub(crate) struct Aiding {
    pub(crate) baro: Option<BarometerSim>,
    pub(crate) esg: Option<EsgSim>,
    gnss: Option<GnssSim>,
    odometer: Option<OdometerSim>,
    fixes: GnssColumns,
    readings: Vec<[f64; 4]>,
}

/// The fixes made so far, column by column.
#[derive(Default)]
struct GnssColumns {
    t: Vec<f64>,
    t_valid: Vec<f64>,
    llh: Vec<f64>,
    v_n: Vec<f64>,
    sigma_position: Vec<f64>,
    sigma_velocity: Vec<f64>,
    position_error: Vec<f64>,
    velocity_error: Vec<f64>,
    outlier: Vec<f64>,
}

impl Aiding {
    pub(crate) fn new(
        py: Python<'_>,
        baro: Option<[f64; 4]>,
        esg: Option<EsgArgs>,
    ) -> PyResult<Self> {
        let baro = match baro {
            Some([noise, bias, lag, seed]) => Some(
                BarometerSim::new(Barometer {
                    noise,
                    bias,
                    lag,
                    seed: seed as u64,
                })
                .map_err(|e| to_py(py, &e))?,
            ),
            None => None,
        };
        let esg = match esg {
            Some((a, b, readout_noise, drift_rate, seed)) => Some(
                EsgSim::new(EsgRotors {
                    axis_a_i: Vector3::from(a),
                    axis_b_i: Vector3::from(b),
                    readout_noise,
                    drift_rate,
                    seed,
                })
                .map_err(|e| to_py(py, &e))?,
            ),
            None => None,
        };
        Ok(Aiding {
            baro,
            esg,
            ..Default::default()
        })
    }

    /// Add the GNSS receiver of a `gnss` dict and the odometer of an `odometer` dict.
    pub(crate) fn with_gnss_odometer(
        mut self,
        gnss: Option<&Bound<'_, PyDict>>,
        odometer: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        if let Some(d) = gnss {
            let g = gnss_from_dict(d)?;
            self.gnss = Some(GnssSim::new(g).map_err(|e| to_py(d.py(), &e))?);
        }
        if let Some(d) = odometer {
            let o = odometer_from_dict(d)?;
            self.odometer = Some(OdometerSim::new(o).map_err(|e| to_py(d.py(), &e))?);
        }
        Ok(self)
    }

    /// Whether a receiver or an odometer is simulated.
    pub(crate) fn has_gnss_or_odometer(&self) -> bool {
        self.gnss.is_some() || self.odometer.is_some()
    }

    /// Feed the truth to the GNSS receiver and the odometer; the body rate comes from the
    /// trajectory, evaluated only when a fix or reading needs it.
    pub(crate) fn push_gnss_odometer(&mut self, state: &TruthState, trajectory: &Trajectory) {
        let omega = |t: f64| trajectory.motion(t).kinematics.omega_nb_b;
        if let Some(sim) = self.gnss.as_mut() {
            if sim.is_due(state.t) {
                let omega_nb_b = if sim.gnss().lever_arm_b == Vector3::zeros() {
                    Vector3::zeros()
                } else {
                    omega(state.t)
                };
                if let Some(f) = sim.measure(state, &omega_nb_b) {
                    let c = &mut self.fixes;
                    c.t.push(f.t);
                    c.t_valid.push(f.t_valid);
                    c.llh.extend_from_slice(&[f.lat, f.lon, f.h]);
                    c.v_n.extend_from_slice(&vec3(&f.v_n));
                    c.sigma_position
                        .extend_from_slice(&vec3(&f.sigma_position_n));
                    c.sigma_velocity
                        .extend_from_slice(&vec3(&f.sigma_velocity_n));
                    c.position_error
                        .extend_from_slice(&vec3(&f.position_error_n));
                    c.velocity_error
                        .extend_from_slice(&vec3(&f.velocity_error_n));
                    c.outlier.push(if f.outlier { 1.0 } else { 0.0 });
                }
            } else {
                sim.measure(state, &Vector3::zeros()); // starts the epoch count
            }
        }
        if let Some(sim) = self.odometer.as_mut() {
            let o = sim.odometer();
            let needs_rate = o.lever_arm_b != Vector3::zeros()
                && (o.pulse_distance > 0.0 || sim.is_due(state.t));
            let omega_nb_b = if needs_rate {
                omega(state.t)
            } else {
                Vector3::zeros()
            };
            if let Some(r) = sim.measure(state, &omega_nb_b) {
                self.readings
                    .push([r.t, r.speed, r.true_speed, r.pulses as f64]);
            }
        }
    }

    /// The fixes so far as a dict of arrays: `t`, `t_valid` (n,); `llh` (n, 3) \[rad, rad,
    /// m\]; `v_n`, `sigma_position`, `sigma_velocity`, `position_error`, `velocity_error`
    /// (n, 3); `outlier` (n,) 1.0/0.0. `None` without a receiver.
    pub(crate) fn gnss_dict<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        if self.gnss.is_none() {
            return Ok(None);
        }
        let c = &self.fixes;
        let n = c.t.len();
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_slice(py, &c.t))?;
        d.set_item("t_valid", PyArray1::from_slice(py, &c.t_valid))?;
        for (key, data) in [
            ("llh", &c.llh),
            ("v_n", &c.v_n),
            ("sigma_position", &c.sigma_position),
            ("sigma_velocity", &c.sigma_velocity),
            ("position_error", &c.position_error),
            ("velocity_error", &c.velocity_error),
        ] {
            d.set_item(key, array2(py, n, 3, data.clone())?)?;
        }
        d.set_item("outlier", PyArray1::from_slice(py, &c.outlier))?;
        Ok(Some(d))
    }

    /// The odometer readings so far, `(n, 4)`: `t, speed, true_speed, pulses`. `None`
    /// without an odometer.
    pub(crate) fn odometer_rows(&self) -> Option<Vec<[f64; 4]>> {
        self.odometer.as_ref().map(|_| self.readings.clone())
    }
}

const GNSS_KEYS: [&str; 14] = [
    "rate_hz",
    "lever_arm",
    "sigma_horizontal",
    "sigma_vertical",
    "sigma_velocity",
    "markov_horizontal",
    "markov_vertical",
    "markov_time",
    "latency",
    "clock_offset",
    "outlier_probability",
    "outlier_size",
    "outages",
    "seed",
];

fn get_f64(d: &Bound<'_, PyDict>, key: &str, default: f64) -> PyResult<f64> {
    d.get_item(key)?.map_or(Ok(default), |v| v.extract())
}

/// A receiver from its dict (SI; `rate_hz` required, the rest zero or none by default;
/// `outages` a `START:LENGTH:EVERY` string).
pub(crate) fn gnss_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Gnss> {
    let py = d.py();
    unknown_keys(py, "gnss", d, &GNSS_KEYS)?;
    let seed: u64 = d.get_item("seed")?.map_or(Ok(0), |v| v.extract())?;
    let mut g = Gnss::white(get_f64(d, "rate_hz", f64::NAN)?, 0.0, 0.0, 0.0, seed);
    g.lever_arm_b = get_vec3(d, "lever_arm")?.unwrap_or_else(Vector3::zeros);
    g.sigma_horizontal = get_f64(d, "sigma_horizontal", 0.0)?;
    g.sigma_vertical = get_f64(d, "sigma_vertical", 0.0)?;
    g.sigma_velocity = get_f64(d, "sigma_velocity", 0.0)?;
    g.markov_horizontal = get_f64(d, "markov_horizontal", 0.0)?;
    g.markov_vertical = get_f64(d, "markov_vertical", 0.0)?;
    g.markov_time = get_f64(d, "markov_time", 0.0)?;
    g.latency = get_f64(d, "latency", 0.0)?;
    g.clock_offset = get_f64(d, "clock_offset", 0.0)?;
    g.outlier_probability = get_f64(d, "outlier_probability", 0.0)?;
    g.outlier_size = get_f64(d, "outlier_size", 0.0)?;
    if let Some(text) = d.get_item("outages")? {
        if !text.is_none() {
            let text: String = text.extract()?;
            g.outages = Some(text.parse::<Outages>().map_err(|e| to_py(py, &e))?);
        }
    }
    Ok(g)
}

const ODOMETER_KEYS: [&str; 6] = [
    "rate_hz",
    "lever_arm",
    "scale_factor",
    "noise",
    "pulse_distance",
    "seed",
];

/// An odometer from its dict (SI; `rate_hz` required, the rest zero by default).
fn odometer_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Odometer> {
    unknown_keys(d.py(), "odometer", d, &ODOMETER_KEYS)?;
    Ok(Odometer {
        rate_hz: get_f64(d, "rate_hz", f64::NAN)?,
        lever_arm_b: get_vec3(d, "lever_arm")?.unwrap_or_else(Vector3::zeros),
        scale_factor: get_f64(d, "scale_factor", 0.0)?,
        noise: get_f64(d, "noise", 0.0)?,
        pulse_distance: get_f64(d, "pulse_distance", 0.0)?,
        seed: d.get_item("seed")?.map_or(Ok(0), |v| v.extract())?,
    })
}

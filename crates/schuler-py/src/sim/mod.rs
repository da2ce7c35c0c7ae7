//! Bindings of `schuler::sim`: profile simulation in blocks (for progress bars), with an
//! optional sensor error model, and the grade presets.

use nalgebra::{Quaternion, Vector3};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use schuler::sim::from_truth::TruthFit;
use schuler::sim::sensors::ImuSimulator;
use schuler::sim::trajectory::{ImuGenerator, InitialState, Overlay, Segment, Trajectory};
use schuler::sim::{ExactSample, TruthState};

pub(crate) mod aiding;
mod model;

use aiding::{Aiding, EsgArgs};
pub(crate) use model::model_from_dict;
use model::{grade_model, grade_names};

use crate::convert::rows;
use crate::errors::to_py;

pub(crate) type Record = (String, Vec<(String, f64)>);

fn fields(record: &Record) -> Vec<(&str, f64)> {
    record.1.iter().map(|(k, v)| (k.as_str(), *v)).collect()
}

/// A profile being simulated: call `next_block` until it returns `None`.
#[pyclass(module = "schuler._core")]
pub struct ProfileSimulation {
    generator: ImuGenerator,
    sensors: Option<ImuSimulator>,
    aiding: Aiding,
    /// The trajectory again, for the body rates of GNSS fixes and odometer readings (only
    /// with either).
    trajectory: Option<Trajectory>,
    total: usize,
    done: usize,
}

pub(crate) fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

pub(crate) fn array2<'py>(
    py: Python<'py>,
    n: usize,
    k: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((n, k), data)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, a))
}

#[pymethods]
impl ProfileSimulation {
    /// Number of IMU samples the whole profile produces.
    #[getter]
    fn samples(&self) -> usize {
        self.total
    }

    /// Samples produced so far.
    #[getter]
    fn produced(&self) -> usize {
        self.done
    }

    /// Duration of the profile [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.generator.trajectory().duration()
    }

    /// Aiding readouts at t = 0: `(baro_h, a_x, a_y, a_z, b_x, b_y, b_z)` (NaN when absent).
    fn initial_aiding(&mut self) -> [f64; 7] {
        let s = self.generator.trajectory().initial_truth();
        let mut out = [f64::NAN; 7];
        if let Some(b) = self.aiding.baro.as_mut() {
            out[0] = b.measure(s.t, s.h);
        }
        if let Some(e) = self.aiding.esg.as_mut() {
            let (a, b) = e.readout(s.t, &s);
            out[1..4].copy_from_slice(&vec3(&a));
            out[4..7].copy_from_slice(&vec3(&b));
        }
        if let Some(trajectory) = self.trajectory.as_ref() {
            self.aiding.push_gnss_odometer(&s, trajectory);
        }
        out
    }

    /// The GNSS fixes made so far (at t = 0 too once `initial_aiding` ran) as a dict of
    /// arrays: `t` (the stamps), `t_valid` (n,); `llh` (n, 3) [rad, rad, m]; `v_n`,
    /// `sigma_position`, `sigma_velocity`, `position_error` (NED, m), `velocity_error` (n, 3);
    /// `outlier` (n,) 1.0/0.0. `None` without a receiver.
    fn gnss_fixes<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.aiding.gnss_dict(py)
    }

    /// The odometer readings so far, `(n, 4)`: `t, speed, true_speed, pulses`; `None`
    /// without an odometer.
    fn odometer_readings<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        match self.aiding.odometer_rows() {
            Some(rows) => {
                let n = rows.len();
                array2(py, n, 4, rows.concat()).map(Some)
            }
            None => Ok(None),
        }
    }

    /// The truth at t = 0: `(t, lat, lon, h, v_n, v_e, v_d, q0, q1, q2, q3)`.
    fn initial_truth(&self) -> [f64; 11] {
        let s = self.generator.trajectory().initial_truth();
        let q = s.q_nb;
        [
            s.t, s.lat, s.lon, s.h, s.v_n.x, s.v_n.y, s.v_n.z, q.w, q.i, q.j, q.k,
        ]
    }

    /// The next block of at most `n` samples as a dict of arrays, or `None` at the end.
    ///
    /// Keys: `t` (n,), `dtheta`, `dv`, `omega`, `f` (n, 3) exact; `llh` (n, 3) and `v_n`
    /// (n, 3), `q_nb` (n, 4) truth; with a sensor model also `t_tag` (n,), `dtheta_meas`,
    /// `dv_meas` (n, 3), `gyro_counts`, `accel_counts` (n, 3) (NaN when not quantised) and
    /// `kept` (n,) 1.0/0.0 (0 for a dropped sample).
    fn next_block<'py>(
        &mut self,
        py: Python<'py>,
        n: usize,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let n = n.max(1);
        let with_sensors = self.sensors.is_some();
        let mut b = Block::with_capacity(n, with_sensors);
        let generator = &mut self.generator;
        let sensors = &mut self.sensors;
        let aiding = &mut self.aiding;
        let trajectory = self.trajectory.as_ref();
        py.detach(|| {
            for (sample, state) in generator.by_ref().take(n) {
                b.push(&sample, &state, sensors.as_mut());
                b.push_aiding(&state, aiding);
                if let Some(trajectory) = trajectory {
                    aiding.push_gnss_odometer(&state, trajectory);
                }
            }
        });
        let count = b.t.len();
        if count == 0 {
            return Ok(None);
        }
        self.done += count;
        b.into_dict(py, count).map(Some)
    }
}

/// The columns of one block of samples.
/// Columns of simulated samples (also the test table's, [`crate::calibration`]).
#[derive(Default)]
pub(crate) struct Block {
    pub(crate) t: Vec<f64>,
    dtheta: Vec<f64>,
    dv: Vec<f64>,
    omega: Vec<f64>,
    f: Vec<f64>,
    llh: Vec<f64>,
    v_n: Vec<f64>,
    q_nb: Vec<f64>,
    t_tag: Vec<f64>,
    dtheta_meas: Vec<f64>,
    dv_meas: Vec<f64>,
    gyro_counts: Vec<f64>,
    accel_counts: Vec<f64>,
    kept: Vec<f64>,
    baro: Vec<f64>,
    esg: Vec<f64>,
}

impl Block {
    pub(crate) fn with_capacity(n: usize, with_sensors: bool) -> Self {
        let m = if with_sensors { n } else { 0 };
        Block {
            t: Vec::with_capacity(n),
            dtheta: Vec::with_capacity(3 * n),
            dv: Vec::with_capacity(3 * n),
            omega: Vec::with_capacity(3 * n),
            f: Vec::with_capacity(3 * n),
            llh: Vec::with_capacity(3 * n),
            v_n: Vec::with_capacity(3 * n),
            q_nb: Vec::with_capacity(4 * n),
            t_tag: Vec::with_capacity(m),
            dtheta_meas: Vec::with_capacity(3 * m),
            dv_meas: Vec::with_capacity(3 * m),
            gyro_counts: Vec::with_capacity(3 * m),
            accel_counts: Vec::with_capacity(3 * m),
            kept: Vec::with_capacity(m),
            baro: Vec::new(),
            esg: Vec::new(),
        }
    }

    fn push_aiding(&mut self, state: &TruthState, aiding: &mut Aiding) {
        if let Some(b) = aiding.baro.as_mut() {
            self.baro.push(b.measure(state.t, state.h));
        }
        if let Some(e) = aiding.esg.as_mut() {
            let (a, b) = e.readout(state.t, state);
            self.esg.extend_from_slice(&vec3(&a));
            self.esg.extend_from_slice(&vec3(&b));
        }
    }

    pub(crate) fn push(
        &mut self,
        sample: &ExactSample,
        state: &TruthState,
        sensors: Option<&mut ImuSimulator>,
    ) {
        self.t.push(sample.t);
        self.dtheta.extend_from_slice(&vec3(&sample.delta_theta_b));
        self.dv.extend_from_slice(&vec3(&sample.delta_v_b));
        self.omega.extend_from_slice(&vec3(&sample.omega_ib_b));
        self.f.extend_from_slice(&vec3(&sample.f_b));
        self.llh.extend_from_slice(&[state.lat, state.lon, state.h]);
        self.v_n.extend_from_slice(&vec3(&state.v_n));
        let q = state.q_nb;
        self.q_nb.extend_from_slice(&[q.w, q.i, q.j, q.k]);
        if let Some(sim) = sensors {
            let counts = |c: Option<[i64; 3]>| c.map_or([f64::NAN; 3], |c| c.map(|x| x as f64));
            match sim.apply(sample) {
                Some(m) => {
                    self.t_tag.push(m.t);
                    self.dtheta_meas.extend_from_slice(&vec3(&m.delta_theta_b));
                    self.dv_meas.extend_from_slice(&vec3(&m.delta_v_b));
                    self.gyro_counts.extend_from_slice(&counts(m.gyro_counts));
                    self.accel_counts.extend_from_slice(&counts(m.accel_counts));
                    self.kept.push(1.0);
                }
                None => {
                    self.t_tag.push(f64::NAN);
                    for v in [
                        &mut self.dtheta_meas,
                        &mut self.dv_meas,
                        &mut self.gyro_counts,
                        &mut self.accel_counts,
                    ] {
                        v.extend_from_slice(&[f64::NAN; 3]);
                    }
                    self.kept.push(0.0);
                }
            }
        }
    }

    pub(crate) fn into_dict(self, py: Python<'_>, n: usize) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_vec(py, self.t))?;
        d.set_item("dtheta", array2(py, n, 3, self.dtheta)?)?;
        d.set_item("dv", array2(py, n, 3, self.dv)?)?;
        d.set_item("omega", array2(py, n, 3, self.omega)?)?;
        d.set_item("f", array2(py, n, 3, self.f)?)?;
        d.set_item("llh", array2(py, n, 3, self.llh)?)?;
        d.set_item("v_n", array2(py, n, 3, self.v_n)?)?;
        d.set_item("q_nb", array2(py, n, 4, self.q_nb)?)?;
        if !self.kept.is_empty() {
            d.set_item("t_tag", PyArray1::from_vec(py, self.t_tag))?;
            d.set_item("dtheta_meas", array2(py, n, 3, self.dtheta_meas)?)?;
            d.set_item("dv_meas", array2(py, n, 3, self.dv_meas)?)?;
            d.set_item("gyro_counts", array2(py, n, 3, self.gyro_counts)?)?;
            d.set_item("accel_counts", array2(py, n, 3, self.accel_counts)?)?;
            d.set_item("kept", PyArray1::from_vec(py, self.kept))?;
        }
        if !self.baro.is_empty() {
            d.set_item("baro_h", PyArray1::from_vec(py, self.baro))?;
        }
        if !self.esg.is_empty() {
            d.set_item("esg", array2(py, n, 6, self.esg)?)?;
        }
        Ok(d)
    }
}

/// The trajectory of a profile: `initial` is `(lat, lon, h, v_n, v_e, v_d, heading, pitch,
/// roll)`, `segments` and `overlays` `(kind, [(field, value), ...])` (errors carry the index of
/// the segment or overlay).
pub(crate) fn trajectory_from_records(
    py: Python<'_>,
    initial: [f64; 9],
    segments: &[Record],
    overlays: &[Record],
) -> PyResult<Trajectory> {
    let [lat, lon, h, v_n, v_e, v_d, heading, pitch, roll] = initial;
    let initial = InitialState {
        lat,
        lon,
        h,
        v_n: Vector3::new(v_n, v_e, v_d),
        heading,
        pitch,
        roll,
    };
    let mut segs = Vec::with_capacity(segments.len());
    for (index, record) in segments.iter().enumerate() {
        segs.push(
            Segment::from_fields(&record.0, &fields(record))
                .map_err(|e| to_py(py, &e.at(index)))?,
        );
    }
    let mut overs = Vec::with_capacity(overlays.len());
    for (index, record) in overlays.iter().enumerate() {
        overs.push(
            Overlay::from_fields(&record.0, &fields(record))
                .map_err(|e| to_py(py, &e.at(index)))?,
        );
    }
    Trajectory::new(initial, &segs, &overs).map_err(|e| to_py(py, &e))
}

/// Build a profile simulation.
///
/// `initial` is `(lat, lon, h, v_n, v_e, v_d, heading, pitch, roll)` in SI and radians;
/// `segments` and `overlays` are `(kind, [(field, value), ...])` with the core's variant and
/// field names; `errors` is a sensor error model dict (see `grade_model`) or None for an ideal
/// IMU; `gnss` and `odometer` the dicts of a receiver and a wheel odometer (the core's field
/// names, SI, `lever_arm` for `lever_arm_b`, `outages` as `START:LENGTH:EVERY`).
#[pyfunction]
#[pyo3(signature = (initial, segments, overlays, rate_hz, errors=None, baro=None, esg=None, gnss=None, odometer=None))]
#[allow(clippy::too_many_arguments)]
pub fn profile_simulation(
    py: Python<'_>,
    initial: [f64; 9],
    segments: Vec<Record>,
    overlays: Vec<Record>,
    rate_hz: f64,
    errors: Option<&Bound<'_, PyDict>>,
    baro: Option<[f64; 4]>,
    esg: Option<EsgArgs>,
    gnss: Option<&Bound<'_, PyDict>>,
    odometer: Option<&Bound<'_, PyDict>>,
) -> PyResult<ProfileSimulation> {
    let trajectory = trajectory_from_records(py, initial, &segments, &overlays)?;
    let generator = trajectory.imu(rate_hz).map_err(|e| to_py(py, &e))?;
    let total = (trajectory.duration() * rate_hz * (1.0 + 1e-12)).floor() as usize;
    let sensors = match errors {
        Some(d) => Some(ImuSimulator::new(model_from_dict(d)?).map_err(|e| to_py(py, &e))?),
        None => None,
    };
    let aiding = Aiding::new(py, baro, esg)?.with_gnss_odometer(gnss, odometer)?;
    let trajectory = aiding.has_gnss_or_odometer().then(|| trajectory.clone());
    Ok(ProfileSimulation {
        generator,
        sensors,
        aiding,
        trajectory,
        total,
        done: 0,
    })
}

/// The smooth interpolant through a sampled truth: `t` (n, 1), `llh` (n, 3) \[rad, rad, m\],
/// `v_n` (n, 3), `q_nb` (n, 4); `through_positions` selects `TruthFit::new` (honours every
/// sampled position) over `TruthFit::from_velocities` (integrates the velocities).
pub(crate) fn truth_fit(
    py: Python<'_>,
    t: &PyReadonlyArray2<'_, f64>,
    llh: &PyReadonlyArray2<'_, f64>,
    v_n: &PyReadonlyArray2<'_, f64>,
    q_nb: &PyReadonlyArray2<'_, f64>,
    through_positions: bool,
) -> PyResult<TruthFit> {
    let t: Vec<f64> = rows::<1>(py, "t", t)?.iter().map(|r| r[0]).collect();
    let llh = rows::<3>(py, "llh", llh)?;
    let lat: Vec<f64> = llh.iter().map(|r| r[0]).collect();
    let lon: Vec<f64> = llh.iter().map(|r| r[1]).collect();
    let h: Vec<f64> = llh.iter().map(|r| r[2]).collect();
    let v: Vec<Vector3<f64>> = rows::<3>(py, "v_n", v_n)?
        .iter()
        .map(|r| Vector3::from(*r))
        .collect();
    let q: Vec<Quaternion<f64>> = rows::<4>(py, "q_nb", q_nb)?
        .iter()
        .map(|r| Quaternion::new(r[0], r[1], r[2], r[3]))
        .collect();
    if through_positions {
        TruthFit::new(&t, &lat, &lon, &h, &v, &q)
    } else {
        TruthFit::from_velocities(&t, &lat, &lon, &h, &v, &q)
    }
    .map_err(|e| to_py(py, &e))
}

/// Increments of a smooth interpolant through a sampled trajectory (`--from-truth`).
///
/// `t`, `llh` `(n, 3)` [rad, rad, m], `v_n` `(n, 3)`, `q_nb` `(n, 4)`; `through_positions`
/// selects `TruthFit::new` (honours every sampled position) over `TruthFit::from_velocities`
/// (integrates the velocities from the first position). Returns
/// `(initial_truth, initial_aiding, block dict)`.
#[pyfunction]
#[pyo3(signature = (t, llh, v_n, q_nb, rate_hz, through_positions=true, errors=None, baro=None, esg=None))]
#[allow(clippy::too_many_arguments)]
pub fn from_truth_simulation<'py>(
    py: Python<'py>,
    t: PyReadonlyArray2<'_, f64>,
    llh: PyReadonlyArray2<'_, f64>,
    v_n: PyReadonlyArray2<'_, f64>,
    q_nb: PyReadonlyArray2<'_, f64>,
    rate_hz: f64,
    through_positions: bool,
    errors: Option<&Bound<'_, PyDict>>,
    baro: Option<[f64; 4]>,
    esg: Option<EsgArgs>,
) -> PyResult<([f64; 11], [f64; 7], Bound<'py, PyDict>)> {
    let fit = truth_fit(py, &t, &llh, &v_n, &q_nb, through_positions)?;
    let s0 = fit.state(fit.start()).map_err(|e| to_py(py, &e))?;
    let initial = [
        s0.t, s0.lat, s0.lon, s0.h, s0.v_n.x, s0.v_n.y, s0.v_n.z, s0.q_nb.w, s0.q_nb.i, s0.q_nb.j,
        s0.q_nb.k,
    ];
    let mut sensors = match errors {
        Some(d) => Some(ImuSimulator::new(model_from_dict(d)?).map_err(|e| to_py(py, &e))?),
        None => None,
    };
    let mut aiding = Aiding::new(py, baro, esg)?;
    let mut initial_aiding = [f64::NAN; 7];
    if let Some(b) = aiding.baro.as_mut() {
        initial_aiding[0] = b.measure(s0.t, s0.h);
    }
    if let Some(e) = aiding.esg.as_mut() {
        let (a, b) = e.readout(s0.t, &s0);
        initial_aiding[1..4].copy_from_slice(&vec3(&a));
        initial_aiding[4..7].copy_from_slice(&vec3(&b));
    }
    let generator = fit.increments(rate_hz).map_err(|e| to_py(py, &e))?;
    let n = generator.len();
    let mut b = Block::with_capacity(n, sensors.is_some());
    py.detach(|| {
        for (sample, state) in generator {
            b.push(&sample, &state, sensors.as_mut());
            b.push_aiding(&state, &mut aiding);
        }
    });
    let count = b.t.len();
    Ok((initial, initial_aiding, b.into_dict(py, count)?))
}

/// Register the functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ProfileSimulation>()?;
    m.add_function(wrap_pyfunction!(profile_simulation, m)?)?;
    m.add_function(wrap_pyfunction!(from_truth_simulation, m)?)?;
    m.add_function(wrap_pyfunction!(grade_model, m)?)?;
    m.add_function(wrap_pyfunction!(grade_names, m)?)?;
    Ok(())
}

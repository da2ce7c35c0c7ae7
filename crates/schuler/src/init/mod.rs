//! Start-up and initialization (seed: 捷联式惯导的基本算法 — start-up and self-test, initial
//! alignment, instrument calibration).
//!
//! * [`calibration`]: instrument calibration on a test table by least squares (biases, scale
//!   factors, misalignments, g-sensitivity) with the one-sigmas of the estimate.
//! * [`coarse`]: analytic coarse alignment of a static vehicle (levelling and gyrocompassing by
//!   the double-vector solution) and the theoretical limits constant sensor errors set on it.
//!
//! Fine alignment, inertial-frame alignment on a moving base, the self-test of the data stream
//! and instrument calibration are to come (issue 7).

pub mod calibration;
pub mod coarse;

pub use calibration::{
    calibrate, calibration_of_model, CalibrationEstimate, CalibrationOptions, CalibrationSigma,
    NoiseModel, SegmentFit, TriadFit,
};
pub use coarse::{
    coarse_alignment, coarse_alignment_limits, CoarseAlignment, MIN_HORIZONTAL_EARTH_RATE,
    STATIC_SPECIFIC_FORCE_TOLERANCE,
};

//! Start-up and initialization (seed: 捷联式惯导的基本算法 — start-up and self-test, initial
//! alignment, instrument calibration).
//!
//! * [`coarse`]: analytic coarse alignment of a static vehicle (levelling and gyrocompassing by
//!   the double-vector solution) and the theoretical limits constant sensor errors set on it.
//! * [`selftest`]: the start-up self-test: a known-answer test of the software and the checks
//!   of the inertial data stream (per sample, for the navigators, and over a whole record).
//!
//! Fine alignment, inertial-frame alignment on a moving base, the self-test of the data stream
//! and instrument calibration are to come (issue 7).

pub mod coarse;
pub mod selftest;

pub use coarse::{
    coarse_alignment, coarse_alignment_limits, CoarseAlignment, MIN_HORIZONTAL_EARTH_RATE,
    STATIC_SPECIFIC_FORCE_TOLERANCE,
};

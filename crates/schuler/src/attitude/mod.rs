//! Attitude computation (seed: 姿态矩阵的计算 and its execution algorithms).
//!
//! Attitude here is that of the body b relative to an inertial reference frame i, with no Earth
//! terms; the navigators reuse these pieces.
//!
//! * [`kinematics`]: the kinematic equations of the four representations — Euler-angle rates,
//!   the direction-cosine equation `C' = C [omega x]`, the quaternion equation (seed eq 11) and
//!   the rotation-vector (Bortz) equation;
//! * [`ode`]: their integration from angular rate by RK1, RK2 and RK4;
//! * [`rate_extraction`]: angular rate from angle increments, first and second order;
//! * [`coning`]: coning-compensation coefficients (optimal and polynomial N-sample sets,
//!   derived in code) and their residual drift;
//! * [`increments`]: the incremental algorithms — closed-form and Picard/Taylor quaternion and
//!   DCM updates, rotation-vector algorithms, the two-speed structure;
//! * [`pulses`]: the fixed-increment (pulse-event) algorithm;
//! * [`vectors`]: attitude from two vector observations (Wahba's problem; the double-vector
//!   solution of the electrostatic-gyro navigator) and its covariance.
//!
//! Derivations and measured accuracy: `docs/derivations/attitude.md`.

pub mod coning;
pub mod increments;
pub mod kinematics;
pub mod ode;
pub mod pulses;
pub mod rate_extraction;
pub mod vectors;

pub use coning::*;
pub use increments::*;
pub use kinematics::*;
pub use ode::*;
pub use pulses::*;
pub use rate_extraction::*;
pub use vectors::*;

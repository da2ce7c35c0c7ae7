//! The roll, pitch and heading one-sigmas of the filter's rows (`session::euler_sigma`):
//! the Jacobian with respect to the attitude error `φ` against central differences of the
//! exact map `φ -> euler(exp(-[φ×]) C_b^n)`, and the sigma against the Jacobian's
//! transform of a covariance.

use nalgebra::{Matrix3, SMatrix, Vector3};
use schuler::integration::session::{euler_jacobian, euler_sigma};
use schuler::integration::states::ATTITUDE;
use schuler::navigation::NavState;
use schuler::rotation::{attitude_matrix, dcm_from_rotvec, euler_angles, quat_from_dcm};

/// Roll, pitch, heading of `c_nb` (`C_b^n`), the heading unwrapped near `reference`.
fn euler(c_nb: &Matrix3<f64>, reference: f64) -> Vector3<f64> {
    let (heading, pitch, roll) = euler_angles(&c_nb.transpose());
    let turn = std::f64::consts::TAU;
    let heading = heading - turn * ((heading - reference) / turn).round();
    Vector3::new(roll, pitch, heading)
}

#[test]
fn jacobian_matches_central_differences() {
    let attitudes = [
        (0.3, 0.2, -0.1),
        (2.5, -0.6, 0.9),
        (-1.9, 1.2, 2.8),
        (4.0, 0.0, 0.0),
    ];
    let h = 1e-6;
    for (heading, pitch, roll) in attitudes {
        let c_nb = attitude_matrix(heading, pitch, roll).transpose();
        let j = euler_jacobian(heading, pitch);
        for k in 0..3 {
            let mut phi = Vector3::zeros();
            phi[k] = h;
            // C(computed) = (I - [φ×]) C(true): the exact rotation by -φ.
            let plus = euler(&(dcm_from_rotvec(&(-phi)) * c_nb), heading);
            let minus = euler(&(dcm_from_rotvec(&phi) * c_nb), heading);
            let column = (plus - minus) / (2.0 * h);
            for i in 0..3 {
                let err = (column[i] - j[(i, k)]).abs();
                assert!(
                    err < 1e-6 * (1.0 + j[(i, k)].abs()),
                    "attitude ({heading}, {pitch}, {roll}): d euler {i} / d phi {k}: \
                     differences {} vs Jacobian {}",
                    column[i],
                    j[(i, k)]
                );
            }
        }
    }
}

#[test]
fn sigma_is_the_jacobians_transform_of_the_attitude_covariance() {
    let (heading, pitch, roll) = (1.1, 0.4, -0.3);
    let state = NavState {
        t: 0.0,
        lat: 0.7,
        lon: 0.1,
        h: 10.0,
        v_n: Vector3::zeros(),
        q_nb: quat_from_dcm(&attitude_matrix(heading, pitch, roll).transpose()),
    };
    let mut p = SMatrix::<f64, 15, 15>::identity();
    let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 9.0) * 1e-6;
    p.fixed_view_mut::<3, 3>(ATTITUDE, ATTITUDE).copy_from(&a);
    let sigma = euler_sigma(&p, &state);
    // A single error about down moves the heading only: sigma heading = sigma φ_D there.
    let mut down = SMatrix::<f64, 15, 15>::zeros();
    down[(ATTITUDE + 2, ATTITUDE + 2)] = 4e-6;
    let only_down = euler_sigma(&down, &state);
    assert_eq!(only_down[0], 0.0);
    assert_eq!(only_down[1], 0.0);
    assert!((only_down[2] - 2e-3).abs() < 1e-15);
    // The full one against an independent sum over the entries.
    let j = euler_jacobian(heading, pitch);
    for i in 0..3 {
        let mut var = 0.0;
        for k in 0..3 {
            for l in 0..3 {
                var += j[(i, k)] * a[(k, l)] * j[(i, l)];
            }
        }
        assert!((sigma[i] - var.sqrt()).abs() < 1e-12 * var.sqrt());
    }
}

//! `Validation::Lenient`: the samples a strict read refuses (NaN, infinity, time that goes
//! backwards or repeats) are returned as read, so that the self-test can report them all.

mod common;

use schuler_io::{read_imu_with, Error, MagnitudeCheck, ReadOptions, Validation};

#[test]
fn lenient_reads_return_every_bad_sample_strict_reads_refuse_the_first() {
    let dir = common::scratch("lenient");
    let mut text = String::from("t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
    for k in 1..=50 {
        let t = match k {
            20 => 0.185, // backwards (after 0.19)
            30 => 0.29,  // repeats 0.29
            _ => k as f64 * 0.01,
        };
        let dv_z = match k {
            10 => "nan".to_string(),
            40 => "-inf".to_string(),
            _ => "-0.098".to_string(),
        };
        text += &format!("{t},0,0,0,0,0,{dv_z}\n");
    }
    let path = common::write(&dir, "bad.csv", &text);
    let strict = ReadOptions {
        magnitude_check: MagnitudeCheck::Off,
        ..ReadOptions::default()
    };
    match read_imu_with(&path, &strict) {
        Err(Error::NonFinite { row, .. }) => assert_eq!(row, 11), // header is line 1
        other => panic!("expected the NaN on line 11, got {other:?}"),
    }
    let lenient = ReadOptions {
        validation: Validation::Lenient,
        ..strict
    };
    let imu = read_imu_with(&path, &lenient).unwrap();
    assert_eq!(imu.len(), 50);
    assert!(imu.accel[9][2].is_nan());
    assert_eq!(imu.accel[39][2], f64::NEG_INFINITY);
    assert_eq!(imu.t[19], 0.185);
    assert_eq!(imu.t[29], imu.t[28]);
    // A counts CSV passes NaN counts through the whole-number check.
    let counts = "# gyro_quantum_rad = 1e-6\n# accel_quantum_mps = 1e-4\n\
                  t,gyro_count_x,gyro_count_y,gyro_count_z,accel_count_x,accel_count_y,accel_count_z\n\
                  0.01,1,0,0,0,0,-980\n0.02,nan,0,0,0,0,-980\n0.03,2,0,0,0,0,-980\n";
    let path = common::write(&dir, "counts.csv", counts);
    let imu = read_imu_with(&path, &lenient).unwrap();
    assert!(imu.gyro[1][0].is_nan());
    assert!(read_imu_with(&path, &strict).is_err());
}

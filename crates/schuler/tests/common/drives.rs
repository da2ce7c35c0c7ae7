//! The simulated drives of the integration tests: a land drive with stops and turns and a
//! short flight with turns and a climb (`sim::trajectory`).

use nalgebra::Vector3;
use schuler::sim::trajectory::{InitialState, Segment, Trajectory};

/// A land drive of 330 s: three stops, four turns, speeds up to 16 m/s.
pub fn land_drive() -> Trajectory {
    let initial = InitialState {
        lat: 0.9,
        lon: 0.1,
        h: 50.0,
        v_n: Vector3::zeros(),
        heading: 0.5,
        pitch: 0.0,
        roll: 0.0,
    };
    let accelerate = |duration, acceleration| Segment::Accelerate {
        duration,
        acceleration,
    };
    let turn = |duration, rate| Segment::Turn { duration, rate };
    let hold = |duration| Segment::Hold { duration };
    let segments = [
        hold(20.0),
        accelerate(8.0, 1.5),
        hold(40.0),
        turn(20.0, 0.1),
        hold(30.0),
        accelerate(8.0, -1.5),
        hold(20.0),
        accelerate(8.0, 2.0),
        turn(15.0, -0.15),
        hold(60.0),
        turn(12.0, 0.2),
        hold(50.0),
        accelerate(8.0, -2.0),
        hold(20.0),
    ];
    Trajectory::new(initial, &segments, &[]).unwrap()
}

/// A flight of 230 s at 100 m/s: two turns and a climb.
pub fn flight() -> Trajectory {
    let initial = InitialState {
        lat: 0.6,
        lon: -1.0,
        h: 1000.0,
        v_n: Vector3::new(100.0, 0.0, 0.0),
        heading: 0.0,
        pitch: 0.03,
        roll: 0.0,
    };
    let segments = [
        Segment::Hold { duration: 30.0 },
        Segment::Turn {
            duration: 30.0,
            rate: 0.05,
        },
        Segment::Climb {
            duration: 20.0,
            flight_path_angle: 0.05,
        },
        Segment::Hold { duration: 30.0 },
        Segment::Straight { duration: 20.0 },
        Segment::Turn {
            duration: 40.0,
            rate: -0.05,
        },
        Segment::Hold { duration: 60.0 },
    ];
    Trajectory::new(initial, &segments, &[]).unwrap()
}

//! The clocks and the lever arm on the real recordings (`common/real.rs`, and the recordings'
//! `SOURCE.md`): the GNSS-to-IMU time offset estimated by the filter's state on Katwijk (the
//! RTK fixes lag the IMU by about 2.7 s) and eNAV run 3 (the GPS by a few tenths of a
//! second), and eNAV's GNSS lever arm (NaveGo's value mapped to FRD or its mirror). Run:
//! `cargo test -p schuler --release --test integration_real_clock -- --nocapture`; the figures
//! are in `docs/derivations/integration.md`, "Real recordings".

mod common;
#[path = "common/real.rs"]
mod real;

use nalgebra::Vector3;
use schuler::integration::states::Block;

use real::*;

/// The offset \[s\] by which the gyro's heading best follows the RTK track's course, over
/// `0..=5 s` in steps of 0.05 s, with the RMS residual \[rad\] there and at offset 0: each
/// course of `rtk_courses` (fixes on their own clock) against the yaw the gyro (minus
/// `gyro_bias_z`) has turned from the start to the course's time moved by the offset, less
/// their circular mean. Independent of the filter: `SOURCE.md`'s own alignment.
fn heading_lag(imu: &Imu, fixes: &[Fix], gyro_bias_z: f64) -> (f64, f64, f64) {
    let courses = rtk_courses(fixes);
    let residual = |lag: f64| {
        let d: Vec<f64> = courses
            .iter()
            .map(|c| {
                let turned = -carried_back(imu, 0.0, c.0 - lag, imu.t[0], gyro_bias_z);
                common::angle_diff(c.1, turned)
            })
            .collect();
        let (sin, cos) = d
            .iter()
            .fold((0.0, 0.0), |(s, c), x| (s + x.sin(), c + x.cos()));
        let mean = sin.atan2(cos);
        rms(d.iter().map(|x| common::angle_diff(*x, mean)))
    };
    let (best, at_best) = (0..=100)
        .map(|k| 0.05 * k as f64)
        .map(|lag| (lag, residual(lag)))
        .fold((0.0, f64::INFINITY), |b, x| if x.1 < b.1 { x } else { b });
    (best, at_best, residual(0.0))
}

#[test]
fn katwijk_time_offset_estimated_by_the_filter() {
    if katwijk_start(0.0).is_none() {
        return;
    }
    let base = Aids {
        rest_until: 19.0,
        blocks: &[Block::TimeOffset],
        sigma_time_offset: 3.0,
        ..fixes_only()
    };
    let started = std::time::Instant::now();
    let report = |name: &str, prior: f64, run: &Run| {
        let last = run.time_offset.last().unwrap();
        let at = |t: f64| {
            let k = run.time_offset.partition_point(|x| x.0 < t);
            let (_, tau, s) = run.time_offset[k.min(run.time_offset.len() - 1)];
            format!("{:.2} ± {:.2}", prior + tau, s)
        };
        println!(
            "  {name:<32} τ at 40 s {}, 100 s {}, 200 s {}, end {:.3} ± {:.3} s; rejected {}, \
             mean NIS after 30 s {:.2}",
            at(40.0),
            at(100.0),
            at(200.0),
            prior + last.1,
            last.2,
            run.rejected.len(),
            mean_nis(run, 30.0)
        );
    };
    println!("Katwijk GNSS-to-IMU time offset (SOURCE.md: 2.7 ± 0.3 s):");
    let (source, source_sigma) = (KATWIJK_CLOCK_OFFSET, 0.3);
    // The filter-independent pre-estimate: the gyro's heading against the track's course.
    let (imu, fixes) = katwijk(0.0).unwrap();
    let (w_rest, _, _) = imu.means(0.0, 19.0);
    let (aligned, aligned_rms, at_zero) = heading_lag(&imu, &fixes, w_rest.z);
    println!(
        "  the gyro's heading against the course: best at {aligned:.2} s (residual {:.2} deg; \
         {:.2} deg unshifted)",
        aligned_rms.to_degrees(),
        at_zero.to_degrees()
    );
    // Our code reproduces SOURCE.md's alignment within a grid step (its thirds: 2.4-3.05 s),
    // and its residual: 2.2 deg against 5.0 unshifted.
    assert!((aligned - source).abs() <= 0.05 + 1e-9, "{aligned}");
    assert!(aligned_rms < 0.6 * at_zero, "{aligned_rms} vs {at_zero}");
    let mut spread = Vec::new();
    for nhc in [None, Some(0.1), Some(0.02)] {
        println!(" NHC {nhc:?}");
        let base = Aids { nhc, ..base };
        let estimate = |prior: f64, sigma: f64| {
            let (imu, fixes, initial, spec) = katwijk_start(prior).unwrap();
            let aids = Aids {
                sigma_time_offset: sigma,
                ..base
            };
            let run = drive(&imu, &fixes, initial, spec, aids, &[]);
            report(
                &format!("the state from {prior:.1} (σ {sigma:.1} s)"),
                prior,
                &run,
            );
            let last = run.time_offset.last().unwrap();
            (prior + last.1, last.2)
        };
        // From the files' own clocks (offset 0) the state does not find the offset: the
        // rover stands for the first 20 s, and where it sets off the fixes and the IMU
        // disagree by 0.5 m, which the filter explains with its velocity as much as with τ.
        let (zero, zero_sigma) = estimate(0.0, 3.0);
        assert!(
            (zero - source).abs() > 3.0 * zero_sigma + source_sigma,
            "{zero} ± {zero_sigma}"
        );
        // The pre-estimate: the 15-state filter with the fixes moved by each offset of a
        // grid, scored by the mean NIS of the moving fixes.
        let step = 0.2;
        let grid: Vec<(f64, f64)> = (0..=25)
            .map(|k| {
                let prior = step * k as f64;
                let (imu, fixes, initial, spec) = katwijk_start(prior).unwrap();
                let aids = Aids {
                    blocks: &[],
                    ..base
                };
                let run = drive(&imu, &fixes, initial, spec, aids, &[]);
                (prior, mean_nis(&run, 30.0))
            })
            .collect();
        let line: Vec<String> = grid
            .iter()
            .map(|g| format!("{:.1}:{:.2}", g.0, g.1))
            .collect();
        println!("  grid of offsets: mean NIS {}", line.join(" "));
        let best = grid
            .iter()
            .fold(grid[0], |b, g| if g.1 < b.1 { *g } else { b });
        println!("  grid minimum {:.1} s (mean NIS {:.2})", best.0, best.1);
        // Refined by the state from the grid's minimum (σ: a grid step and a half).
        let (refined, sigma) = estimate(best.0, 1.5 * step);
        assert!(
            (refined - source).abs() < 3.0 * sigma + source_sigma,
            "{refined} ± {sigma}"
        );
        // Refined by the state from the heading alignment (σ 0.3 s, SOURCE.md's).
        let (from_aligned, aligned_sigma) = estimate(aligned, source_sigma);
        assert!(
            (from_aligned - source).abs() < 3.0 * aligned_sigma + source_sigma,
            "{from_aligned} ± {aligned_sigma}"
        );
        // The spread of the state's result over its starts: the uncertainty that its own σ
        // leaves out.
        let others = [from_aligned, estimate(4.0, 1.0).0];
        println!(
            "  refined {refined:.2} ± {sigma:.2} s from the grid, {from_aligned:.2} ± \
             {aligned_sigma:.2} s from the alignment, {:.2} s from 4.0",
            others[1]
        );
        // The grid's minimum is broad (the mean NIS within 5 % of it from 1.8 to 2.4 s without
        // the constraint or at 0.1 m/s; at 0.02 m/s, whose heading is overconfident, sharp at
        // 2.8 s): it lies within 0.8 s of SOURCE.md's value (measured 2.0, 2.0 and 2.8 s).
        assert!((best.0 - source).abs() <= 0.8, "{best:?}");
        // The end values from the three starts differ by up to 0.34 to 0.53 s, five to ten
        // times the state's σ: the state is still moving at 300 s, its σ is overconfident.
        spread.push(
            others
                .iter()
                .chain([&refined])
                .fold(0.0f64, |m, x| m.max((x - refined).abs())),
        );
    }
    println!("spread of the state's end value over its starts: {spread:.2?} s");
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn enav_time_offset_and_lever_arm() {
    let Some(start) = enav_start() else {
        return;
    };
    let started = std::time::Instant::now();
    let base = Aids {
        blocks: &[Block::TimeOffset],
        sigma_time_offset: 1.0,
        ..fixes_only()
    };
    let shifted = |prior: f64| -> Vec<Fix> {
        start
            .fixes
            .iter()
            .map(|f| Fix {
                t: f.t - prior,
                ..*f
            })
            .filter(|f| f.t > start.imu.t[0])
            .collect()
    };
    println!("eNAV GPS-to-IMU time offset (SOURCE.md: the GPS lags by 0.3-0.6 s):");
    let mut taus = Vec::new();
    for nhc in [None, Some(0.2)] {
        let base = Aids { nhc, ..base };
        let grid: Vec<(f64, f64, f64)> = (0..=12)
            .map(|k| {
                let prior = 0.1 * k as f64;
                let aids = Aids {
                    blocks: &[],
                    ..base
                };
                let run = start.run(&shifted(prior), aids);
                (
                    prior,
                    mean_nis(&run, 10.0),
                    enav_errors(&run, &start.reference).0,
                )
            })
            .collect();
        let line: Vec<String> = grid
            .iter()
            .map(|g| format!("{:.1}:{:.3}/{:.2}", g.0, g.1, g.2))
            .collect();
        println!("  NHC {nhc:?}, grid: mean NIS/RMS m {}", line.join(" "));
        let run = start.run(&start.fixes, base);
        let (_, tau, sigma) = *run.time_offset.last().unwrap();
        let e = enav_errors(&run, &start.reference);
        println!(
            "  NHC {nhc:?}, the state from 0 (σ 1 s): τ {tau:.3} ± {sigma:.3} s; RMS {:.2} m, \
             heading RMS {:.1} deg",
            e.0,
            e.1.to_degrees()
        );
        // SOURCE.md's lag, 0.45 ± 0.15 s, within 3 σ of the state's estimate. Without the
        // constraint the state barely learns (σ 0.55 s from 1 s: metre fixes at 0.4 m/s);
        // with it, the heading ties the gyro's turns to the course of the fixes (σ 0.32 s).
        assert!((tau - 0.45).abs() < 3.0 * sigma + 0.15, "{tau} ± {sigma}");
        taus.push(sigma);
        // From other priors (the fixes moved by them): how far the end value depends on the
        // start, against the state's σ.
        let ends: Vec<String> = [0.45, 1.0]
            .iter()
            .map(|&prior| {
                let run = start.run(&shifted(prior), base);
                let (_, tau, sigma) = *run.time_offset.last().unwrap();
                format!("from {prior}: {:.3} ± {sigma:.3} s", prior + tau)
            })
            .collect();
        println!("  NHC {nhc:?}, the state {}", ends.join(", "));
    }
    assert!(taus[1] < 0.7 * taus[0], "{taus:?}");
    // NaveGo's lever arm (-0.156, 0.511, 0.004) m is given on the stored axes (which it takes
    // for FRD): on FRD = (-y, x, z) it is (-0.511, -0.156, 0.004).
    let navego = Vector3::new(-0.156, 0.511, 0.004);
    let mapped = Vector3::new(-navego.y, navego.x, navego.z);
    println!("eNAV GNSS lever arm (NHC 0.2 m/s, no time offset):");
    let mut nis = Vec::new();
    let nhc = Aids {
        nhc: Some(0.2),
        blocks: &[],
        ..base
    };
    for (name, arm) in [
        ("zero", Vector3::zeros()),
        ("NaveGo's, mapped to FRD", mapped),
        ("its mirror", -mapped),
        ("NaveGo's, as if FRD", navego),
    ] {
        let aids = Aids {
            lever_arm: arm,
            ..nhc
        };
        let run = start.run(&start.fixes, aids);
        let e = enav_errors(&run, &start.reference);
        println!(
            "  {name:<24} {:.3?}: mean NIS {:.4}, RMS {:.3} m, heading RMS {:.2} deg",
            arm.as_slice(),
            mean_nis(&run, 10.0),
            e.0,
            e.1.to_degrees()
        );
        nis.push(mean_nis(&run, 10.0));
    }
    // The fixes fit worse with the mirror than with NaveGo's mapped arm or none (measured:
    // mean NIS 0.183 against 0.131 and 0.127; the margin is a fifth).
    assert!(nis[2] > 1.2 * nis[1].max(nis[0]), "{nis:?}");
    for (name, aids) in [("GPS", Aids { nhc: None, ..nhc }), ("GPS + NHC", nhc)] {
        let aids = Aids {
            blocks: &[Block::GnssLeverArm],
            sigma_lever_arm: 1.0,
            ..aids
        };
        let run = start.run(&start.fixes, aids);
        let e = enav_errors(&run, &start.reference);
        println!(
            "  the state from zero (σ 1 m), {name}: {:.3?} ± {:.3?} m; RMS {:.2} m, heading RMS \
             {:.1} deg",
            run.sensors.gnss_lever_arm.as_slice(),
            run.installation_sigma,
            e.0,
            e.1.to_degrees()
        );
        if name == "GPS + NHC" {
            // The forward component: the mirror's +0.511 m lies beyond 3 σ of the estimate,
            // NaveGo's mapped -0.511 m within it.
            let (x, sigma) = (run.sensors.gnss_lever_arm.x, run.installation_sigma[0]);
            assert!((x - mapped.x).abs() < 3.0 * sigma, "{x} ± {sigma}");
            assert!((x + mapped.x).abs() > 3.0 * sigma, "{x} ± {sigma}");
        }
    }
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

//! The integration filter on the real recordings of `../shared/data` (read their `SOURCE.md`):
//! the Katwijk beach rover (MEMS IMU at 125 Hz, RTK fixes every 3 s) and eNAV Canada run 3
//! (MEMS IMU at 200 Hz, raw GPS at 20 Hz, a reference pose at 2.2 Hz): the track and the
//! heading against the references with and without forced outages, the drift per outage,
//! the non-holonomic constraint and the scale factors. The clocks and the lever arm are in
//! `integration_real_clock.rs`, the shared machinery in `common/real.rs`. The tests skip with a
//! message when the data is absent. Run (every figure is printed; the measured values and what
//! is asserted are in `docs/derivations/integration.md`, "Real recordings"):
//! `cargo test -p schuler --release --test integration_real -- --nocapture`.
//!
//! The filter: the 15 core states (18 and 21 with the scale factors), consumer-grade errors
//! (`grade("consumer")`) with the white noise densities raised to what the IMU shows at rest
//! (std × √dt: the rover's vibration), propagation every 0.1 s, the default gate (χ² at
//! 0.9999). Katwijk: axes FRD = (−x, y, −z), the fixes moved to IMU time `t − 2.7 s` with
//! their sigmas widened by 0.3 s times the speed, level at rest, heading from the RTK course.
//! eNAV: FRD = (−y, x, z) of the stored axes, one GPS fix a second with 1.7 m per axis, level
//! over 0-2 s, heading from the reference's first pose.

mod common;
#[path = "common/real.rs"]
mod real;

use nalgebra::Vector3;
use schuler::analysis::outages::{outage_drift, outage_drift_predicted, Outages};
use schuler::integration::chi_square_quantile;
use schuler::integration::rest::RestConfig;

use real::*;

#[test]
fn katwijk_rtk_outages_drift_less_than_a_free_mems_navigator() {
    let Some((imu, fixes)) = katwijk(KATWIJK_CLOCK_OFFSET) else {
        return;
    };
    let rest = (0.0, 19.0);
    let (w_rest, f_rest, _) = imu.means(rest.0, rest.1);
    let (sw, sf) = imu.stds(rest.0, rest.1);
    println!(
        "Katwijk at rest (0-19 s, FRD): gyro mean {:.5?} std {:.5?} rad/s, accel mean {:.3?} \
         std {:.3?} m/s^2",
        w_rest.as_slice(),
        sw.as_slice(),
        f_rest.as_slice(),
        sf.as_slice()
    );
    let t0 = imu.t[0];
    let heading = heading_from_track(&imu, &fixes, t0, w_rest.z);
    let initial = levelled(t0, &fixes[0].position, &f_rest, heading);
    println!(
        "initial heading from the track {:.1} deg",
        heading.to_degrees()
    );
    let spec = mems_spec(&imu, rest, Vector3::new(0.02, 0.02, 10f64.to_radians()));
    let outages = Outages::new(60.0, 30.0, 90.0).unwrap();
    let base = Aids {
        rest_until: rest.1,
        nhc: None,
        outages: None,
        clock_sigma: 0.3,
        detector: None,
        lever_arm: Vector3::zeros(),
        blocks: &[],
        sigma_time_offset: 0.0,
        sigma_lever_arm: 0.0,
    };
    let started = std::time::Instant::now();
    // The course of the RTK track between consecutive fixes 0.3 m or more apart (a rover
    // does not slip) at their mid-time, for the heading.
    let courses: Vec<(f64, f64)> = rtk_courses(&fixes);
    let times: Vec<f64> = courses.iter().map(|c| c.0).collect();
    let all = drive(&imu, &fixes, initial, spec, base, &times);
    let heading_error = heading_errors(&all, courses.iter().map(|c| c.1));
    let heading_rms = rms(heading_error.iter().copied());
    let sigma_psi = rms(all.heading.iter().map(|h| h.2));
    println!(
        "heading against the RTK course ({} intervals): RMS {:.1} deg, max {:.1}, filter sigma \
         RMS {:.1} deg",
        courses.len(),
        heading_rms.to_degrees(),
        heading_error
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .to_degrees(),
        sigma_psi.to_degrees()
    );
    let moving: Vec<f64> = all.nis.iter().filter(|n| n.0 > 30.0).map(|n| n.1).collect();
    let mean_nis = moving.iter().sum::<f64>() / moving.len() as f64;
    println!(
        "all fixes: {} applied, {} rejected {:?}; mean NIS after 30 s {mean_nis:.2} (3 expected)",
        all.nis.len(),
        all.rejected.len(),
        all.rejected
    );
    // The heading follows the course within its sigma and within twice the 2.2 deg by which
    // the integrated gyro heading follows it (SOURCE.md, course noise and crab included).
    assert!(
        heading_rms < sigma_psi,
        "{heading_rms} vs sigma {sigma_psi}"
    );
    assert!(heading_rms < 4.4f64.to_radians(), "{heading_rms}");
    // The gate passes every fix, and the filter is not overconfident: the mean NIS of the
    // moving fixes is below the 97.5 % quantile of the mean of as many chi-squares of 3 dof.
    assert!(all.rejected.is_empty(), "{:?}", all.rejected);
    let n = moving.len() as f64;
    let upper = chi_square_quantile(0.975, 3 * moving.len() as u32).unwrap() / n;
    assert!(mean_nis < upper, "mean NIS {mean_nis} >= {upper}");
    let mut drift_rms = Vec::new();
    // The constraint at 0.1 m/s, half the rover's speed (`katwijk_nhc_per_outage`: at 0.02
    // m/s its heading is overconfident and it costs in the first outage).
    for nhc in [None, Some(0.1)] {
        let aids = Aids {
            nhc,
            outages: Some(outages),
            ..base
        };
        let run = drive(&imu, &fixes, initial, spec, aids, &times);
        let filter = metric(&outages, &run, &run.error);
        let predicted = outage_drift_predicted(&outages, &run.t, &run.sigma).unwrap();
        let raw = metric(&outages, &run, &run.free_raw);
        let cal = metric(&outages, &run, &run.free_calibrated);
        let heading = heading_errors(&run, courses.iter().map(|c| c.1));
        let horizontal: Vec<f64> = run.error.iter().map(|e| e.xy().norm()).collect();
        let sigma_h: Vec<f64> = run.sigma.iter().map(|s| s.xy().norm()).collect();
        println!(
            "outages {outages}, NHC {nhc:?}: horizontal error at every fix RMS {:.2} m, max {:.2} \
             (σ RMS {:.2}); heading against the course RMS {:.1} deg, max {:.1} (σ RMS {:.1})",
            rms(horizontal.iter().copied()),
            horizontal.iter().fold(0.0f64, |m, x| m.max(*x)),
            rms(sigma_h.iter().copied()),
            rms(heading.iter().copied()).to_degrees(),
            heading
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .to_degrees(),
            rms(run.heading.iter().map(|h| h.2)).to_degrees()
        );
        print_metric("filter", &filter);
        print_metric("filter's predicted sigma", &predicted);
        print_metric("free navigator, raw", &raw);
        print_metric("free navigator, calibrated", &cal);
        assert!(run.rejected.is_empty(), "{:?}", run.rejected);
        // The heading through the outages: within twice its sigma plus the 2.2 deg residual
        // of the course itself (measured: 2.8 deg, σ 7.9; with the NHC 2.3 deg, σ 1.9).
        let sigma_psi = rms(run.heading.iter().map(|h| h.2));
        assert!(
            rms(heading.iter().copied()) < 2.0 * sigma_psi + 2.2f64.to_radians(),
            "{sigma_psi}"
        );
        // The filter's calibration must buy at least a factor 2 over the free MEMS navigator
        // (measured: 6 to 8), and its sigma must not claim less than a third of the drift.
        assert!(
            filter.rms_horizontal < 0.5 * raw.rms_horizontal,
            "{} vs {}",
            filter.rms_horizontal,
            raw.rms_horizontal
        );
        for (d, s) in filter.outages.iter().zip(&predicted.outages) {
            assert!(s.horizontal >= d.horizontal / 3.0, "{d:?} {s:?}");
        }
        drift_rms.push(filter.rms_horizontal);
    }
    // The constraint bounds the lateral and vertical velocity in the outages: a third of the
    // drift (measured: 0.59 m with it, 2.02 m without; the margin a factor 1.7).
    assert!(drift_rms[1] < 0.5 * drift_rms[0], "{drift_rms:?}");
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn enav_gps_aided_track_is_no_worse_than_the_gps() {
    let Some(start) = enav_start() else {
        return;
    };
    // The default speed limit (0.5 m/s) is above the rover's driving speed (about 0.4 m/s):
    // it declares rest while the rover drives evenly (RMS 1.83 m instead of 0.96 m); 0.1.
    let mut detector = RestConfig::from_model(&start.spec.imu, start.imu.dt(), 0.5).unwrap();
    detector.speed_limit = 0.1;
    // The GPS against the reference: the fix nearest each reference epoch.
    let gps_error: Vec<Vector3<f64>> = start
        .reference
        .iter()
        .map(|(t, p, _)| {
            let k = start
                .gps
                .partition_point(|f| f.t < *t)
                .min(start.gps.len() - 1);
            ned_offset(&start.gps[k].position, p)
        })
        .collect();
    let mean_offset = |e: &[Vector3<f64>]| e.iter().sum::<Vector3<f64>>() / e.len() as f64;
    let horizontal =
        |e: &[Vector3<f64>], offset: Vector3<f64>| rms(e.iter().map(|x| (x - offset).xy().norm()));
    let gps_offset = mean_offset(&gps_error);
    let gps_rms = horizontal(&gps_error, Vector3::zeros());
    println!(
        "eNAV GPS vs reference: RMS {:.2} m, {:.2} m with its mean offset {:.2?} removed",
        horizontal(&gps_error, Vector3::zeros()),
        horizontal(&gps_error, gps_offset),
        gps_offset.as_slice()
    );
    let base = fixes_only();
    let started = std::time::Instant::now();
    // A skid-steered rover slips sideways in its turns: the constraint gets 0.2 m/s, half the
    // driving speed (0.05 m/s makes the heading overconfident: the variant below).
    let nhc = |sigma: f64, rest: bool| Aids {
        nhc: Some(sigma),
        detector: rest.then_some(detector),
        ..base
    };
    let variants = [
        ("IMU alone", base),
        ("GPS", base),
        ("GPS + NHC", nhc(0.2, false)),
        ("GPS + NHC at 0.05 m/s", nhc(0.05, false)),
        (
            "GPS + ZUPT/ZARU",
            Aids {
                detector: Some(detector),
                ..base
            },
        ),
        ("GPS + NHC + ZUPT/ZARU", nhc(0.2, true)),
    ];
    let mut results = Vec::new();
    for (name, aids) in variants {
        let used = if name == "IMU alone" {
            &start.fixes[..0]
        } else {
            &start.fixes[..]
        };
        let run = start.run(used, aids);
        let error: Vec<Vector3<f64>> = reference_errors(&run, &start.reference);
        let heading_error = heading_errors(&run, start.reference.iter().map(|r| r.2));
        println!(
            "  {name:<22} RMS {:.2} m, {:.2} m offset removed; heading RMS {:.1} deg, max {:.1}, \
             its sigma RMS {:.1}; rejected {}, rest updates {}",
            horizontal(&error, Vector3::zeros()),
            horizontal(&error, mean_offset(&error)),
            rms(heading_error.iter().copied()).to_degrees(),
            heading_error
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .to_degrees(),
            rms(run.heading.iter().map(|h| h.2)).to_degrees(),
            run.rejected.len(),
            run.rest_updates
        );
        results.push((
            horizontal(&error, Vector3::zeros()),
            rms(heading_error.iter().copied()),
            rms(run.heading.iter().map(|h| h.2)),
        ));
    }
    // The GPS-aided track is no worse than the GPS against the reference, with a margin of
    // the reference's own accuracy (decimetres, SOURCE.md: 0.1 m on the GPS's 0.98 m RMS);
    // every aid keeps it within 1.5 times the GPS's error (measured 0.93 to 1.23 m).
    let (free, gps_only, with_nhc) = (results[0], results[1], results[2]);
    for (k, r) in results.iter().enumerate().skip(1) {
        assert!(r.0 < 1.5 * gps_rms, "variant {k}: {}", r.0);
    }
    for r in [gps_only, with_nhc] {
        assert!(r.0 < gps_rms + 0.1, "{} vs GPS {gps_rms}", r.0);
    }
    // The free navigator runs away (km) while its heading holds to the gyro's drift (7.7 deg
    // RMS). The GPS alone cannot see the heading of a rover at 0.4 m/s: its error (10.2 deg)
    // stays within twice its growing sigma (8.1 deg RMS). The constraint makes the heading
    // observable: better than the gyro's alone (4.4 deg), within twice its sigma (2.4 deg)
    // plus the reference's degree.
    assert!(free.0 > 100.0 * gps_rms, "{}", free.0);
    assert!(gps_only.1 < 2.0 * gps_only.2, "{gps_only:?}");
    assert!(with_nhc.1 < free.1, "{with_nhc:?} vs {free:?}");
    assert!(
        with_nhc.1 < 2.0 * with_nhc.2 + 1f64.to_radians(),
        "{with_nhc:?}"
    );
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn enav_outages_drift_and_heading() {
    let Some(start) = enav_start() else {
        return;
    };
    let times: Vec<f64> = start.checkpoints.clone();
    let started = std::time::Instant::now();
    let outages = Outages::new(60.0, 30.0, 120.0).unwrap();
    let base = fixes_only();
    println!("eNAV against the reference, outages {outages}:");
    for nhc in [None, Some(0.2)] {
        for cut in [None, Some(outages)] {
            let aids = Aids {
                nhc,
                outages: cut,
                ..base
            };
            let run = start.run(&start.fixes, aids);
            let error: Vec<Vector3<f64>> = reference_errors(&run, &start.reference);
            let horizontal: Vec<f64> = error.iter().map(|e| e.xy().norm()).collect();
            let sigma_h: Vec<f64> = run.checkpoint_sigma.iter().map(|s| s.xy().norm()).collect();
            let e = enav_errors(&run, &start.reference);
            println!(
                " NHC {nhc:?}, outages {}: horizontal RMS {:.2} m, max {:.2} (σ RMS {:.2}); heading \
                 RMS {:.1} deg, max {:.1} (σ RMS {:.1}); rejected {}",
                cut.is_some(),
                e.0,
                horizontal.iter().fold(0.0f64, |m, x| m.max(*x)),
                rms(sigma_h.iter().copied()),
                e.1.to_degrees(),
                e.2.to_degrees(),
                e.3.to_degrees(),
                run.rejected.len()
            );
            let filter = outage_drift(&outages, &times, &error).unwrap();
            let predicted =
                outage_drift_predicted(&outages, &times, &run.checkpoint_sigma).unwrap();
            print_metric("vs reference", &filter);
            print_metric("predicted sigma", &predicted);
            if cut.is_some() {
                let raw = metric(&outages, &run, &run.free_raw);
                let vs_fixes = metric(&outages, &run, &run.error);
                print_metric("vs the GPS fixes", &vs_fixes);
                print_metric("free navigator vs the fixes", &raw);
                // Each outage's drift within 3 predicted sigmas (the σ before the outage is
                // the GPS's 1.7 m; measured: 0.2 to 0.7 of one sigma).
                for (d, s) in filter.outages.iter().zip(&predicted.outages) {
                    assert!(d.horizontal < 3.0 * s.horizontal, "{d:?} {s:?}");
                }
                if nhc.is_some() {
                    // The constraint keeps aiding in the outage: a tenth of the drift of the
                    // free navigator (measured 2.7 against 26.2 m; the margin 2.5 times).
                    assert!(
                        vs_fixes.rms_horizontal < 0.25 * raw.rms_horizontal,
                        "{vs_fixes:?} {raw:?}"
                    );
                    // And the heading stays within twice its sigma plus the reference's
                    // degree (4.5 against σ 2.9 deg).
                    assert!(e.1 < 2.0 * e.3 + 1f64.to_radians(), "{e:?}");
                } else {
                    assert!(e.1 < 2.0 * e.3, "{e:?}");
                }
            }
        }
    }
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn scale_factors_on_the_turning_rover() {
    let Some(start) = enav_start() else {
        return;
    };
    let outages = Outages::new(60.0, 30.0, 120.0).unwrap();
    let started = std::time::Instant::now();
    let base = fixes_only();
    println!("eNAV with the scale factors (consumer: 3 % one-sigma):");
    let mut results = Vec::new();
    for nhc in [None, Some(0.2)] {
        for blocks in SCALE_LAYOUTS {
            for cut in [None, Some(outages)] {
                let aids = Aids {
                    nhc,
                    outages: cut,
                    blocks,
                    ..base
                };
                let run = start.run(&start.fixes, aids);
                let e = enav_errors(&run, &start.reference);
                let error: Vec<Vector3<f64>> = reference_errors(&run, &start.reference);
                let drift = outage_drift(&outages, &start.checkpoints, &error).unwrap();
                let scale = if blocks.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; gyro scale {:.4?} ± {:.4?}",
                        run.sensors.gyro_scale.as_slice(),
                        &run.installation_sigma[..3]
                    )
                };
                println!(
                    "  NHC {nhc:?}, {} states, outages {}: RMS {:.2} m, outage drift RMS {:.2} m; \
                     heading RMS {:.1} deg (σ {:.1}){scale}",
                    N + 3 * blocks.len(),
                    cut.is_some(),
                    e.0,
                    drift.rms_horizontal,
                    e.1.to_degrees(),
                    e.3.to_degrees()
                );
                let sigma_k = run.installation_sigma.get(2).copied();
                results.push((nhc, blocks.len(), cut, drift.rms_horizontal, e.1, sigma_k));
            }
        }
    }
    let find = |nhc: Option<f64>, layout: usize| {
        results
            .iter()
            .find(|r| r.0 == nhc && r.1 == layout && r.2.is_some())
            .unwrap()
    };
    // With the constraint, the turns (several full circles) make the yaw gyro's scale factor
    // observable: its σ falls from the grade's 3 % below 1 % (measured 0.75 %, the estimate
    // -0.8 %), and the outages drift less (1.84 against 2.18 m) with a heading no worse
    // (4.1 against 4.5 deg). Without the constraint the heading is not observed, nor is the
    // scale factor (σ 1.7 %).
    let (with, without) = (find(Some(0.2), 1), find(Some(0.2), 0));
    assert!(with.5.unwrap() < 0.01, "{with:?}");
    assert!(with.3 < without.3, "{with:?} vs {without:?}");
    assert!(
        with.4 < without.4 + 0.5f64.to_radians(),
        "{with:?} vs {without:?}"
    );
    assert!(find(None, 1).5.unwrap() > 0.01, "{:?}", find(None, 1));
    println!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn katwijk_nhc_per_outage() {
    let Some((imu, fixes, initial, spec)) = katwijk_start(KATWIJK_CLOCK_OFFSET) else {
        return;
    };
    let outages = Outages::new(60.0, 30.0, 90.0).unwrap();
    let courses: Vec<(f64, f64)> = rtk_courses(&fixes);
    let times: Vec<f64> = courses.iter().map(|c| c.0).collect();
    let base = Aids {
        rest_until: 19.0,
        outages: Some(outages),
        clock_sigma: 0.3,
        ..fixes_only()
    };
    let mut results = Vec::new();
    for blocks in SCALE_LAYOUTS {
        // The 21 states with the constraint below 0.1 m/s stop at 220 s: the accelerometer's
        // y scale factor runs to 0.5 (σ 0.02), which the compensation refuses.
        for nhc in [None, Some(0.02), Some(0.05), Some(0.1), Some(0.2)] {
            if blocks.len() == 2 && nhc.is_some_and(|s| s < 0.1) {
                continue;
            }
            let aids = Aids {
                nhc,
                blocks,
                ..base
            };
            let run = drive(&imu, &fixes, initial, spec, aids, &times);
            let heading = heading_errors(&run, courses.iter().map(|c| c.1));
            let inside: Vec<f64> = heading
                .iter()
                .zip(&times)
                .filter(|(_, t)| outages.contains(**t))
                .map(|(h, _)| *h)
                .collect();
            let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
            let filter = metric(&outages, &run, &run.error);
            let sigma = rms(run.heading.iter().map(|h| h.2));
            println!(
                "{} states, NHC {nhc:?}: heading mean {:+.2} deg RMS {:.2} (σ {:.2}), in the outages \
                 mean {:+.2}",
                N + 3 * blocks.len(),
                mean(&heading).to_degrees(),
                rms(heading.iter().copied()).to_degrees(),
                rms(run.heading.iter().map(|h| h.2)).to_degrees(),
                mean(&inside).to_degrees()
            );
            print_metric("filter", &filter);
            results.push((
                blocks.len(),
                nhc,
                filter,
                rms(heading.iter().copied()),
                sigma,
            ));
        }
    }
    let find = |layout: usize, nhc: Option<f64>| {
        results
            .iter()
            .find(|r| r.0 == layout && r.1 == nhc)
            .unwrap()
    };
    let (none, tight, loose) = (find(0, None), find(0, Some(0.02)), find(0, Some(0.1)));
    // At 0.02 m/s the constraint is overconfident: the heading's σ (1.2 deg) is half its
    // error against the course (2.3 deg). At 0.1 m/s (half the rover's speed) it is not
    // (1.9 deg against 2.3, the course's own residual being 2.2), and it shortens every
    // outage's drift (measured: 0.77, 0.26, 0.62 m against 1.39, 2.64, 1.83 without).
    assert!(tight.3 > 1.5 * tight.4, "{} {}", tight.3, tight.4);
    assert!(
        loose.3 < loose.4 + 1f64.to_radians(),
        "{} {}",
        loose.3,
        loose.4
    );
    for (a, b) in loose.2.outages.iter().zip(&none.2.outages) {
        assert!(a.horizontal < 0.75 * b.horizontal, "{a:?} vs {b:?}");
    }
    // The gyro scale factors (18 states) change little on a rover that barely turns
    // (measured: 2.15 against 2.02 m without the NHC, 0.57 against 0.59 with it).
    for nhc in [None, Some(0.1)] {
        let (a, b) = (find(1, nhc).2.rms_horizontal, find(0, nhc).2.rms_horizontal);
        assert!(a < 1.15 * b, "NHC {nhc:?}: {a} vs {b}");
    }
}

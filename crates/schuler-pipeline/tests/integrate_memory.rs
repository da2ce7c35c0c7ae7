//! Memory of `integrate_file` with the smoother: a drive ten times as long (with a row and an
//! epoch every 0.05 s, so that rows, nominals and epochs held in memory would show as tens of
//! MB) raises the process's peak resident memory (the kernel's high-water mark, `VmHWM`) by
//! less than a few MiB over the short one's: the blocks, the epochs, the nominals and the
//! smoothed rows go through bounded buffers and temporary files. (Alone in its test binary,
//! so that no other test moves the figures.)

mod common;

use schuler::integration::{IntegratorConfig, Rows};
use schuler_pipeline::{integrate_file, IntegrateJob};

use common::drive::{drive, Drive, LEVER_ARM};
use common::{go_on, Scratch};

/// The allowed growth of the peak \[bytes\] from the short run to the long one.
const ALLOWED_GROWTH: u64 = 4 << 20;

fn run(scratch: &Scratch, drive: &Drive) -> u64 {
    let mut config = IntegratorConfig::new(drive.spec);
    config.sensors.gnss_lever_arm = LEVER_ARM;
    let mut job = IntegrateJob::new(&drive.imu, &drive.gnss, scratch.path("nav.csv"), config);
    job.initial = Some(drive.truth0);
    job.rows = Rows::Every(0.05);
    job.block_rows = 4096;
    job.smoothed_output = Some(scratch.path("smoothed.csv"));
    job.innovations_output = Some(scratch.path("innovations.csv"));
    integrate_file(&job, go_on).unwrap().rows
}

#[test]
fn a_ten_times_longer_drive_smooths_in_the_same_memory() {
    let scratch = Scratch::new("integrate-memory");
    // Both drives are written first (streamed), so that their making is not in the figures.
    let short = drive(&scratch, "short", 60.0, 100.0, false);
    let long = drive(&scratch, "long", 600.0, 100.0, false);
    let rows_short = run(&scratch, &short);
    let after_short = common::memory("VmHWM");
    let rows_long = run(&scratch, &long);
    let after_long = common::memory("VmHWM");
    assert_eq!((rows_short, rows_long), (1200, 12000));
    let leftovers: Vec<_> = std::fs::read_dir(scratch.path(""))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|name| name.ends_with(".bin"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    if let (Some(short), Some(long)) = (after_short, after_long) {
        eprintln!(
            "peak resident memory: {:.1} MiB after {rows_short} rows, {:.1} MiB after \
             {rows_long} rows",
            short as f64 / 1048576.0,
            long as f64 / 1048576.0
        );
        let growth = long.saturating_sub(short);
        assert!(growth < ALLOWED_GROWTH, "the peak grew by {growth} bytes");
    }
}

//! Memory of the streaming reader on a 1,000,000-line file: the block's columns keep the
//! capacity of the first block, and the process's resident memory does not grow with the
//! file. (Alone in its test binary, so that no other test moves the resident-memory figure.)

mod common;

use std::io::{BufWriter, Write};

use schuler_io::{ImuBlock, ImuFormat, ImuReader, ReadOptions};

const LINES: usize = 1_000_000;
const MAX_ROWS: usize = 1000;

/// Resident memory of this process \[bytes\] (Linux), or `None` elsewhere.
fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[test]
fn a_million_lines_read_in_blocks_keep_memory_flat() {
    let dir = common::scratch("memory");
    let path = dir.join("long.txt");
    {
        let mut out = BufWriter::new(std::fs::File::create(&path).unwrap());
        writeln!(out, "# 1,000,000 samples at 200 Hz, t dtheta(3) dv(3)").unwrap();
        for k in 1..=LINES {
            writeln!(out, "{} 1e-7 0 -3.6e-7 0 0 -0.049", k as f64 * 0.005).unwrap();
        }
        out.flush().unwrap();
    }
    let options = ReadOptions {
        format: ImuFormat::Text,
        ..ReadOptions::default()
    };
    let resident_before = resident_bytes();
    let mut reader = ImuReader::open(&path, &options).unwrap();
    let mut block = ImuBlock::new();
    let mut capacity = None;
    let mut resident_max = resident_before;
    let mut samples = 0;
    let mut blocks = 0;
    loop {
        let n = reader.read_block(&mut block, MAX_ROWS).unwrap();
        if n == 0 {
            break;
        }
        samples += n;
        blocks += 1;
        let c = block.capacity();
        assert!(c <= MAX_ROWS, "block {blocks}: capacity {c} > {MAX_ROWS}");
        for column in [
            block.t.capacity(),
            block.gyro.capacity(),
            block.accel.capacity(),
            block.rows.capacity(),
        ] {
            assert_eq!(column, *capacity.get_or_insert(c), "block {blocks}");
        }
        if blocks % 100 == 0 {
            resident_max = resident_max.max(resident_bytes());
        }
    }
    assert_eq!(samples, LINES);
    assert_eq!(blocks, LINES / MAX_ROWS);
    assert_eq!(capacity, Some(MAX_ROWS));
    assert!(reader.take_warnings().is_empty());
    assert_eq!(block.rows.capacity(), MAX_ROWS);
    // The whole file held in memory would be 64 MB (t, gyro, accel, row: 64 B a sample); the
    // reader holds two buffers of 256 KiB, the samples read ahead at open and the block.
    if let (Some(before), Some(max)) = (resident_before, resident_max) {
        let growth = max.saturating_sub(before);
        assert!(growth < 8 << 20, "resident memory grew by {growth} B");
    } else {
        eprintln!("resident memory not measured (no /proc/self/status)");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

//! The streaming reader: the same samples, errors and warnings as the whole-file reader for
//! every format and block size, checks across block boundaries, the gap reference of the
//! file's start, progress counts, and the real PSINS file.

mod common;

use std::fmt::Write as _;
use std::path::Path;

use schuler_io::{
    read_imu, read_imu_with, Error, ImuBlock, ImuFormat, ImuReader, ImuRecords, ReadOptions,
    Warning, GAP_REFERENCE_INTERVALS, MAGNITUDE_SAMPLES, MAX_GAP_WARNINGS,
};

/// Block sizes to try: one sample, a small odd size, around the samples read ahead at open,
/// and no limit.
const BLOCK_SIZES: [usize; 6] = [1, 7, 1000, 1001, 1002, usize::MAX];

/// A file's text and the 1-based line of each of its samples.
struct File {
    text: String,
    rows: Vec<usize>,
}

impl File {
    fn new() -> Self {
        File {
            text: String::new(),
            rows: Vec::new(),
        }
    }

    /// A line that is not a sample (header, comment, blank).
    fn other(&mut self, line: &str) {
        self.text += line;
        self.text.push('\n');
    }

    fn sample(&mut self, line: &str) {
        self.other(line);
        self.rows.push(self.text.matches('\n').count());
    }
}

/// `n` sample times at `dt`, with gaps (3 intervals long) after samples 1500 and 2200, past
/// the samples read ahead at open.
fn times(n: usize, dt: f64) -> Vec<f64> {
    let mut t = Vec::with_capacity(n);
    let mut now = 1000.0;
    for k in 0..n {
        now += if k == 1500 || k == 2200 { 3.0 * dt } else { dt };
        t.push(now);
    }
    t
}

/// Comments and blank lines among the samples, so that lines and samples differ.
fn interleave(file: &mut File, k: usize, comment: &str) {
    if k % 400 == 17 {
        file.other(&format!("{comment} a comment at sample {k}"));
    }
    if k % 650 == 3 {
        file.other("");
        file.other("   ");
    }
}

fn csv_file(header: &str, rates: bool, counts: bool) -> File {
    let mut file = File::new();
    if counts {
        file.other("# gyro_quantum_rad = 4.84813681109536e-7");
        file.other("# accel_quantum_mps = 0.0012225 0.0012225 0.001");
    }
    file.other(header);
    let dt = 0.005;
    for (k, t) in times(2600, dt).into_iter().enumerate() {
        interleave(&mut file, k, "#");
        let x = k as f64;
        let line = if counts {
            format!("{t},{},-2,{},3,-1,-49", k % 5, k % 3)
        } else {
            let s = if rates { 1.0 / dt } else { 1.0 };
            format!(
                "{t},{},{},{},{},{},{}",
                1e-7 * s * (x / 3.0).sin(),
                -0.0,
                3.6e-7 * s,
                1e-4 * s * x.cos(),
                -2e-4 * s,
                -9.7932 * dt * s
            )
        };
        file.sample(&line);
    }
    file
}

fn psins_file() -> File {
    let mut file = File::new();
    file.other("% PSINS-format SIMU log file.");
    file.other("");
    file.other("1.0 2.0 -90.0 0.5 1.5 -0.25");
    file.other("30.0 114.0 20.0 100.0 10.0 9.78");
    file.other("0.1 0.2 0.3 125 250 375");
    for k in 0..2600 {
        interleave(&mut file, k, "%");
        file.sample(&format!("{} 0 {} -3 {} 80", k % 7, k % 2, k % 5));
    }
    file
}

fn text_file() -> File {
    let mut file = File::new();
    file.other("# t dtheta(3) dv(3), FRD");
    for (k, t) in times(2600, 0.005).into_iter().enumerate() {
        interleave(&mut file, k, "#");
        let x = k as f64;
        file.sample(&format!(
            "{t} {} 0 3.6e-7\t{} -2e-4 -0.049",
            1e-7 * x.sin(),
            1e-4 * x.cos()
        ));
    }
    file
}

/// Every test file: name, text and sample lines, and the format to name.
fn files() -> Vec<(&'static str, File, ImuFormat)> {
    vec![
        (
            "increments.csv",
            csv_file("t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z", false, false),
            ImuFormat::Auto,
        ),
        (
            "rates.csv",
            csv_file(
                "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z",
                true,
                false,
            ),
            ImuFormat::Csv,
        ),
        (
            "counts.csv",
            csv_file(
                "t,gyro_count_x,gyro_count_y,gyro_count_z,accel_count_x,accel_count_y,\
                 accel_count_z",
                false,
                true,
            ),
            ImuFormat::Auto,
        ),
        ("lasers.imu", psins_file(), ImuFormat::Psins),
        ("imu.txt", text_file(), ImuFormat::Auto),
    ]
}

/// Everything a read gives, gathered block by block.
#[derive(Debug, Default)]
struct Streamed {
    samples: ImuBlock,
    warnings: Vec<Warning>,
}

/// Read `path` in blocks of `max_rows`, checking the block contract on the way.
fn stream(path: &Path, options: &ReadOptions, max_rows: usize) -> (ImuReader, Streamed) {
    let mut reader = ImuReader::open(path, options).unwrap();
    let mut out = Streamed {
        warnings: reader.take_warnings(),
        ..Streamed::default()
    };
    let mut block = ImuBlock::new();
    let mut capacity = None;
    let mut bytes = reader.bytes_read();
    loop {
        let n = reader.read_block(&mut block, max_rows).unwrap();
        assert_eq!(n, block.len());
        assert!(n <= max_rows);
        assert!(block.capacity() <= max_rows, "{}", block.capacity());
        assert!(reader.bytes_read() >= bytes, "progress never goes back");
        bytes = reader.bytes_read();
        out.warnings.extend(reader.take_warnings());
        if n == 0 {
            break;
        }
        if n == max_rows {
            // Full blocks after the first reuse the first one's columns.
            assert_eq!(*capacity.get_or_insert(block.capacity()), block.capacity());
        }
        out.samples.t.extend_from_slice(&block.t);
        out.samples.gyro.extend_from_slice(&block.gyro);
        out.samples.accel.extend_from_slice(&block.accel);
        out.samples.rows.extend_from_slice(&block.rows);
    }
    // The end is sticky and its warnings came once.
    assert_eq!(reader.read_block(&mut block, max_rows).unwrap(), 0);
    assert!(reader.take_warnings().is_empty());
    assert_eq!(reader.rows_read(), out.samples.len());
    assert_eq!(Some(reader.bytes_read()), reader.file_len());
    (reader, out)
}

fn bits(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
    v.iter().map(|x| x.map(f64::to_bits)).collect()
}

/// The streamed samples are the whole file's, bit for bit, with the same warnings.
fn assert_same(whole: &ImuRecords, reader: &ImuReader, streamed: &Streamed, what: &str) {
    let s = &streamed.samples;
    assert_eq!(s.len(), whole.len(), "{what}");
    assert_eq!(
        s.t.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        whole.t.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        "{what}"
    );
    assert_eq!(bits(&s.gyro), bits(&whole.gyro), "{what}");
    assert_eq!(bits(&s.accel), bits(&whole.accel), "{what}");
    assert_eq!(streamed.warnings, whole.warnings, "{what}");
    assert_eq!(reader.kind(), whole.kind, "{what}");
    assert_eq!(reader.format(), whole.format, "{what}");
    assert_eq!(reader.axes(), whole.axes, "{what}");
    assert_eq!(reader.initial(), whole.initial.as_ref(), "{what}");
}

#[test]
fn every_format_and_block_size_gives_the_whole_file_samples() {
    let dir = common::scratch("stream-same");
    for (name, file, format) in files() {
        let plain = common::write(&dir, name, &file.text);
        let gz = common::write_gz(&dir, &format!("{name}.gz"), &file.text);
        let options = ReadOptions {
            format,
            ..ReadOptions::default()
        };
        let whole = read_imu_with(&plain, &options).unwrap();
        assert_eq!(whole.len(), file.rows.len(), "{name}: no sample dropped");
        let gaps = if format == ImuFormat::Psins { 0 } else { 2 };
        assert_eq!(whole.warnings.len(), gaps, "{name}: {:?}", whole.warnings);
        assert_eq!(read_imu_with(&gz, &options).unwrap(), whole, "{name}: gzip");
        for path in [&plain, &gz] {
            for max_rows in BLOCK_SIZES {
                let what = format!("{} in blocks of {max_rows}", path.display());
                let (reader, streamed) = stream(path, &options, max_rows);
                assert_same(&whole, &reader, &streamed, &what);
                assert_eq!(streamed.samples.rows, file.rows, "{what}");
            }
        }
    }
}

#[test]
fn warnings_past_the_limit_are_counted_at_the_end() {
    let dir = common::scratch("stream-many-gaps");
    let mut text = String::from("t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
    let mut t = 0.0;
    for k in 0..3000 {
        t += if k % 4 == 3 { 0.03 } else { 0.01 };
        writeln!(text, "{t},0,0,0,0,0,-0.098").unwrap();
    }
    let path = common::write(&dir, "gaps.csv", &text);
    let whole = read_imu(&path, ImuFormat::Auto, None).unwrap();
    assert_eq!(whole.warnings.len(), MAX_GAP_WARNINGS + 1);
    let last = whole.warnings.last().unwrap();
    assert!(last.message.starts_with("650 more gaps"), "{last}");
    for max_rows in BLOCK_SIZES {
        let (reader, streamed) = stream(&path, &ReadOptions::default(), max_rows);
        assert_same(&whole, &reader, &streamed, &format!("blocks of {max_rows}"));
    }
    // Read-ahead lists the gaps of the first samples at open; the count comes at the end.
    let mut reader = ImuReader::open(&path, &ReadOptions::default()).unwrap();
    assert_eq!(reader.take_warnings().len(), MAX_GAP_WARNINGS);
    let mut block = ImuBlock::new();
    assert_eq!(reader.read_block(&mut block, 2000).unwrap(), 2000);
    assert!(reader.take_warnings().is_empty());
    assert_eq!(reader.read_block(&mut block, 2000).unwrap(), 1000);
    assert_eq!(reader.take_warnings(), std::slice::from_ref(last));
}

/// A text file of `n` samples at 0.01 s whose sample `bad` (0-based) has time `t_bad`, with a
/// comment line first; sample k is on line k + 2.
fn text_with_time(n: usize, bad: usize, t_bad: f64) -> String {
    let mut text = String::from("# c\n");
    for k in 0..n {
        let t = if k == bad {
            t_bad
        } else {
            (k + 1) as f64 * 0.01
        };
        writeln!(text, "{t} 0 0 0 0 0 -0.098").unwrap();
    }
    text
}

#[test]
fn time_errors_straddling_a_block_boundary_name_both_lines() {
    let dir = common::scratch("stream-time");
    // Sample 2100 (line 2102) goes back to the time of sample 2098, right after sample 2099
    // (line 2101), the last of a block of 700 (and of 7).
    let path = common::write(&dir, "back.txt", &text_with_time(3000, 2100, 20.99));
    let whole = read_imu(&path, ImuFormat::Auto, None).unwrap_err();
    assert!(matches!(whole, Error::Time { row: 2102, .. }), "{whole}");
    assert!(
        whole
            .to_string()
            .contains("time goes backwards: 20.99 s after 21 s on line 2101"),
        "{whole}"
    );
    for max_rows in [7, 700] {
        let mut reader = ImuReader::open(&path, &ReadOptions::default()).unwrap();
        let mut block = ImuBlock::new();
        let mut good = 0;
        let e = loop {
            match reader.read_block(&mut block, max_rows) {
                Ok(n) => {
                    assert_eq!(n, max_rows, "every block before the error is full");
                    good += n;
                }
                Err(e) => break e,
            }
        };
        assert_eq!(good, 2100);
        assert!(block.is_empty(), "the bad line starts the block");
        assert_eq!(e.to_string(), whole.to_string(), "blocks of {max_rows}");
        assert_eq!(e.row(), Some(2102));
        // The reader does not go past the bad line.
        let again = reader.read_block(&mut block, max_rows).unwrap_err();
        assert!(
            again.to_string().contains("an earlier read failed"),
            "{again}"
        );
    }
    // A repeated time in the middle of a block: the block holds the samples before it.
    let path = common::write(&dir, "repeat.txt", &text_with_time(3000, 2500, 25.0));
    let mut reader = ImuReader::open(&path, &ReadOptions::default()).unwrap();
    let mut block = ImuBlock::new();
    assert_eq!(reader.read_block(&mut block, 2000).unwrap(), 2000);
    let e = reader.read_block(&mut block, 2000).unwrap_err();
    assert!(matches!(e, Error::Time { row: 2502, .. }), "{e}");
    assert!(
        e.to_string()
            .contains("time 25 s repeats the time on line 2501"),
        "{e}"
    );
    assert_eq!(block.len(), 500);
    assert_eq!(*block.rows.last().unwrap(), 2501);
}

#[test]
fn a_bad_file_fails_at_open_before_any_block() {
    let dir = common::scratch("stream-open");
    // Rates under an increments header: the magnitude check of the first samples.
    let body = common::static_rows(3000, 0.005, 1.0 / 0.005);
    let path = common::write(
        &dir,
        "rates.csv",
        &format!("t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n{body}"),
    );
    let e = ImuReader::open(&path, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Kind { row: 1, .. }), "{e}");
    assert!(
        e.to_string()
            .contains(&format!("over the first {MAGNITUDE_SAMPLES} samples")),
        "{e}"
    );
    // A time error among the first samples, a bad line, no samples at all.
    let path = common::write(&dir, "early.txt", &text_with_time(3000, 500, 1.0));
    let e = ImuReader::open(&path, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Time { row: 502, .. }), "{e}");
    let path = common::write(
        &dir,
        "none.csv",
        "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n",
    );
    let e = ImuReader::open(&path, &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no samples"), "{e}");
    // A bad line past the read-ahead fails when its block is read, naming it.
    let mut text = text_with_time(3000, usize::MAX, 0.0);
    text += "30.01 0 0 0 0 -0.098\n";
    let path = common::write(&dir, "late.txt", &text);
    let mut reader = ImuReader::open(&path, &ReadOptions::default()).unwrap();
    let mut block = ImuBlock::new();
    assert_eq!(reader.read_block(&mut block, 3000).unwrap(), 3000);
    let e = reader.read_block(&mut block, 3000).unwrap_err();
    assert!(matches!(e, Error::Syntax { row: 3002, .. }), "{e}");
    // Zero rows is not a request.
    let e = reader.read_block(&mut block, 0).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Invalid {
                arg: "max_rows",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn the_gap_reference_is_the_median_of_the_first_intervals() {
    let dir = common::scratch("stream-reference");
    // 1000 intervals of 0.01 s, then the rate halves for 3000 more: against the start's
    // median every later interval is a gap (the whole-file median would have been 0.02 s).
    let mut text = String::new();
    let mut t = 0.0;
    for k in 0..4001 {
        t += if k <= GAP_REFERENCE_INTERVALS {
            0.01
        } else {
            0.02
        };
        writeln!(text, "{t} 0 0 0 0 0 -0.098").unwrap();
    }
    let path = common::write(&dir, "slower.txt", &text);
    let whole = read_imu(&path, ImuFormat::Auto, None).unwrap();
    assert_eq!(whole.warnings.len(), MAX_GAP_WARNINGS + 1);
    assert_eq!(whole.warnings[0].row, GAP_REFERENCE_INTERVALS + 2);
    assert!(
        whole.warnings[0]
            .message
            .contains("2.0 times the median interval 0.01 s"),
        "{}",
        whole.warnings[0]
    );
    assert!(whole.warnings[MAX_GAP_WARNINGS]
        .message
        .starts_with("2900 more gaps"));
    let (reader, streamed) = stream(&path, &ReadOptions::default(), 1000);
    assert_same(&whole, &reader, &streamed, "slower.txt");
}

#[test]
fn the_reader_can_move_to_another_thread() {
    fn assert_send<T: Send>() {}
    assert_send::<ImuReader>();
    assert_send::<ImuBlock>();
}

#[test]
fn lasergyro_file_streams_like_the_whole_file() {
    let Some(path) = common::shared_data("psins/lasergyro.imu.gz") else {
        return;
    };
    let whole = read_imu(&path, ImuFormat::Auto, None).unwrap();
    assert_eq!(whole.len(), 184_718);
    for max_rows in [7, 1000, 1 << 16] {
        let (reader, streamed) = stream(&path, &ReadOptions::default(), max_rows);
        assert_same(&whole, &reader, &streamed, &format!("blocks of {max_rows}"));
        assert_eq!(
            reader.file_len(),
            Some(std::fs::metadata(&path).unwrap().len())
        );
        // One sample a line after the comments and the three header rows.
        let rows = &streamed.samples.rows;
        assert!(rows.windows(2).all(|w| w[1] == w[0] + 1), "{max_rows}");
    }
}

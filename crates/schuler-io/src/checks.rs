//! The checks made on IMU samples as they are read: time order and gaps on every sample
//! (across block boundaries: the state is the previous sample), magnitudes on the first
//! samples.

use std::path::Path;

use crate::error::{Error, Result, Warning};
use crate::records::{approx, ImuKind};
use crate::source::At;

/// An interval longer than this many reference intervals is a gap. The reference is the
/// median of the file's first [`GAP_REFERENCE_INTERVALS`] intervals (all of them in a shorter
/// file), so that a streaming reader can judge every interval as it comes.
pub const GAP_FACTOR: f64 = 1.5;

/// The gap check's reference interval is the median of this many intervals from the start of
/// the file (or of all of them, if there are fewer).
pub const GAP_REFERENCE_INTERVALS: usize = 1000;

/// At most this many gaps get a warning of their own; one more warning, at the end of the
/// file, counts the rest.
pub const MAX_GAP_WARNINGS: usize = 100;

/// The magnitude check looks at this many samples from the start.
pub const MAGNITUDE_SAMPLES: usize = 1000;

/// The magnitude check is made only when the median interval is at most this \[s\]: at lower
/// rates `g` and `g dt` are too close to tell apart.
pub const MAGNITUDE_MAX_DT: f64 = 0.05;

/// Standard gravity \[m/s^2\], what "looks like g" is compared with (any real `g` is within
/// 0.3 % of it).
const G_STANDARD: f64 = 9.80665;

/// What the file declares its samples to be, and how to say so in a message.
pub(crate) struct Declared {
    /// The kind.
    pub kind: ImuKind,
    /// Line that declares it (the header row); `None` for the first sample's line (formats
    /// without a header).
    pub row: Option<usize>,
    /// What declares it, e.g. `"the header says increments (dtheta_*, dv_*)"`.
    pub says: &'static str,
    /// What to do if the magnitudes contradict it.
    pub hint: &'static str,
}

/// The state of the per-sample checks: the previous sample (time order), the reference
/// interval and the gaps found (gaps), and the warnings not yet handed out.
pub(crate) struct Checks {
    /// Time \[s\] and line of the previous sample (`-inf` and 0 before the first).
    t_prev: f64,
    row_prev: usize,
    /// The reference interval \[s\] (see [`GAP_FACTOR`]) and `GAP_FACTOR` times it; NaN
    /// and `+inf` until it is known.
    dt_reference: f64,
    gap_limit: f64,
    /// Gaps with a warning of their own so far.
    listed: usize,
    /// Gaps past [`MAX_GAP_WARNINGS`], and the line of the first of them.
    unlisted: usize,
    first_unlisted: usize,
    /// Whether the end of the file was reported ([`Checks::finish`]).
    finished: bool,
    warnings: Vec<Warning>,
    /// Whether time that goes backwards or repeats is let through
    /// ([`crate::Validation::Lenient`]).
    disorder_allowed: bool,
}

impl Checks {
    /// Checks before the first sample; gaps are not judged until [`Checks::start_gaps`].
    pub(crate) fn new() -> Self {
        Checks {
            t_prev: f64::NEG_INFINITY,
            row_prev: 0,
            dt_reference: f64::NAN,
            gap_limit: f64::INFINITY,
            listed: 0,
            unlisted: 0,
            first_unlisted: 0,
            finished: false,
            warnings: Vec::new(),
            disorder_allowed: false,
        }
    }

    /// Let time that goes backwards or repeats through ([`crate::Validation::Lenient`]): the
    /// sample is taken and the next interval is measured from it.
    pub(crate) fn allow_disorder(&mut self) {
        self.disorder_allowed = true;
    }

    /// Check the sample at time `t` \[s\] on line `at`: fails unless `t` comes after the
    /// previous sample's time (whichever block that was in); notes a gap if the interval is
    /// longer than [`GAP_FACTOR`] reference intervals.
    #[inline]
    pub(crate) fn check(&mut self, at: At, t: f64) -> Result<()> {
        if t <= self.t_prev {
            if self.disorder_allowed {
                self.t_prev = t;
                self.row_prev = at.row;
                return Ok(());
            }
            return Err(self.time_error(at, t));
        }
        let dt = t - self.t_prev;
        if dt > self.gap_limit {
            self.gap(dt, self.row_prev, at.row);
        }
        self.t_prev = t;
        self.row_prev = at.row;
        Ok(())
    }

    #[cold]
    fn time_error(&self, at: At, t: f64) -> Error {
        let (t_prev, row_prev) = (self.t_prev, self.row_prev);
        let (message, hint) = if t == t_prev {
            (
                format!("time {t} s repeats the time on line {row_prev}"),
                "each sample needs its own time: remove the duplicate line or fix its time \
                 stamp (the reader does not drop samples)",
            )
        } else {
            (
                format!("time goes backwards: {t} s after {t_prev} s on line {row_prev}"),
                "samples must be in time order: sort the file by time, or split it where the \
                 clock was reset",
            )
        };
        Error::Time {
            path: at.path_buf(),
            row: at.row,
            message,
            hint,
        }
    }

    /// Take the reference interval from the first samples of the file (times `t`, on lines
    /// `rows`, already checked for order): the median of their first
    /// [`GAP_REFERENCE_INTERVALS`] intervals. Gaps among them are listed now, later ones as
    /// they are checked. Nothing happens with fewer than two samples.
    pub(crate) fn start_gaps(&mut self, t: &[f64], rows: &[usize]) {
        let n = t.len().min(GAP_REFERENCE_INTERVALS + 1);
        let Some(dt_reference) = median_interval(&t[..n]) else {
            return;
        };
        self.dt_reference = dt_reference;
        self.gap_limit = GAP_FACTOR * dt_reference;
        for k in 1..t.len() {
            let dt = t[k] - t[k - 1];
            if dt > self.gap_limit {
                self.gap(dt, rows[k - 1], rows[k]);
            }
        }
    }

    /// A gap of `dt` \[s\] from the sample on line `row_prev` to the one on line `row`.
    #[cold]
    fn gap(&mut self, dt: f64, row_prev: usize, row: usize) {
        if self.listed == MAX_GAP_WARNINGS {
            if self.unlisted == 0 {
                self.first_unlisted = row;
            }
            self.unlisted += 1;
            return;
        }
        self.listed += 1;
        let dt_reference = self.dt_reference;
        let missing = (dt / dt_reference).round() - 1.0;
        self.warnings.push(Warning {
            row,
            message: format!(
                "gap in time: {} s since line {row_prev} ({:.1} times the median interval {} \
                 s, about {missing} samples missing); increments over it are integrated as one \
                 long interval: check the recording",
                approx(dt),
                dt / dt_reference,
                approx(dt_reference)
            ),
        });
    }

    /// At the end of the file: the warning that counts the gaps not listed one by one (once,
    /// however often it is called).
    pub(crate) fn finish(&mut self) {
        if self.finished {
            return;
        }
        self.finished = true;
        if self.unlisted > 0 {
            self.warnings.push(Warning {
                row: self.first_unlisted,
                message: format!(
                    "{} more gaps in time (longer than {GAP_FACTOR} times the median \
                     interval {} s) from this line on, not listed one by one",
                    self.unlisted,
                    approx(self.dt_reference)
                ),
            });
        }
    }

    /// The warnings found since the last call.
    pub(crate) fn take_warnings(&mut self) -> Vec<Warning> {
        std::mem::take(&mut self.warnings)
    }
}

/// Median of `values` (reordered in place); `values` must not be empty.
fn median(values: &mut [f64]) -> f64 {
    let len = values.len();
    let (below, m, _) = values.select_nth_unstable_by(len / 2, f64::total_cmp);
    let m = *m;
    if len % 2 == 1 {
        m
    } else {
        let lower = below.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + m)
    }
}

/// Median of the intervals `t[k] - t[k-1]`, if there are any.
fn median_interval(t: &[f64]) -> Option<f64> {
    if t.len() < 2 {
        return None;
    }
    let mut dt: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    Some(median(&mut dt))
}

/// Fail when the median |accel| over the first samples fits `g` but the samples are declared
/// increments (so `g dt` was expected), or fits `g dt` but they are declared rates.
///
/// "Fits" means within a factor of 4 of the value and on its side of the geometric mean
/// `g sqrt(dt)` of the two; the check is skipped when the median interval exceeds
/// [`MAGNITUDE_MAX_DT`] (the two are too close) or when the accelerometers read about zero.
/// `t` and `accel` are the file's first samples (at least [`MAGNITUDE_SAMPLES`] of them, or
/// all), `first_row` the line of the first.
pub(crate) fn check_magnitudes(
    path: &Path,
    t: &[f64],
    accel: &[[f64; 3]],
    first_row: usize,
    declared: &Declared,
) -> Result<()> {
    let n = t.len().min(MAGNITUDE_SAMPLES);
    let Some(dt) = median_interval(&t[..n]) else {
        return Ok(());
    };
    if dt > MAGNITUDE_MAX_DT {
        return Ok(());
    }
    let mut norms: Vec<f64> = accel[..n]
        .iter()
        .map(|a| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt())
        .collect();
    let a_median = median(&mut norms);
    let g_dt = G_STANDARD * dt;
    let midpoint = G_STANDARD * dt.sqrt();
    let near = |value: f64, target: f64| value > target / 4.0 && value < 4.0 * target;
    let message = if declared.kind.is_increments() {
        (a_median > midpoint && near(a_median, G_STANDARD)).then(|| {
            format!(
                "these look like rates, not increments: {} but the median |dv| over the first \
                 {n} samples is {} m/s, close to g = 9.8 m/s^2 rather than g*dt = {} m/s for \
                 the median interval dt = {} s",
                declared.says,
                approx(a_median),
                approx(g_dt),
                approx(dt)
            )
        })
    } else {
        (a_median < midpoint && near(a_median, g_dt)).then(|| {
            format!(
                "these look like increments, not rates: {} but the median |accel| over the \
                 first {n} samples is {} m/s^2, close to g*dt = {} m/s for the median interval \
                 dt = {} s rather than g = 9.8 m/s^2",
                declared.says,
                approx(a_median),
                approx(g_dt),
                approx(dt)
            )
        })
    };
    match message {
        Some(message) => Err(Error::Kind {
            path: path.to_path_buf(),
            row: declared.row.unwrap_or(first_row),
            message,
            hint: format!(
                "{} (if the magnitudes are right, e.g. in free fall, read with the magnitude \
                 check off)",
                declared.hint
            ),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&mut [5.0]), 5.0);
    }

    #[test]
    fn approximate_numbers_for_messages() {
        assert_eq!(approx(0.0050000000000000044), "0.005");
        assert_eq!(approx(0.030000000000000002), "0.03");
        assert_eq!(approx(9.79326), "9.79326");
        assert_eq!(approx(123456789.0), "123456789");
        assert_eq!(approx(1.5e-7), "0.00000015");
    }

    #[test]
    fn gaps_are_reported_with_their_rows() {
        let t = [0.01, 0.02, 0.03, 0.06, 0.07, 0.08, 0.09, 0.12];
        let rows = [2, 3, 4, 5, 6, 7, 8, 9];
        let path = Path::new("x.csv");
        // The first six samples set the reference; the last two are checked one by one.
        let mut checks = Checks::new();
        for k in 0..6 {
            checks.check(At { path, row: rows[k] }, t[k]).unwrap();
        }
        checks.start_gaps(&t[..6], &rows[..6]);
        for k in 6..8 {
            checks.check(At { path, row: rows[k] }, t[k]).unwrap();
        }
        checks.finish();
        let w = checks.take_warnings();
        assert_eq!(w.iter().map(|w| w.row).collect::<Vec<_>>(), [5, 9]);
        assert!(w[0].message.contains("since line 4"), "{}", w[0].message);
        assert!(w[1].message.contains("since line 8"), "{}", w[1].message);
        assert!(checks.take_warnings().is_empty());
    }
}

//! Where a [`super::Session`] takes its measurements from, in time order: [`Timed`] (a
//! measurement with the input and row it came from), [`MeasurementSource`], and its two
//! forms — [`SliceSource`] over a recording's measurements sorted beforehand (the batch call,
//! the file job) and [`QueueSource`], filled as measurements arrive (the streaming filter, the
//! Monte Carlo's simulated receiver).

use std::collections::VecDeque;

use super::measurements::Measurement;

/// A measurement with where it came from, for the errors and the innovations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timed {
    /// The measurement.
    pub measurement: Measurement,
    /// The input it came from (an argument name or a file's role: `"gnss"`, `"odometer"`).
    pub source: &'static str,
    /// Its row in that input (or the file line), for the errors.
    pub row: usize,
}

/// The measurements of a run in time order.
pub trait MeasurementSource {
    /// The next measurement at or before `t` \[s\], in time order; `None` when the next one
    /// is later (or there is none).
    fn next_due(&mut self, t: f64) -> Option<Timed>;
}

/// A [`MeasurementSource`] over a slice sorted by time.
#[derive(Debug, Clone)]
pub struct SliceSource<'a> {
    items: &'a [Timed],
    next: usize,
}

impl<'a> SliceSource<'a> {
    /// The measurements of `items` (sorted by time) at or after `t0` \[s\] (those at the
    /// initial time are applied at the first update, within its lag).
    pub fn new(items: &'a [Timed], t0: f64) -> Self {
        let next = items.partition_point(|m| m.measurement.t() < t0);
        SliceSource { items, next }
    }
}

impl MeasurementSource for SliceSource<'_> {
    fn next_due(&mut self, t: f64) -> Option<Timed> {
        let m = self.items.get(self.next)?;
        if m.measurement.t() > t {
            return None;
        }
        self.next += 1;
        Some(*m)
    }
}

/// A [`MeasurementSource`] filled as the measurements arrive (in time order).
#[derive(Debug, Clone, Default)]
pub struct QueueSource(VecDeque<Timed>);

impl QueueSource {
    /// Queue `m` (after every one queued before it in time).
    pub fn push(&mut self, m: Timed) {
        self.0.push_back(m);
    }

    /// Measurements queued and not yet due.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether none is queued.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Extend<Timed> for QueueSource {
    fn extend<I: IntoIterator<Item = Timed>>(&mut self, items: I) {
        self.0.extend(items);
    }
}

impl MeasurementSource for QueueSource {
    fn next_due(&mut self, t: f64) -> Option<Timed> {
        if self.0.front()?.measurement.t() <= t {
            self.0.pop_front()
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slice_source_gives_what_is_due_in_order() {
        let at = |t: f64, row: usize| Timed {
            measurement: Measurement::Height {
                t,
                h: 0.0,
                sigma: 1.0,
            },
            source: "baro",
            row,
        };
        let items = [at(0.5, 0), at(1.0, 1), at(1.0, 2), at(2.5, 3)];
        let mut s = SliceSource::new(&items, 0.7);
        assert!(s.next_due(0.9).is_none());
        assert_eq!(s.next_due(1.0).map(|m| m.row), Some(1));
        assert_eq!(s.next_due(1.0).map(|m| m.row), Some(2));
        assert!(s.next_due(2.4).is_none());
        assert_eq!(s.next_due(9.0).map(|m| m.row), Some(3));
        assert!(s.next_due(9.0).is_none());
    }

    #[test]
    fn queue_source_gives_what_is_due_in_order() {
        let at = |t: f64, row: usize| Timed {
            measurement: Measurement::Height {
                t,
                h: 0.0,
                sigma: 1.0,
            },
            source: "baro",
            row,
        };
        let mut q = QueueSource::default();
        q.extend([at(1.0, 0), at(1.0, 1)]);
        q.push(at(2.0, 2));
        assert!(q.next_due(0.5).is_none());
        assert_eq!(q.next_due(1.0).map(|m| m.row), Some(0));
        assert_eq!(q.next_due(1.5).map(|m| m.row), Some(1));
        assert!(q.next_due(1.5).is_none() && q.len() == 1);
        assert_eq!(q.next_due(2.0).map(|m| m.row), Some(2));
        assert!(q.is_empty());
    }
}

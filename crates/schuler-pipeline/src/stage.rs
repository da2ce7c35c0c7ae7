//! The navigation stage of `navigate`: the blocks that pass between its threads, and the
//! stage that turns the samples of an input block into the rows of the completed updates
//! (on the calling thread, block after block, in file order).

use nalgebra::Vector3;
use schuler::init::selftest::Flags;
use schuler::navigation::{Guidance, NavState, Navigator, RateIncrements, RateModel, Sample};
use schuler_io::{ImuBlock, ImuKind, NavRow, Warning};

use crate::columns::{csv_units, nav_row};
use crate::flags::FlagStage;
use crate::series::AidingCursor;
use crate::threads::OutputBlock;

/// A block of samples from the reader thread, with what the reader knew after it.
#[derive(Debug, Default)]
pub(crate) struct ImuInput {
    pub(crate) block: ImuBlock,
    /// The self-test's flags of each sample of `block` (late flags on their own sample).
    pub(crate) flags: Vec<Flags>,
    /// Late flags of the previous block's last sample (known at this block's first).
    pub(crate) carry: Flags,
    /// The reader's warnings found while reading this block.
    pub(crate) warnings: Vec<Warning>,
    pub(crate) rows_read: usize,
    pub(crate) bytes_read: u64,
}

/// A block of output rows for the writer thread (the extra columns row after row, if any).
#[derive(Debug, Default)]
pub(crate) struct NavOutput {
    pub(crate) rows: Vec<NavRow>,
    pub(crate) extra: Vec<f64>,
}

impl OutputBlock for NavOutput {
    fn clear(&mut self) {
        self.rows.clear();
        self.extra.clear();
    }
}

/// The increments of the samples after the initial time: rate samples through the
/// trapezoid (those at or before the initial time only start it), increments and counts as
/// read.
pub(crate) struct Increments {
    pub(crate) rates: RateIncrements,
    pub(crate) kind: ImuKind,
    /// The initial time: samples at or before it are skipped.
    pub(crate) t0: f64,
    /// Samples skipped so far.
    pub(crate) skipped: usize,
}

impl Increments {
    /// For samples of `kind` from the initial time `t0` \[s\], rates by `model`.
    pub(crate) fn new(model: RateModel, kind: ImuKind, t0: f64) -> Self {
        Increments {
            rates: RateIncrements::new(model, t0),
            kind,
            t0,
            skipped: 0,
        }
    }

    /// The increments of the sample at `t` \[s\], or `None` for one at or before the
    /// initial time (counted).
    pub(crate) fn of(
        &mut self,
        t: f64,
        gyro: &[f64; 3],
        accel: &[f64; 3],
    ) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let (gyro, accel) = (Vector3::from(*gyro), Vector3::from(*accel));
        if t <= self.t0 {
            self.skipped += 1;
            if self.kind == ImuKind::Rates {
                self.rates.observe(t, &gyro, &accel);
            }
            return None;
        }
        Some(match self.kind {
            ImuKind::Rates => self.rates.increments(t, &gyro, &accel),
            _ => (gyro, accel),
        })
    }
}

/// The navigation stage.
pub(crate) struct NavStage<'a> {
    pub(crate) navigator: Navigator,
    pub(crate) guidance: Option<Guidance>,
    pub(crate) aiding: AidingCursor<'a>,
    pub(crate) increments: Increments,
    pub(crate) used: usize,
    pub(crate) checks: FlagStage,
}

impl NavStage<'_> {
    /// Navigate the samples of `input`, the rows of the completed updates into `out`; a
    /// navigation error comes with the sample's file line.
    pub(crate) fn block(
        &mut self,
        input: &ImuInput,
        out: &mut NavOutput,
    ) -> Result<(), (schuler::Error, usize)> {
        let block = &input.block;
        self.checks.start(input.carry);
        for k in 0..block.len() {
            let line = block.rows[k];
            self.checks.sample(input.flags[k], line);
            let t = block.t[k];
            let Some((dtheta, dv)) = self.increments.of(t, &block.gyro[k], &block.accel[k]) else {
                continue;
            };
            self.used += 1;
            let updated = step(&mut self.navigator, &mut self.aiding, t, &dtheta, &dv);
            match updated {
                Ok(Some(state)) => self.row(&state, out).map_err(|e| (e, line))?,
                Ok(None) => {}
                Err(e) => return Err((e, line)),
            }
        }
        Ok(())
    }

    /// The output row of a completed update: the state, then the parameters and the flags
    /// (or only closing the flags of the update, without the extra columns).
    fn row(&mut self, state: &NavState, out: &mut NavOutput) -> schuler::Result<()> {
        if let Some(g) = self.guidance.as_mut() {
            let p = g.parameters(state, &self.navigator.last_update_means())?;
            out.extra.extend_from_slice(&csv_units(p.row()));
            out.extra.push(self.checks.close_row());
        } else {
            self.checks.close_row();
        }
        out.rows.push(nav_row(state));
        Ok(())
    }
}

/// One sample into the navigator: the increments at `t`, with the sample's aiding.
fn step(
    navigator: &mut Navigator,
    aiding: &mut AidingCursor<'_>,
    t: f64,
    dtheta: &Vector3<f64>,
    dv: &Vector3<f64>,
) -> schuler::Result<Option<NavState>> {
    let sample = match aiding {
        AidingCursor::None => Sample::increments(t, *dtheta, *dv),
        AidingCursor::Altitude(series) => {
            Sample::increments(t, *dtheta, *dv).with_altitude(series.at(t))
        }
        AidingCursor::Esg(series) => match series.find(t) {
            Some((a_b, b_b)) => Sample::esg(t, *dv, *a_b, *b_b),
            None => {
                return Err(schuler::Error::invalid(
                    "esg",
                    format!("no ESG readout at the sample time {t} s"),
                ))
            }
        },
    };
    navigator.push(&sample)
}

//! The run's CSV log, `log.csv`: one [`LogRow`] every [`LOG_EVERY`] steps (the losses and D's
//! outputs averaged over those steps), with the hold-out IoU and precisions filled in on
//! evaluation steps.
//!
//! The columns are [`LogRow`]'s fields, in order, under a header of their names; each field
//! states its number format (see [`text`] for the serde (de)serialiser of a row). The clearance
//! loss, added later, is the last column, after the hold-out ones; a log from before it reads
//! with 0 there.

mod text;

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::io;
use super::{StepStats, TrainError};

/// The CSV log's file name.
pub const LOG_FILE: &str = "log.csv";
/// Steps per log row.
pub const LOG_EVERY: usize = 50;

/// One row of `log.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LogRow {
    /// The step after which the row was written.
    pub step: usize,
    /// Wall time of all sessions of the run so far, seconds.
    #[serde(serialize_with = "text::fixed::<1, _>")]
    pub elapsed_s: f64,
    /// The learning-rate factor of the row's last step ([`super::Trainer::lr_factor`]).
    #[serde(serialize_with = "text::fixed::<4, _>")]
    pub lr_factor: f64,
    /// Mean D loss.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub loss_d: f64,
    /// Mean adversarial loss of G.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub loss_gan: f64,
    /// Mean feature-matching loss of G.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub loss_fm: f64,
    /// Mean identity loss of G.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub loss_identity: f64,
    /// Mean collision term of D.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub loss_collision: f64,
    /// Mean `D` on free configurations.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub d_free: f64,
    /// Mean `D` on generated configurations.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub d_fake: f64,
    /// Mean `D` on colliding configurations.
    #[serde(serialize_with = "text::fixed::<6, _>")]
    pub d_colliding: f64,
    /// Mean hold-out IoU (evaluation steps only; an empty cell otherwise).
    #[serde(serialize_with = "text::fixed_or_empty::<5, _>")]
    pub holdout_iou: Option<f64>,
    /// Mean hold-out precision (evaluation steps only).
    #[serde(serialize_with = "text::fixed_or_empty::<5, _>")]
    pub holdout_precision: Option<f64>,
    /// Mean hold-out sample precision (evaluation steps only).
    #[serde(serialize_with = "text::fixed_or_empty::<5, _>")]
    pub holdout_sample_precision: Option<f64>,
    /// Mean clearance loss of G (0 in a log from before it existed).
    #[serde(default, serialize_with = "text::fixed::<6, _>")]
    pub loss_clearance: f64,
    /// Mean chart-teacher loss of G (0 in a log from before it existed).
    #[serde(default, serialize_with = "text::fixed::<6, _>")]
    pub loss_teacher: f64,
}

impl LogRow {
    /// The row after `step`: `means` (the [`StepStats`] of the row's steps averaged) and
    /// with `holdout` the mean IoU, precision and sample precision of an evaluation.
    pub fn new(
        step: usize,
        elapsed_s: f64,
        lr_factor: f64,
        means: &StepStats,
        holdout: Option<(f64, f64, f64)>,
    ) -> LogRow {
        LogRow {
            step,
            elapsed_s,
            lr_factor,
            loss_d: means.loss_d,
            loss_gan: means.loss_gan,
            loss_fm: means.loss_fm,
            loss_identity: means.loss_identity,
            loss_collision: means.loss_collision,
            d_free: means.d_free,
            d_fake: means.d_fake,
            d_colliding: means.d_colliding,
            holdout_iou: holdout.map(|h| h.0),
            holdout_precision: holdout.map(|h| h.1),
            holdout_sample_precision: holdout.map(|h| h.2),
            loss_clearance: means.loss_clearance,
            loss_teacher: means.loss_teacher,
        }
    }

    /// The log's header: the field names, comma-separated.
    pub fn header() -> String {
        text::columns(&LogRow::default())
            .expect("a log row should serialise")
            .iter()
            .map(|(name, _)| *name)
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The row as a line of the log (without the line break).
    pub fn to_line(&self) -> String {
        text::columns(self)
            .expect("a log row should serialise")
            .into_iter()
            .map(|(_, cell)| cell)
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Reads a line of a log whose header is `header` (a log's columns are found by name, so
    /// a log from before a column existed reads too).
    ///
    /// # Errors
    /// A message when the line has another number of cells than the header, or a cell does
    /// not parse.
    pub fn parse(header: &str, line: &str) -> Result<LogRow, String> {
        text::parse(header, line)
    }
}

/// The sums of the [`StepStats`] of the steps since the last row.
#[derive(Debug, Default)]
pub(super) struct Means {
    sum: StepStats,
    n: usize,
}

impl Means {
    /// Adds a step's figures.
    pub(super) fn add(&mut self, s: &StepStats) {
        let sum = &mut self.sum;
        sum.loss_d += s.loss_d;
        sum.loss_gan += s.loss_gan;
        sum.loss_fm += s.loss_fm;
        sum.loss_identity += s.loss_identity;
        sum.loss_collision += s.loss_collision;
        sum.d_free += s.d_free;
        sum.d_fake += s.d_fake;
        sum.d_colliding += s.d_colliding;
        sum.loss_clearance += s.loss_clearance;
        sum.loss_teacher += s.loss_teacher;
        self.n += 1;
    }

    /// The means of the figures added since the last call (its `step` is 0), and a fresh
    /// start.
    pub(super) fn take(&mut self) -> StepStats {
        let Means { sum, n } = std::mem::take(self);
        let n = n as f64;
        StepStats {
            step: 0,
            loss_d: sum.loss_d / n,
            loss_gan: sum.loss_gan / n,
            loss_fm: sum.loss_fm / n,
            loss_identity: sum.loss_identity / n,
            loss_collision: sum.loss_collision / n,
            d_free: sum.d_free / n,
            d_fake: sum.d_fake / n,
            d_colliding: sum.d_colliding / n,
            loss_clearance: sum.loss_clearance / n,
            loss_teacher: sum.loss_teacher / n,
        }
    }
}

/// Keeps the log's header and rows up to `step`, creating the file if needed; returns it open
/// for appending. The kept rows stay as they were written; a row that does not read as a
/// [`LogRow`] under the file's header is dropped.
pub(super) fn prepare_log(path: &Path, step: usize) -> Result<fs::File, TrainError> {
    let mut kept = LogRow::header();
    kept.push('\n');
    if let Ok(text) = fs::read_to_string(path) {
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_default();
        for line in lines {
            if LogRow::parse(header, line).is_ok_and(|row| row.step <= step) {
                kept.push_str(line);
                kept.push('\n');
            }
        }
    }
    fs::write(path, kept).map_err(io(path))?;
    fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(io(path))
}

/// Appends `row` to the open log at `path`.
pub(super) fn append(log: &mut fs::File, path: &Path, row: &LogRow) -> Result<(), TrainError> {
    writeln!(log, "{}", row.to_line()).map_err(io(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header of every log written before the row became a struct.
    const LOG_HEADER: &str = "step,elapsed_s,lr_factor,loss_d,loss_gan,loss_fm,loss_identity,loss_collision,d_free,d_fake,d_colliding,holdout_iou,holdout_precision,holdout_sample_precision,loss_clearance";

    /// The header and the rows of the shipped run's log read and write back to the same text,
    /// with the chart-teacher loss (0) after it.
    #[test]
    fn the_shipped_log_reads_and_writes_back_byte_for_byte() {
        assert_eq!(LogRow::header(), format!("{LOG_HEADER},loss_teacher"));
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../trained");
        let text = fs::read_to_string(root.join(LOG_FILE)).expect("trained/log.csv");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(LOG_HEADER));
        let (mut rows, mut evaluated) = (0, 0);
        for line in lines {
            let row = LogRow::parse(LOG_HEADER, line).expect("a row of the shipped log");
            assert_eq!(row.to_line(), format!("{line},0.000000"));
            rows += 1;
            evaluated += usize::from(row.holdout_iou.is_some());
        }
        assert!(
            rows > 100 && evaluated > 10,
            "{rows} rows, {evaluated} evaluated"
        );
    }

    /// A row writes the format the log has always had: one decimal of seconds, four of the
    /// learning-rate factor, six of losses and outputs, five of hold-out figures (empty cells
    /// off evaluation steps), then the clearance and chart-teacher losses.
    #[test]
    fn a_row_writes_the_log_format() {
        let means = StepStats {
            step: 0,
            loss_d: 1.25,
            loss_gan: 0.5,
            loss_fm: 1.0 / 3.0,
            loss_identity: 0.0,
            loss_collision: 2.0,
            d_free: 0.4,
            d_fake: 0.6,
            d_colliding: 0.1,
            loss_clearance: 7.0,
            loss_teacher: 0.25,
        };
        let plain = LogRow::new(50, 17.94, 1.0, &means, None);
        assert_eq!(
            plain.to_line(),
            "50,17.9,1.0000,1.250000,0.500000,0.333333,0.000000,2.000000,0.400000,0.600000,\
             0.100000,,,,7.000000,0.250000"
        );
        let evaluated = LogRow::new(500, 185.5, 1.0, &means, Some((0.6556, 0.9719, 1.0)));
        assert!(
            evaluated
                .to_line()
                .ends_with(",0.100000,0.65560,0.97190,1.00000,7.000000,0.250000"),
            "{}",
            evaluated.to_line()
        );
        // A log from before the clearance loss reads by name, with 0 there.
        let old_header = LOG_HEADER.trim_end_matches(",loss_clearance");
        let old = LogRow::parse(
            old_header,
            "50,17.9,1.0000,1.250000,0.500000,0.333333,0.000000,2.000000,0.400000,0.600000,\
             0.100000,,,",
        )
        .expect("an old row");
        assert_eq!(
            (
                old.step,
                old.loss_clearance,
                old.loss_teacher,
                old.holdout_iou
            ),
            (50, 0.0, 0.0, None)
        );
        assert!(LogRow::parse(LOG_HEADER, "50,17.9,1.0000").is_err());
        assert!(LogRow::parse(LOG_HEADER, &plain.to_line().replace("17.9", "x")).is_err());
    }

    /// The means are the plain averages, and a fresh start follows.
    #[test]
    fn means_average_the_steps_since_the_last_row() {
        let mut m = Means::default();
        for k in 1..=4 {
            m.add(&StepStats {
                step: k,
                loss_d: k as f64,
                loss_clearance: 2.0 * k as f64,
                ..StepStats::default()
            });
        }
        let mean = m.take();
        assert_eq!(
            (mean.loss_d, mean.loss_clearance, mean.d_free),
            (2.5, 5.0, 0.0)
        );
        m.add(&StepStats {
            loss_d: 1.0,
            ..StepStats::default()
        });
        assert_eq!(m.take().loss_d, 1.0);
    }
}

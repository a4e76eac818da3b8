//! The validator's shared pieces: located errors and the checks every section uses (a
//! positive number, a probability, a duration that fits the clock, a cell of the grid).
//! Each section has a module of its own: [`super::grid`], [`super::fire`],
//! [`super::network`] (sensors, radio, corners), [`super::actors`].

use crate::cell::{Cell, Grid};
use crate::error::{dotted, line_col, locate, ConfigError, Seg};
use crate::path;
use crate::time::{millis_to_ns, seconds_to_ns, SimTime, MAX_SECONDS};

use super::raw::{RawCell, RawScenario};
use super::{LoadFile, RunConfig, Scenario, TraceConfig, TraceDetail};

pub(crate) struct Validator<'t> {
    pub text: &'t str,
    pub file: &'t str,
}

pub(crate) type R<T> = Result<T, ConfigError>;

impl Validator<'_> {
    /// An error about the key at `path`, located in the text.
    pub fn err(
        &self,
        path: &[Seg],
        what: String,
        expected: impl Into<Option<String>>,
    ) -> ConfigError {
        let pos = locate(self.text, path).map(|s| line_col(self.text, s.start));
        ConfigError {
            pos,
            key: (!path.is_empty()).then(|| dotted(path)),
            expected: expected.into(),
            ..ConfigError::new(self.file, what)
        }
    }

    /// "invalid value V for 'key'".
    pub fn bad(&self, path: &[Seg], value: impl std::fmt::Display, expected: &str) -> ConfigError {
        // A number of many digits (1e300 written out) shown as mantissa and exponent.
        let shown = value.to_string();
        let shown = match shown.parse::<f64>() {
            Ok(v) if shown.len() > 24 => format!("{v:e}"),
            _ => shown,
        };
        self.err(
            path,
            format!("invalid value {shown} for '{}'", dotted(path)),
            expected.to_string(),
        )
    }

    pub fn positive(&self, path: &[Seg], v: f64) -> R<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.bad(path, v, "a finite number greater than 0"))
        }
    }

    pub fn probability(&self, path: &[Seg], v: f64) -> R<f64> {
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(self.bad(path, v, "a probability from 0 to 1"))
        }
    }

    pub fn seconds(&self, path: &[Seg], v: f64, allow_zero: bool) -> R<SimTime> {
        self.duration(path, v, seconds_to_ns(v), "seconds", 1.0, allow_zero)
    }

    pub fn millis(&self, path: &[Seg], v: f64, allow_zero: bool) -> R<SimTime> {
        self.duration(path, v, millis_to_ns(v), "milliseconds", 1e3, allow_zero)
    }

    fn duration(
        &self,
        path: &[Seg],
        v: f64,
        ns: Option<SimTime>,
        unit: &str,
        per_second: f64,
        allow_zero: bool,
    ) -> R<SimTime> {
        match ns {
            Some(ns) if allow_zero || ns > 0 => Ok(ns),
            _ => {
                let from = if allow_zero {
                    "from 0"
                } else {
                    "greater than 0"
                };
                Err(self.bad(
                    path,
                    v,
                    &format!(
                        "a duration in {unit} {from} up to {:e}",
                        MAX_SECONDS * per_second
                    ),
                ))
            }
        }
    }

    pub fn cell(&self, path: &[Seg], grid: &Grid, RawCell([r, c]): RawCell) -> R<Cell> {
        let ok = |x: i64, max: u32| x >= 1 && x <= i64::from(max);
        if ok(r, grid.rows()) && ok(c, grid.cols()) {
            Ok(Cell::new(r as u32, c as u32))
        } else {
            Err(self.err(
                path,
                format!("cell [{r}, {c}] of '{}' is outside the grid", dotted(path)),
                format!(
                    "a cell [row, col] with row in 1..={} and col in 1..={}",
                    grid.rows(),
                    grid.cols()
                ),
            ))
        }
    }

    /// A whole number in `lo..=hi`.
    pub fn whole(&self, path: &[Seg], v: i64, lo: i64, hi: i64) -> R<i64> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else if hi == i64::MAX || hi >= i64::from(u32::MAX) {
            Err(self.bad(path, v, &format!("a whole number of at least {lo}")))
        } else {
            Err(self.bad(path, v, &format!("a whole number from {lo} to {hi}")))
        }
    }

    pub fn scenario(&self, raw: RawScenario, load: &mut LoadFile<'_>) -> R<Scenario> {
        let seed = match raw.seed {
            None => 0,
            Some(s) => self.whole(&path!["seed"], s, 0, i64::MAX)? as u64,
        };
        let mut raw_grid = raw.grid.unwrap_or_default();
        let raw_changes = raw_grid.changes.take();
        let (grid, cell_size_m, map) = self.grid(raw_grid, load)?;
        let fire = self.fire(raw.fire.unwrap_or_default(), &grid, cell_size_m, load)?;
        let raw_sensors = raw.sensors.unwrap_or_default();
        let deployment = self.deployment(&raw_sensors, &grid, cell_size_m, load)?;
        let sensors = self.sensors(raw_sensors)?;
        let radio = self.radio(raw.radio.unwrap_or_default(), cell_size_m)?;
        let corners = self.corners(raw.corners.unwrap_or_default())?;
        let actors = self.actors(raw.actors, &grid, cell_size_m)?;
        let dispatch = self.dispatch(raw.dispatch.unwrap_or_default())?;
        let changes = self.changes(raw_changes.unwrap_or_default(), &grid, &actors)?;
        let t = raw.trace.unwrap_or_default();
        let trace = TraceConfig {
            detail: t.detail.unwrap_or(TraceDetail::Full),
            frame_interval_ns: self.seconds(
                &path!["trace", "frame_interval_s"],
                t.frame_interval_s.unwrap_or(1.0),
                false,
            )?,
        };
        let raw_run = raw.run.unwrap_or_default();
        let run = RunConfig {
            until_ns: raw_run
                .until_s
                .map(|v| self.seconds(&path!["run", "until_s"], v, false))
                .transpose()?,
            stop_when: self.stop_when(raw_run.stop_when),
        };
        let energy = self.energy(raw.energy.unwrap_or_default(), &grid)?;
        if energy.sample_aj > 0 && sensors.sample_period_ns == 0 {
            return Err(self.err(
                &path!["energy", "sample_j"],
                "key 'energy.sample_j' needs sensors.sample_period_s greater than 0 (with 0 a sensor samples without pause)".into(),
                None,
            ));
        }
        if sensors.report_period_ns.is_some() {
            let at = path!["sensors", "report_period_s"];
            if !radio.enabled {
                return Err(self.err(
                    &at,
                    "key 'sensors.report_period_s' needs the radio (radio.enabled = true)".into(),
                    None,
                ));
            }
            // Reports repeat while a sensor lives, and a sensor whose reports find no way
            // spends nothing on them: only the clock or a drain is sure to end them.
            let drains =
                energy.idle_nw > 0 || (energy.sample_aj > 0 && sensors.sample_period_ns > 0);
            if run.until_ns.is_none() && !(energy.on() && drains) {
                return Err(self.err(
                    &at,
                    "status reports repeat for as long as a sensor lives: give run.until_s, or an [energy] model with idle_mw or sample_j, whose drain empties every battery in the end".into(),
                    None,
                ));
            }
        }
        Ok(Scenario {
            seed,
            grid,
            changes,
            cell_size_m,
            map,
            fire,
            sensors,
            deployment,
            radio,
            corners,
            actors,
            trace,
            run,
            energy,
            dispatch,
        })
    }
}

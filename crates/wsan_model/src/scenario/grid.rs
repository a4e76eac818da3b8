//! `[grid]`: the size, the cell side and the obstacles (a list or a Moving AI map).

use crate::cell::{Grid, MAX_CELLS};
use crate::movingai::{self, MapError};
use crate::path;
use crate::text::oneline;

use super::raw::{Becomes, RawChange, RawGrid};
use super::validate::{Validator, R};
use super::{ActorConfig, GridChange, LoadFile, MapSource, MAX_CELL_SIZE_M, MIN_CELL_SIZE_M};

/// The most `[[grid.changes]]` a scenario may list.
pub const MAX_CHANGES: usize = 1_000_000;

impl Validator<'_> {
    /// Reads a file the scenario names at `key`, and parses it as a Moving AI map.
    pub(super) fn map_file(
        &self,
        key: &[crate::error::Seg],
        what: &str,
        path: &str,
        load: &mut LoadFile<'_>,
    ) -> R<(movingai::MovingAiMap, MapSource)> {
        let shown = oneline(path);
        let text = load(path)
            .map_err(|e| self.err(key, format!("cannot read {what} '{shown}': {e}"), None))?;
        let parsed = movingai::parse_map(&text).map_err(|e: MapError| {
            let place = match e.col {
                Some(c) => format!("{shown}:{}:{c}", e.line),
                None => format!("{shown}:{}", e.line),
            };
            self.err(
                key,
                format!("malformed {what} {place}: {}", e.message),
                None,
            )
        })?;
        Ok((
            parsed,
            MapSource {
                path: path.to_string(),
                text,
            },
        ))
    }

    pub(super) fn grid(
        &self,
        g: RawGrid,
        load: &mut LoadFile<'_>,
    ) -> R<(Grid, f64, Option<MapSource>)> {
        let size = g.cell_size_m.unwrap_or(10.0);
        let cell_size_m = self.positive(&path!["grid", "cell_size_m"], size)?;
        if !(MIN_CELL_SIZE_M..=MAX_CELL_SIZE_M).contains(&cell_size_m) {
            return Err(self.bad(
                &path!["grid", "cell_size_m"],
                size,
                &format!("a cell side in metres from {MIN_CELL_SIZE_M:e} to {MAX_CELL_SIZE_M:e}"),
            ));
        }
        let dim = |key: &'static str, v: i64| -> R<u32> {
            Ok(self.whole(&path!["grid", key], v, 1, i64::from(u32::MAX))? as u32)
        };
        if let Some(path) = g.map {
            if g.obstacles.is_some() {
                return Err(self.err(
                    &path!["grid", "obstacles"],
                    "'grid.obstacles' cannot be combined with 'grid.map'".into(),
                    "either a list of obstacles or a map".to_string(),
                ));
            }
            let (parsed, source) = self.map_file(&path!["grid", "map"], "map", &path, load)?;
            for (key, want, v) in [
                ("rows", parsed.grid.rows(), g.rows),
                ("cols", parsed.grid.cols(), g.cols),
            ] {
                if let Some(v) = v {
                    if v != i64::from(want) {
                        return Err(self.bad(
                            &path!["grid", key],
                            v,
                            &format!(
                                "{want}, as in the map '{}' (or leave it out)",
                                oneline(&path)
                            ),
                        ));
                    }
                }
            }
            return Ok((parsed.grid, cell_size_m, Some(source)));
        }
        let rows = dim("rows", g.rows.unwrap_or(20))?;
        let cols = dim("cols", g.cols.unwrap_or(20))?;
        if u64::from(rows) * u64::from(cols) > MAX_CELLS {
            return Err(self.err(
                &path!["grid", "rows"],
                format!(
                    "grid of {rows} x {cols} = {} cells is too large to simulate",
                    u64::from(rows) * u64::from(cols)
                ),
                format!("at most {MAX_CELLS} cells (for example 4096 x 4096)"),
            ));
        }
        let mut grid = Grid::new(rows, cols);
        for (i, o) in g.obstacles.unwrap_or_default().into_iter().enumerate() {
            let at = path!["grid", "obstacles", i];
            let cell = self.cell(&at, &grid, o)?;
            if grid.is_blocked(cell) {
                return Err(self.err(
                    &at,
                    format!("duplicate obstacle {cell} in 'grid.obstacles'"),
                    "each obstacle cell listed once".to_string(),
                ));
            }
            grid.set_blocked(cell, true);
        }
        Ok((grid, cell_size_m, None))
    }

    /// `[[grid.changes]]`: inside the grid, never an actor's start, one change of a cell at a
    /// time. Kept in time order, ties in file order.
    pub(super) fn changes(
        &self,
        raw: Vec<RawChange>,
        grid: &Grid,
        actors: &[ActorConfig],
    ) -> R<Vec<GridChange>> {
        if raw.len() > MAX_CHANGES {
            return Err(self.err(
                &path!["grid", "changes"],
                format!("{} grid changes are too many", raw.len()),
                format!("at most {MAX_CHANGES}"),
            ));
        }
        let mut out: Vec<GridChange> = Vec::with_capacity(raw.len());
        let mut seen = std::collections::BTreeSet::new();
        for (i, ch) in raw.into_iter().enumerate() {
            let at = path!["grid", "changes", i, "cell"];
            let cell = self.cell(&at, grid, ch.cell)?;
            if let Some(k) = actors.iter().position(|a| a.start == cell) {
                return Err(self.err(
                    &at,
                    format!("grid change of {cell} is at actor {k}'s start"),
                    "a cell where no actor starts".to_string(),
                ));
            }
            let at_ns = self.seconds(&path!["grid", "changes", i, "at_s"], ch.at_s, true)?;
            if !seen.insert((cell, at_ns)) {
                return Err(self.err(
                    &at,
                    format!("{cell} changes twice at {} s in 'grid.changes'", ch.at_s),
                    "one change of a cell at a time".to_string(),
                ));
            }
            out.push(GridChange {
                cell,
                at_ns,
                blocked: ch.becomes == Becomes::Blocked,
            });
        }
        // A stable sort: changes at one time keep the file's order.
        out.sort_by_key(|c| c.at_ns);
        Ok(out)
    }
}

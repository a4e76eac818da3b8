//! `[[actors]]`: where each starts, how fast it goes and how it plans. The step times are
//! derived here, once, and must fit the clock.

use crate::cell::Grid;
use crate::path;
use crate::time::{seconds_to_clock, CLOCK_MAX_SECONDS};

use super::raw::{RawActor, RawKnowledge};
use super::validate::{Validator, R};
use super::{ActorConfig, Knowledge, KnownMap, PlannerKind};

/// The farthest a `sensed` actor may see, in cells.
pub const MAX_SENSE_RADIUS_CELLS: i64 = 1000;

impl Validator<'_> {
    pub(super) fn actors(
        &self,
        raw: Option<Vec<RawActor>>,
        grid: &Grid,
        cell_size_m: f64,
    ) -> R<Vec<ActorConfig>> {
        let raw = raw.unwrap_or_else(|| vec![RawActor::default()]);
        let mut actors = Vec::with_capacity(raw.len());
        for (i, a) in raw.into_iter().enumerate() {
            let key = |k: &'static str| path!["actors", i, k];
            let start = match a.start {
                None => grid.centre(),
                Some(s) => self.cell(&key("start"), grid, s)?,
            };
            if grid.is_blocked(start) {
                let (what, at) = if a.start.is_some() {
                    (
                        format!("actor {i} starts on an obstacle at {start}"),
                        key("start").to_vec(),
                    )
                } else {
                    (
                        format!(
                            "actor {i} would start at the centre {start}, which is an obstacle"
                        ),
                        path!["actors", i].to_vec(),
                    )
                };
                return Err(self.err(
                    &at,
                    what,
                    "a start cell that is not an obstacle (set 'start')".to_string(),
                ));
            }
            let knowledge = self.knowledge(i, &a)?;
            let speed_mps = self.positive(&key("speed_mps"), a.speed_mps.unwrap_or(1.0))?;
            let (straight_ns, diagonal_ns) = self.steps(i, cell_size_m, speed_mps)?;
            actors.push(ActorConfig {
                start,
                speed_mps,
                planner: a.planner.unwrap_or(PlannerKind::Paper),
                corner_cutting: a.corner_cutting.unwrap_or(false),
                straight_ns,
                diagonal_ns,
                rotation_ns_per_45deg: self.seconds(
                    &key("rotation_s_per_45deg"),
                    a.rotation_s_per_45deg.unwrap_or(0.0),
                    true,
                )?,
                extinguish_ns_per_cell: self.seconds(
                    &key("extinguish_s_per_cell"),
                    a.extinguish_s_per_cell.unwrap_or(30.0),
                    true,
                )?,
                return_home: a.return_home.unwrap_or(true),
                water_cells: a
                    .water_cells
                    .map(|w| self.whole(&key("water_cells"), w, 1, i64::from(u32::MAX)))
                    .transpose()?
                    .map(|w| w as u32),
                refill_ns: match (a.refill_s, a.water_cells) {
                    (None, _) => 0,
                    (Some(_), None) => {
                        return Err(self.err(
                            &key("refill_s"),
                            format!("key 'actors.{i}.refill_s' needs actors.{i}.water_cells (without it the water never runs out)"),
                            None,
                        ))
                    }
                    (Some(v), Some(_)) => self.seconds(&key("refill_s"), v, true)?,
                },
                breaks_down_at_ns: a
                    .breaks_down_at_s
                    .map(|v| self.seconds(&key("breaks_down_at_s"), v, true))
                    .transpose()?,
                avoid_burning: a.avoid_burning.unwrap_or(false),
                knowledge,
            });
        }
        Ok(actors)
    }

    /// Actor `i`'s knowledge: `known_map` and `sense_radius_cells` belong to `sensed` alone.
    fn knowledge(&self, i: usize, a: &RawActor) -> R<Knowledge> {
        let key = |k: &'static str| path!["actors", i, k];
        match a.knowledge.unwrap_or(RawKnowledge::Full) {
            RawKnowledge::Full => {
                for (k, set) in [
                    ("known_map", a.known_map.is_some()),
                    ("sense_radius_cells", a.sense_radius_cells.is_some()),
                ] {
                    if set {
                        return Err(self.err(
                            &key(k),
                            format!("key 'actors.{i}.{k}' needs actors.{i}.knowledge = \"sensed\" (with full knowledge the actor knows the true map)"),
                            None,
                        ));
                    }
                }
                Ok(Knowledge::Full)
            }
            RawKnowledge::Sensed => Ok(Knowledge::Sensed {
                known: a.known_map.unwrap_or(KnownMap::Initial),
                radius: self.whole(
                    &key("sense_radius_cells"),
                    a.sense_radius_cells.unwrap_or(1),
                    0,
                    MAX_SENSE_RADIUS_CELLS,
                )? as u32,
            }),
        }
    }

    /// The rounded times of a straight and a diagonal step of actor `i`; a step longer than
    /// the clock can hold is refused.
    fn steps(&self, i: usize, l: f64, v: f64) -> R<(u64, u64)> {
        let straight = l / v;
        let diagonal = std::f64::consts::SQRT_2 * l / v;
        match (seconds_to_clock(straight), seconds_to_clock(diagonal)) {
            (Some(s), Some(d)) => Ok((s, d)),
            _ => Err(self.err(
                &path!["actors", i, "speed_mps"],
                format!(
                    "actors.{i}.speed_mps = {v} with grid.cell_size_m = {l} makes one diagonal step take {diagonal:.3e} s"
                ),
                format!("a step the clock can hold: at most {CLOCK_MAX_SECONDS:.3e} s"),
            )),
        }
    }
}

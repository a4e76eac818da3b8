//! The fields a sweep generates per run from its seed: obstacle fields, a random ignition,
//! and cells that become blocked over the run.

use super::*;

impl Sweep {
    /// Draws a run's generated fields (obstacles, fire) from its seed into its point's scenario.
    pub fn generate(&self, mut scn: Scenario, run: &RunSpec) -> Result<Scenario, ConfigError> {
        let generated: BTreeMap<&str, &Value> = self.points[run.point]
            .iter()
            .filter(|(k, _)| GENERATED.contains(&k.as_str()))
            .map(|(k, v)| (k.as_str(), v))
            .collect();
        scn.seed = run.seed;
        let streams = Streams::new(run.seed);
        if let Some(v) = generated.get("fire.random_ignition") {
            match v.as_bool() {
                Some(true) => {
                    // Only a cell that can burn: free, holding fuel (drawn from this seed as
                    // the run will draw it), and no actor's start.
                    let fuel = wsan_world::fuel(&scn, run.seed);
                    let can_burn: Vec<Cell> = (0..scn.grid.len())
                        .filter(|i| fuel[*i])
                        .map(|i| scn.grid.cell(i))
                        .filter(|c| !scn.actors.iter().any(|a| a.start == *c))
                        .collect();
                    if can_burn.is_empty() {
                        return Err(self.axis_err(
                            "fire.random_ignition",
                            Some(v),
                            format!(
                                "no cell can burn with seed {} (every free cell lacks fuel or holds an actor)",
                                run.seed
                            ),
                        ));
                    }
                    let mut d = streams.stream(SWEEP_IGNITION, 0, 0);
                    let cell = can_burn[d.up_to(can_burn.len() as u64 - 1) as usize];
                    scn.fire.ignitions = vec![Ignition { cell, at_ns: 0 }];
                }
                Some(false) => {}
                None => {
                    return Err(self.axis_err(
                        "fire.random_ignition",
                        Some(v),
                        format!("{} is not true or false", shown(v)),
                    ))
                }
            }
        }
        let count = match (
            generated.get("obstacles.count"),
            generated.get("obstacles.density"),
        ) {
            (Some(_), Some(d)) => {
                return Err(self.axis_err(
                    "obstacles.density",
                    Some(d),
                    "cannot be combined with obstacles.count".into(),
                ))
            }
            (Some(c), None) => match c.as_integer() {
                Some(n) if n >= 0 => Some(("obstacles.count", *c, n as usize)),
                _ => {
                    return Err(self.axis_err(
                        "obstacles.count",
                        Some(c),
                        format!("{} is not a whole number of at least 0", shown(c)),
                    ))
                }
            },
            (None, Some(d)) => match d.as_float().or_else(|| d.as_integer().map(|i| i as f64)) {
                Some(x) if (0.0..=1.0).contains(&x) => Some((
                    "obstacles.density",
                    *d,
                    (x * scn.grid.len() as f64).round() as usize,
                )),
                _ => {
                    return Err(self.axis_err(
                        "obstacles.density",
                        Some(d),
                        format!("{} is not a density from 0 to 1", shown(d)),
                    ))
                }
            },
            (None, None) => None,
        };
        if let Some((key, value, n)) = count {
            if !self.keep_obstacles {
                // The drawn obstacles replace the scenario's own; a map's are the map.
                if self.base_has_map() {
                    return Err(self.axis_err(
                        key,
                        Some(value),
                        "the scenario's obstacles come from its grid.map, which drawn obstacles would replace; write keep = [\"obstacles\"] in the sweep to add them to the map's".into(),
                    ));
                }
                for i in 0..scn.grid.len() {
                    let c = scn.grid.cell(i);
                    scn.grid.set_blocked(c, false);
                }
            }
            let mut free = open_cells(&scn);
            if n > free.len() {
                let what = match key {
                    "obstacles.density" => format!(
                        "density {} is {n} obstacles, which do not fit the {} free cells",
                        shown(value),
                        free.len()
                    ),
                    _ => format!("{n} obstacles do not fit the {} free cells", free.len()),
                };
                return Err(self.axis_err(key, Some(value), what));
            }
            // A seeded partial Fisher–Yates shuffle: the first n cells become obstacles.
            let mut d = streams.stream(SWEEP_OBSTACLES, 0, 0);
            for i in 0..n {
                let j = i + d.up_to((free.len() - 1 - i) as u64) as usize;
                free.swap(i, j);
                scn.grid.set_blocked(free[i], true);
            }
        }
        self.generate_changes(&mut scn, &generated, &streams)?;
        Ok(scn)
    }

    /// Whether the base scenario (or an axis) gives the grid a Moving AI map.
    fn base_has_map(&self) -> bool {
        self.base.get("grid").and_then(|g| g.get("map")).is_some()
            || self.axes.iter().any(|a| a.key == "grid.map")
    }

    /// `changes.count` cells, drawn among the free cells where no actor starts and no fire
    /// is lit, become blocked at times drawn in `changes.window_s` (whole nanoseconds,
    /// uniform), replacing the scenario's own changes (added to them with
    /// `keep = ["changes"]`).
    fn generate_changes(
        &self,
        scn: &mut Scenario,
        generated: &BTreeMap<&str, &Value>,
        streams: &Streams,
    ) -> Result<(), ConfigError> {
        let (count, window) = match (
            generated.get("changes.count"),
            generated.get("changes.window_s"),
        ) {
            (None, None) => return Ok(()),
            (None, Some(w)) => {
                return Err(self.axis_err(
                    "changes.window_s",
                    Some(w),
                    "needs changes.count (how many cells change)".into(),
                ))
            }
            (Some(c), w) => (c, w),
        };
        let n = match count.as_integer() {
            Some(n) if (0..=wsan_model::scenario::MAX_CHANGES as i64).contains(&n) => n as usize,
            _ => {
                return Err(self.axis_err(
                    "changes.count",
                    Some(count),
                    format!(
                        "{} is not a whole number from 0 to {}",
                        shown(count),
                        wsan_model::scenario::MAX_CHANGES
                    ),
                ))
            }
        };
        if !self.keep_changes {
            scn.changes.clear();
        }
        if n == 0 {
            return Ok(());
        }
        let Some(w) = window else {
            return Err(self.axis_err(
                "changes.count",
                Some(count),
                "needs changes.window_s = [from, to] (when the cells change, seconds)".into(),
            ));
        };
        let secs = |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        let (from, to) = match w.as_array().map(|a| a.iter().map(secs).collect::<Vec<_>>()) {
            Some(v) if v.len() == 2 => match (v[0], v[1]) {
                (Some(a), Some(b)) => (a, b),
                _ => (f64::NAN, f64::NAN),
            },
            _ => (f64::NAN, f64::NAN),
        };
        let clock = |x: f64| wsan_model::time::seconds_to_clock(x).filter(|_| x >= 0.0);
        let (Some(from_ns), Some(to_ns)) = (clock(from), clock(to)) else {
            return Err(self.axis_err(
                "changes.window_s",
                Some(w),
                format!(
                    "{} is not a window [from, to] of seconds from 0 the clock holds",
                    shown(w)
                ),
            ));
        };
        if to_ns < from_ns {
            return Err(self.axis_err(
                "changes.window_s",
                Some(w),
                format!("{} ends before it begins", shown(w)),
            ));
        }
        let mut free = open_cells(scn);
        if n > free.len() {
            return Err(self.axis_err(
                "changes.count",
                Some(count),
                format!("{n} changing cells do not fit ({} free cells)", free.len()),
            ));
        }
        let mut d = streams.stream(SWEEP_CHANGES, 0, 0);
        let mut t = streams.stream(SWEEP_CHANGES, 1, 0);
        for i in 0..n {
            let j = i + d.up_to((free.len() - 1 - i) as u64) as usize;
            free.swap(i, j);
            scn.changes.push(wsan_model::GridChange {
                cell: free[i],
                at_ns: from_ns + t.up_to(to_ns - from_ns),
                blocked: true,
            });
        }
        scn.changes.sort_by_key(|c| c.at_ns);
        Ok(())
    }
}

/// The free cells where no actor starts and no fire is lit, row-major: where generated
/// obstacles and changes may go.
fn open_cells(scn: &Scenario) -> Vec<Cell> {
    let keep: Vec<Cell> = scn
        .actors
        .iter()
        .map(|a| a.start)
        .chain(scn.fire.ignitions.iter().map(|i| i.cell))
        .collect();
    (0..scn.grid.len())
        .map(|i| scn.grid.cell(i))
        .filter(|c| scn.grid.is_free(*c) && !keep.contains(c))
        .collect()
}

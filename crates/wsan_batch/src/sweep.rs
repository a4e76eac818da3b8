//! Sweep files: a base scenario, axes over any scenario key by its dotted path, generated
//! obstacle fields and ignitions, and seeds. Their cartesian product is the run list.
//!
//! ```toml
//! scenario = "../paper-20x20.toml"        # relative to the sweep file
//! seeds = 100                             # seeds 1..=100, or a list [3, 7, 11]
//! [axes]
//! "actors.0.planner" = ["paper", "astar"]
//! "radio.loss" = { from = 0.0, to = 0.2, step = 0.05 }
//! "obstacles.count" = [9]                 # generated: 9 random single-cell obstacles per seed
//! "fire.random_ignition" = [true]         # generated: one ignition on a random cell that can burn
//! "changes.count" = [0, 10]               # generated: 10 cells that become blocked per seed,
//! "changes.window_s" = [[20.0, 200.0]]    #   at times drawn in this window
//! ```
//!
//! Order: axes in the alphabetical order of their keys, the first varying slowest; seeds
//! innermost. Run `i` of that list has index `i` everywhere (files, CSV, shards). The run
//! list is never built: run `i` is axis point `i / seeds` with seed `seeds[i % seeds]`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use toml::Value;
use wsan_model::error::{dotted, line_col, locate, toml_error, undotted, Seg};
use wsan_model::path;
use wsan_model::scenario::LoadFile;
use wsan_model::text::{excerpt, oneline};
use wsan_model::{Cell, ConfigError, Ignition, Scenario};
use wsan_world::rng::{Purpose, Streams};

/// Keys that are not scenario keys but generated per run from its seed.
pub const GENERATED: [&str; 5] = [
    "obstacles.count",
    "obstacles.density",
    "fire.random_ignition",
    "changes.count",
    "changes.window_s",
];

/// The most axis points (the product of the axes' lengths) a sweep may have.
pub const MAX_POINTS: usize = 100_000;
/// The most runs (points × seeds) a sweep may have.
pub const MAX_RUNS: usize = 1_000_000;
/// The most values one range axis may expand to.
pub const MAX_RANGE_VALUES: usize = 100_000;

/// Draws of generated obstacle fields (see the purpose register in `wsan_world::rng`).
const SWEEP_OBSTACLES: Purpose = Purpose::numbered(7);
/// Draws of generated ignition cells.
const SWEEP_IGNITION: Purpose = Purpose::numbered(8);
/// Draws of generated grid changes (cells, then times).
const SWEEP_CHANGES: Purpose = Purpose::numbered(12);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    scenario: String,
    seeds: Option<Value>,
    axes: Option<toml::Table>,
    keep: Option<Vec<String>>,
}

/// What a generated axis may keep of the base scenario (`keep = [...]`): by default drawn
/// obstacles replace the scenario's own, drawn changes replace its `[[grid.changes]]`.
pub const KEEPS: [&str; 2] = ["obstacles", "changes"];

/// One axis: a key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted key (`radio.loss`, `actors.0.planner`) or a generated key.
    pub key: String,
    /// Its values, in order.
    pub values: Vec<Value>,
}

/// Axis values of one point, in axis order.
pub type Point = Vec<(String, Value)>;

/// A parsed sweep, with everything needed to run it again without the files it came from.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file as given.
    pub file: String,
    /// Its text.
    pub text: String,
    /// The base scenario's path, as written in the sweep.
    pub scenario_path: String,
    /// The base scenario's text.
    pub scenario_text: String,
    /// The files the base scenario names (maps), by the name it gives them, with their text.
    pub files: BTreeMap<String, String>,
    /// The axes, in run-list order.
    pub axes: Vec<Axis>,
    /// The seeds, innermost.
    pub seeds: Vec<u64>,
    points: Vec<Point>,
    base: toml::Table,
    /// Drawn obstacles are added to the scenario's own (`keep = ["obstacles"]`).
    keep_obstacles: bool,
    /// Drawn changes are added to the scenario's own (`keep = ["changes"]`).
    keep_changes: bool,
}

/// One run of the list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSpec {
    /// Its index in the run list.
    pub index: usize,
    /// Its axis point's index.
    pub point: usize,
    /// Its seed.
    pub seed: u64,
}

/// What an output folder keeps of its sweep (`OUT/sweep.json`): enough to parse it again
/// anywhere, so `wsan merge` needs nothing but the folders.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stamp {
    /// The sweep file's name as given.
    pub sweep_file: String,
    /// The sweep's text.
    pub sweep: String,
    /// The base scenario's path as the sweep writes it.
    pub scenario_path: String,
    /// The base scenario's text.
    pub scenario: String,
    /// Files the base scenario names, with their text.
    pub files: BTreeMap<String, String>,
}

fn err(
    file: &str,
    text: &str,
    path: &[Seg],
    what: String,
    expected: Option<String>,
) -> ConfigError {
    let pos = locate(text, path).map(|s| line_col(text, s.start));
    ConfigError {
        pos,
        key: (!path.is_empty()).then(|| dotted(path)),
        expected,
        ..ConfigError::new(file, what)
    }
}

/// The value of an axis as the user wrote it, short.
fn shown(v: &Value) -> String {
    excerpt(&v.to_string(), 40)
}

impl Sweep {
    /// Parses a sweep; `load` reads the base scenario (and the files it names), relative
    /// to the sweep file. Every axis point must make a valid scenario.
    pub fn parse(text: &str, file: &str, load: &mut LoadFile<'_>) -> Result<Sweep, ConfigError> {
        // A sweep must name its scenario: said so, rather than as a key missing from the
        // first table the parser met.
        if let Ok(t) = toml::from_str::<toml::Table>(text) {
            if !t.contains_key("scenario") {
                return Err(ConfigError {
                    key: Some("scenario".into()),
                    expected: Some(
                        "scenario = \"path/to/base.toml\", the base scenario relative to the sweep file"
                            .into(),
                    ),
                    ..ConfigError::new(file, "missing key 'scenario'".to_string())
                });
            }
        }
        let raw: RawSweep = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        let mut keep_obstacles = false;
        let mut keep_changes = false;
        for (i, k) in raw.keep.iter().flatten().enumerate() {
            match k.as_str() {
                "obstacles" => keep_obstacles = true,
                "changes" => keep_changes = true,
                other => {
                    let options: Vec<String> = KEEPS.iter().map(|s| s.to_string()).collect();
                    let mut e = err(
                        file,
                        text,
                        &path!["keep", i],
                        format!("unknown keep \"{}\"", excerpt(other, 40)),
                        Some(format!("one of: {}", KEEPS.join(", "))),
                    );
                    e.hint = wsan_model::error::did_you_mean(other, &options)
                        .map(|b| format!("did you mean \"{b}\"?"));
                    return Err(e);
                }
            }
        }
        let scenario_text = load(&raw.scenario).map_err(|e| {
            err(
                file,
                text,
                &path!["scenario"],
                format!("cannot read scenario '{}': {e}", oneline(&raw.scenario)),
                None,
            )
        })?;
        let base: toml::Table = toml::from_str(&scenario_text)
            .map_err(|e| toml_error(&scenario_text, &raw.scenario, &e))?;
        let seeds = seeds(file, text, raw.seeds)?;
        let mut axes = Vec::new();
        for (key, v) in raw.axes.unwrap_or_default() {
            let at = path!["axes", key.as_str()];
            let values = match v {
                Value::Array(a) if !a.is_empty() => a,
                Value::Table(t) => range(&t).map_err(|m| {
                    err(
                        file,
                        text,
                        &at,
                        format!("invalid range for axis '{}': {m}", oneline(&key)),
                        Some("{ from = A, to = B, step = S } with S > 0".to_string()),
                    )
                })?,
                _ => {
                    return Err(err(
                        file,
                        text,
                        &at,
                        format!("invalid axis '{}'", oneline(&key)),
                        Some("a non-empty list of values or { from, to, step }".to_string()),
                    ))
                }
            };
            axes.push(Axis { key, values });
        }
        let product = axes
            .iter()
            .fold(1u128, |n, a| n.saturating_mul(a.values.len() as u128));
        if product > MAX_POINTS as u128 {
            let lens: Vec<String> = axes.iter().map(|a| a.values.len().to_string()).collect();
            return Err(err(
                file,
                text,
                &path!["axes"],
                format!(
                    "the axes make {} = {product} points, too many to run",
                    lens.join(" x ")
                ),
                Some(format!(
                    "at most {MAX_POINTS} points; split the sweep into several"
                )),
            ));
        }
        let n_points = product as usize;
        if n_points.saturating_mul(seeds.len()) > MAX_RUNS {
            return Err(err(
                file,
                text,
                &path!["seeds"],
                format!(
                    "{n_points} points x {} seeds = {} runs is too many for one sweep",
                    seeds.len(),
                    n_points.saturating_mul(seeds.len())
                ),
                Some(format!(
                    "at most {MAX_RUNS} runs; split the sweep, or use fewer seeds"
                )),
            ));
        }
        // Every file the base scenario names, kept with the sweep.
        let mut files = BTreeMap::new();
        let mut recording = |p: &str| {
            let t = load(p)?;
            files.insert(p.to_string(), t.clone());
            Ok(t)
        };
        let mut sweep = Sweep {
            file: file.to_string(),
            text: text.to_string(),
            scenario_path: raw.scenario,
            scenario_text,
            files: BTreeMap::new(),
            points: cartesian(&axes),
            axes,
            seeds,
            base,
            keep_obstacles,
            keep_changes,
        };
        for i in 0..sweep.points.len() {
            let run = RunSpec {
                index: i * sweep.seeds.len(),
                point: i,
                seed: sweep.seeds[0],
            };
            sweep.scenario_for(&run, &mut recording)?;
        }
        sweep.files = files;
        Ok(sweep)
    }

    /// The JSON Schema (2020-12) of sweep files.
    pub fn json_schema() -> serde_json::Value {
        serde_json::json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "wsan sweep",
            "description": "A base scenario, axes over its keys by dotted path, and seeds: their cartesian product is the run list (axes in key order, the first slowest, seeds innermost).",
            "type": "object",
            "additionalProperties": false,
            "required": ["scenario"],
            "properties": {
                "scenario": {
                    "description": "The base scenario file, relative to the sweep file.",
                    "type": "string"
                },
                "seeds": {
                    "description": "A count N (seeds 1 to N) or a list of seeds. Default: seed 1.",
                    "oneOf": [
                        {"type": "integer", "minimum": 1, "maximum": MAX_RUNS},
                        {"type": "array", "minItems": 1, "items": {"type": "integer", "minimum": 0}}
                    ]
                },
                "keep": {
                    "description": "What generated axes keep of the base scenario: by default drawn obstacles (obstacles.count, obstacles.density) replace the scenario's own and drawn changes (changes.count) replace its [[grid.changes]]; \"obstacles\" and \"changes\" add them instead.",
                    "type": "array",
                    "uniqueItems": true,
                    "items": {"enum": KEEPS}
                },
                "axes": {
                    "description": "Each key a dotted scenario key (radio.loss, actors.0.planner), a generated one drawn per seed (obstacles.count, obstacles.density, fire.random_ignition, changes.count, changes.window_s) or fleet.size (keep the first N actors); each value a non-empty list of values or a range { from, to, step }. See docs/sweep.md.",
                    "type": "object",
                    "additionalProperties": {
                        "oneOf": [
                            {"type": "array", "minItems": 1},
                            {
                                "type": "object",
                                "additionalProperties": false,
                                "required": ["from", "to", "step"],
                                "properties": {
                                    "from": {"type": "number"},
                                    "to": {"type": "number"},
                                    "step": {"type": "number", "exclusiveMinimum": 0}
                                }
                            }
                        ]
                    }
                }
            }
        })
    }

    /// What an output folder keeps of the sweep.
    pub fn stamp(&self) -> Stamp {
        Stamp {
            sweep_file: self.file.clone(),
            sweep: self.text.clone(),
            scenario_path: self.scenario_path.clone(),
            scenario: self.scenario_text.clone(),
            files: self.files.clone(),
        }
    }

    /// The sweep an output folder's stamp describes, parsed again from it alone.
    pub fn from_stamp(s: &Stamp) -> Result<Sweep, ConfigError> {
        let mut load = |p: &str| {
            if p == s.scenario_path {
                Ok(s.scenario.clone())
            } else {
                s.files.get(p).cloned().ok_or_else(|| {
                    format!("the folder's sweep.json does not hold '{}'", oneline(p))
                })
            }
        };
        Sweep::parse(&s.sweep, &s.sweep_file, &mut load)
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.points.len() * self.seeds.len()
    }

    /// Whether the run list is empty (never: a sweep has at least one point and one seed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Run `index` of the list.
    pub fn run(&self, index: usize) -> RunSpec {
        let n = self.seeds.len();
        RunSpec {
            index,
            point: index / n,
            seed: self.seeds[index % n],
        }
    }

    /// Every run, in order.
    pub fn runs(&self) -> impl Iterator<Item = RunSpec> + '_ {
        (0..self.len()).map(|i| self.run(i))
    }

    /// The axis values of point `i`.
    pub fn point(&self, i: usize) -> &[(String, Value)] {
        &self.points[i]
    }

    /// The scenario of one run: the base with the run's axis values, then its generated fields.
    pub fn scenario_for(
        &self,
        run: &RunSpec,
        load: &mut LoadFile<'_>,
    ) -> Result<Scenario, ConfigError> {
        let scn = self.point_scenario(run.point, load)?;
        self.generate(scn, run)
    }

    /// A loader that reads the files the base scenario names from the sweep itself.
    pub fn loader(&self) -> impl FnMut(&str) -> Result<String, String> + '_ {
        |p: &str| {
            self.files
                .get(p)
                .cloned()
                .ok_or_else(|| format!("'{}' is not among the sweep's files", oneline(p)))
        }
    }

    /// The scenario of axis point `point`, before anything is drawn from a seed: the same
    /// for every seed of the point, so a batch builds it once.
    pub fn point_scenario(
        &self,
        point: usize,
        load: &mut LoadFile<'_>,
    ) -> Result<Scenario, ConfigError> {
        let values = &self.points[point];
        let mut doc = Value::Table(self.base.clone());
        for (key, v) in values {
            if GENERATED.contains(&key.as_str()) {
                continue;
            }
            apply(&mut doc, key, v.clone()).map_err(|m| self.axis_err(key, Some(v), m))?;
        }
        // An axis that sets an actor `fleet.size` drops would change nothing.
        if let Some(n) = values
            .iter()
            .find(|(k, _)| k == FLEET_SIZE)
            .and_then(|(_, v)| v.as_integer())
        {
            for (key, v) in values {
                let actor = match undotted(key).as_slice() {
                    [Seg::Key(a), Seg::Index(i), ..] if a == "actors" => Some(*i),
                    _ => None,
                };
                if let Some(i) = actor.filter(|&i| i as i64 >= n) {
                    return Err(self.axis_err(
                        key,
                        Some(v),
                        format!("it sets actor {i}, which fleet.size = {n} leaves out (fleet.size keeps the first {n}), so it would change nothing; give fleet sizes that keep actor {i} their own sweep"),
                    ));
                }
            }
        }
        let text = toml::to_string(&doc).map_err(|e| self.axis_err("", None, e.to_string()))?;
        Scenario::from_toml_str_with(&text, &self.scenario_path, load)
            .map_err(|e| self.point_error(values, e, load))
    }

    /// A point's scenario failed: blame the axis whose key the error names, located in the
    /// sweep file, or the base scenario if it is invalid on its own.
    fn point_error(
        &self,
        values: &[(String, Value)],
        e: ConfigError,
        load: &mut LoadFile<'_>,
    ) -> ConfigError {
        let key = e.key.clone().unwrap_or_default();
        let matches = |axis: &str| {
            !key.is_empty()
                && (axis == key
                    || key.starts_with(&format!("{axis}."))
                    || axis.starts_with(&format!("{key}.")))
        };
        if let Some((axis, v)) = values.iter().find(|(a, _)| matches(a)) {
            // A key that is no scenario key may be a generated one mistyped.
            let generated: Vec<String> = GENERATED
                .iter()
                .chain(std::iter::once(&FLEET_SIZE))
                .map(|k| k.to_string())
                .collect();
            let near_generated = e
                .what
                .starts_with("unknown key")
                .then(|| wsan_model::error::did_you_mean(axis, &generated))
                .flatten();
            let at = self
                .axes
                .iter()
                .find(|a| a.key == *axis)
                .and_then(|a| a.values.iter().position(|x| x == v))
                .map_or(path!["axes", axis.as_str()].to_vec(), |i| {
                    path!["axes", axis.as_str(), i].to_vec()
                });
            let mut out = err(
                &self.file,
                &self.text,
                &at,
                format!("{} (from axis '{}' = {})", e.what, oneline(axis), shown(v)),
                e.expected,
            );
            out.hint = match near_generated {
                Some(g) => Some(format!("did you mean the generated axis '{g}'?")),
                None => e.hint,
            };
            out.key = Some(axis.clone());
            return out;
        }
        if let Err(base) =
            Scenario::from_toml_str_with(&self.scenario_text, &self.scenario_path, load)
        {
            return base;
        }
        let keys: Vec<&str> = values.iter().map(|(k, _)| k.as_str()).collect();
        ConfigError {
            what: format!(
                "axes {} make an invalid scenario: {}",
                keys.join(", "),
                e.what
            ),
            expected: e.expected,
            hint: e.hint,
            key: e.key,
            ..ConfigError::new(&self.file, "")
        }
    }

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

    /// An error about axis `key` (at its value `v` when given), located in the sweep file.
    fn axis_err(&self, key: &str, v: Option<&Value>, what: String) -> ConfigError {
        let at = self
            .axes
            .iter()
            .find(|a| a.key == key)
            .and_then(|a| v.and_then(|v| a.values.iter().position(|x| x == v)))
            .map_or(path!["axes", key].to_vec(), |i| {
                path!["axes", key, i].to_vec()
            });
        let mut e = err(
            &self.file,
            &self.text,
            &at,
            format!("invalid axis '{}': {what}", oneline(key)),
            None,
        );
        e.key = Some(key.to_string());
        e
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

fn seeds(file: &str, text: &str, raw: Option<Value>) -> Result<Vec<u64>, ConfigError> {
    const MAX_SEEDS: i64 = MAX_RUNS as i64;
    match raw {
        None => Ok(vec![1]),
        Some(Value::Integer(n)) if (1..=MAX_SEEDS).contains(&n) => Ok((1..=n as u64).collect()),
        Some(Value::Array(a)) if !a.is_empty() && a.len() <= MAX_RUNS => {
            let mut v = Vec::with_capacity(a.len());
            for (i, s) in a.iter().enumerate() {
                match s.as_integer() {
                    Some(n) if n >= 0 => v.push(n as u64),
                    _ => {
                        return Err(err(
                            file,
                            text,
                            &path!["seeds", i],
                            format!("invalid seed {}", shown(s)),
                            Some("a whole number of at least 0".to_string()),
                        ))
                    }
                }
            }
            Ok(v)
        }
        Some(other) => Err(err(
            file,
            text,
            &path!["seeds"],
            format!("invalid value {} for 'seeds'", shown(&other)),
            Some(format!(
                "a count from 1 to {MAX_SEEDS} or a non-empty list of seeds"
            )),
        )),
    }
}

/// Every combination of the axes' values, the first axis varying slowest.
fn cartesian(axes: &[Axis]) -> Vec<Point> {
    let mut points: Vec<Point> = vec![Vec::new()];
    for a in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                a.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((a.key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    points
}

fn range(t: &toml::Table) -> Result<Vec<Value>, String> {
    let num = |k: &str| -> Result<f64, String> {
        match t.get(k) {
            Some(Value::Float(f)) => Ok(*f),
            Some(Value::Integer(i)) => Ok(*i as f64),
            Some(v) => Err(format!("'{k}' = {} is not a number", shown(v))),
            None => Err(format!("missing '{k}'")),
        }
    };
    if let Some(k) = t
        .keys()
        .find(|k| !["from", "to", "step"].contains(&k.as_str()))
    {
        return Err(format!("unknown key '{}'", excerpt(k, 40)));
    }
    let (from, to, step) = (num("from")?, num("to")?, num("step")?);
    if !(step > 0.0 && from.is_finite() && to.is_finite() && to >= from) {
        return Err("needs from <= to and step > 0".into());
    }
    let n = ((to - from) / step + 1e-9).floor();
    if n.is_nan() || n >= MAX_RANGE_VALUES as f64 {
        return Err(format!(
            "{n:.0} values is too many (at most {MAX_RANGE_VALUES})"
        ));
    }
    let n = n as usize + 1;
    let ints = t.values().all(Value::is_integer);
    Ok((0..n)
        .map(|i| {
            let x = from + step * i as f64;
            if ints {
                Value::Integer(x.round() as i64)
            } else {
                Value::Float((x * 1e9).round() / 1e9)
            }
        })
        .collect())
}

/// An axis key that is not a scenario key but says how to cut the scenario: `fleet.size = N`
/// keeps the first N of the scenario's `[[actors]]`.
pub const FLEET_SIZE: &str = "fleet.size";

/// Applies one axis value to a scenario document: [`FLEET_SIZE`] cuts its actors, any other
/// key is [`set`].
pub(crate) fn apply(doc: &mut Value, key: &str, v: Value) -> Result<(), String> {
    if key != FLEET_SIZE {
        return set(doc, key, v);
    }
    let listed = match doc.get("actors") {
        Some(Value::Array(a)) => a.len(),
        // Without `[[actors]]` a scenario has one actor, with the defaults.
        None => 1,
        Some(_) => return Err("the scenario's 'actors' is not a list of tables".into()),
    };
    let n = match v.as_integer() {
        Some(n) if n >= 1 && n as usize <= listed => n as usize,
        _ => {
            return Err(format!(
                "{} is not a fleet size from 1 to the {listed} actor(s) the scenario lists (fleet.size keeps the first N)",
                shown(&v)
            ))
        }
    };
    if let Some(Value::Array(a)) = doc.get_mut("actors") {
        a.truncate(n);
    }
    Ok(())
}

/// Sets `key` (dotted; numbers index arrays) in a TOML document, creating tables as needed.
pub(crate) fn set(doc: &mut Value, key: &str, v: Value) -> Result<(), String> {
    let parts = undotted(key);
    let mut cur = doc;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match (cur, part) {
            (Value::Table(t), Seg::Key(k)) => {
                if last {
                    t.insert(k.clone(), v);
                    return Ok(());
                }
                t.entry(k.clone()).or_insert_with(|| {
                    if matches!(parts[i + 1], Seg::Index(_)) {
                        Value::Array(vec![Value::Table(toml::Table::new())])
                    } else {
                        Value::Table(toml::Table::new())
                    }
                })
            }
            (Value::Table(t), Seg::Index(n)) => {
                let n = n.to_string();
                if last {
                    t.insert(n, v);
                    return Ok(());
                }
                t.entry(n)
                    .or_insert_with(|| Value::Table(toml::Table::new()))
            }
            (Value::Array(a), Seg::Index(n)) => {
                let len = a.len();
                let item = a
                    .get_mut(*n)
                    .ok_or_else(|| format!("index {n} is past the {len} entries of the list"))?;
                if last {
                    *item = v;
                    return Ok(());
                }
                item
            }
            (Value::Array(_), Seg::Key(k)) => {
                return Err(format!("'{}' is not an index into a list", excerpt(k, 40)))
            }
            (other, seg) => {
                return Err(format!(
                    "'{}' is inside {}, not a table",
                    excerpt(&dotted(std::slice::from_ref(seg)), 40),
                    other.type_str()
                ))
            }
        };
    }
    Ok(())
}

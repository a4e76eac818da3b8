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

mod exclude;
mod generate;
mod keys;
pub(crate) use keys::apply;
use keys::{cartesian, range, seeds};
pub use keys::{FLEET_SIZE, SENSOR_DENSITY};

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
    exclude: Option<Vec<toml::Table>>,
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
        let exclude = exclude::Exclude::parse(raw.exclude.unwrap_or_default(), &axes, file, text)?;
        let points: Vec<Point> = cartesian(&axes)
            .into_iter()
            .filter(|p| !exclude.leaves_out(p))
            .collect();
        if points.is_empty() {
            return Err(err(
                file,
                text,
                &path!["exclude"],
                "exclude leaves out every point of the axes".to_string(),
                Some("entries that leave some point to run".to_string()),
            ));
        }
        let n_points = points.len();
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
            points,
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
            "description": "A base scenario, axes over its keys by dotted path, and seeds: their cartesian product, less the points excluded, is the run list (axes in key order, the first slowest, seeds innermost).",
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
                "exclude": {
                    "description": "Points left out of the axes' product: each entry a table of axis keys, each with one of the axis's values or a list of them; a point with one of an entry's values on every key it names is not run.",
                    "type": "array",
                    "items": {
                        "type": "object",
                        "minProperties": 1,
                        "additionalProperties": {
                            "oneOf": [
                                {"type": "array", "minItems": 1},
                                {"type": "string"},
                                {"type": "number"},
                                {"type": "boolean"}
                            ]
                        }
                    }
                },
                "axes": {
                    "description": "Each key a dotted scenario key (radio.loss, actors.0.planner), a generated one drawn per seed (obstacles.count, obstacles.density, fire.random_ignition, changes.count, changes.window_s), fleet.size (keep the first N actors) or sensors.per_km2 (the deployment's density); each value a non-empty list of values or a range { from, to, step }. See docs/sweep.md.",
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
            if GENERATED.contains(&key.as_str()) || key == SENSOR_DENSITY {
                continue;
            }
            apply(&mut doc, key, v.clone()).map_err(|m| self.axis_err(key, Some(v), m))?;
        }
        // The density last, on the deployment and grid the other axes left.
        if let Some((key, v)) = values.iter().find(|(k, _)| k == SENSOR_DENSITY) {
            let (bare, name) = keys::without_deployment(&doc);
            let text =
                toml::to_string(&bare).map_err(|e| self.axis_err("", None, e.to_string()))?;
            let grid = Scenario::from_toml_str_with(&text, &self.scenario_path, load)
                .map_err(|e| self.point_error(values, e, load))?;
            let dims = (grid.grid.rows(), grid.grid.cols(), grid.cell_size_m);
            keys::set_density(&mut doc, &name, v, dims)
                .map_err(|m| self.axis_err(key, Some(v), m))?;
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
                .chain([&FLEET_SIZE, &SENSOR_DENSITY])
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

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
//! "fire.random_ignition" = [true]         # generated: one ignition on a random free cell
//! ```
//!
//! Order: axes in the alphabetical order of their keys, the first varying slowest; seeds
//! innermost. Run `i` of that list has index `i` everywhere (files, CSV, shards).

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Value;
use wsan_kernel::rng::{Purpose, Streams};
use wsan_model::error::{line_col, locate, Seg};
use wsan_model::scenario::{toml_error, LoadFile};
use wsan_model::{Cell, ConfigError, Ignition, Scenario};

/// Keys that are not scenario keys but generated per run from its seed.
pub const GENERATED: [&str; 3] = [
    "obstacles.count",
    "obstacles.density",
    "fire.random_ignition",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    scenario: String,
    seeds: Option<Value>,
    axes: Option<toml::Table>,
}

/// One axis: a key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted key (`radio.loss`, `actors.0.planner`) or a generated key.
    pub key: String,
    /// Its values, in order.
    pub values: Vec<Value>,
}

/// A parsed sweep.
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
    /// The axes, in run-list order.
    pub axes: Vec<Axis>,
    /// The seeds, innermost.
    pub seeds: Vec<u64>,
    base: toml::Table,
}

/// One run of the list.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Its index in the run list.
    pub index: usize,
    /// The axis values, in axis order.
    pub point: Vec<(String, Value)>,
    /// Its seed.
    pub seed: u64,
}

fn err(
    file: &str,
    text: &str,
    path: &[Seg],
    what: String,
    expected: impl Into<Option<String>>,
) -> ConfigError {
    let pos = locate(text, path).map(|s| line_col(text, s.start));
    ConfigError {
        file: file.to_string(),
        pos,
        what,
        expected: expected.into(),
        hint: None,
    }
}

fn leak(s: &str) -> &'static str {
    // Key paths in errors need 'static segments; sweeps have a handful of keys.
    Box::leak(s.to_string().into_boxed_str())
}

impl Sweep {
    /// Parses a sweep; `load` reads the base scenario (and the files it names), relative
    /// to the sweep file.
    pub fn parse(text: &str, file: &str, load: &mut LoadFile<'_>) -> Result<Sweep, ConfigError> {
        let raw: RawSweep = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        let scenario_text = load(&raw.scenario).map_err(|e| {
            err(
                file,
                text,
                &[Seg::Key("scenario")],
                format!("cannot read scenario '{}': {e}", raw.scenario),
                None,
            )
        })?;
        let base: toml::Table = toml::from_str(&scenario_text)
            .map_err(|e| toml_error(&scenario_text, &raw.scenario, &e))?;
        let seeds = match raw.seeds {
            None => vec![1],
            Some(Value::Integer(n)) if (1..=10_000_000).contains(&n) => (1..=n as u64).collect(),
            Some(Value::Array(a)) if !a.is_empty() => {
                let mut v = Vec::new();
                for (i, s) in a.iter().enumerate() {
                    match s.as_integer() {
                        Some(n) if n >= 0 => v.push(n as u64),
                        _ => {
                            return Err(err(
                                file,
                                text,
                                &[Seg::Key("seeds"), Seg::Index(i)],
                                format!("invalid seed {s}"),
                                "a whole number of at least 0".to_string(),
                            ))
                        }
                    }
                }
                v
            }
            Some(other) => {
                return Err(err(
                    file,
                    text,
                    &[Seg::Key("seeds")],
                    format!("invalid value {other} for 'seeds'"),
                    "a count from 1 to 10000000 or a non-empty list of seeds".to_string(),
                ))
            }
        };
        let mut axes = Vec::new();
        for (key, v) in raw.axes.unwrap_or_default() {
            let at = [Seg::Key("axes"), Seg::Key(leak(&key))];
            let values = match v {
                Value::Array(a) if !a.is_empty() => a,
                Value::Table(t) => range(&t).map_err(|m| {
                    err(
                        file,
                        text,
                        &at,
                        format!("invalid range for axis '{key}': {m}"),
                        "{ from = A, to = B, step = S } with S > 0".to_string(),
                    )
                })?,
                _ => {
                    return Err(err(
                        file,
                        text,
                        &at,
                        format!("invalid axis '{key}'"),
                        "a non-empty list of values or { from, to, step }".to_string(),
                    ))
                }
            };
            axes.push(Axis { key, values });
        }
        let sweep = Sweep {
            file: file.to_string(),
            text: text.to_string(),
            scenario_path: raw.scenario,
            scenario_text,
            axes,
            seeds,
            base,
        };
        // Every point must make a valid scenario before any run starts.
        for run in sweep.points() {
            sweep.scenario_for(&run, load)?;
        }
        Ok(sweep)
    }

    /// The run list.
    pub fn runs(&self) -> Vec<RunSpec> {
        let mut out = Vec::new();
        for point in self.points() {
            for &seed in &self.seeds {
                out.push(RunSpec {
                    index: out.len(),
                    point: point.point.clone(),
                    seed,
                });
            }
        }
        out
    }

    /// One run per axis point (seed = the first seed).
    fn points(&self) -> Vec<RunSpec> {
        let mut points: Vec<Vec<(String, Value)>> = vec![Vec::new()];
        for a in &self.axes {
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
            .into_iter()
            .enumerate()
            .map(|(index, point)| RunSpec {
                index,
                point,
                seed: self.seeds[0],
            })
            .collect()
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.points().len() * self.seeds.len()
    }

    /// Whether the run list is empty (never: a sweep has at least one point and one seed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scenario of one run: the base with the run's axis values, then its generated fields.
    pub fn scenario_for(
        &self,
        run: &RunSpec,
        load: &mut LoadFile<'_>,
    ) -> Result<Scenario, ConfigError> {
        let scn = self.point_scenario(run, load)?;
        self.generate(scn, run)
    }

    /// The scenario of a run's axis point, before anything is drawn from its seed: the same
    /// for every seed of the point, so a batch builds it once.
    pub fn point_scenario(
        &self,
        run: &RunSpec,
        load: &mut LoadFile<'_>,
    ) -> Result<Scenario, ConfigError> {
        let mut doc = Value::Table(self.base.clone());
        for (key, v) in &run.point {
            if GENERATED.contains(&key.as_str()) {
                continue;
            }
            set(&mut doc, key, v.clone()).map_err(|m| self.axis_err(key, m))?;
        }
        let text =
            toml::to_string(&doc).map_err(|e| self.axis_err(&run.point[0].0, e.to_string()))?;
        let scn = Scenario::from_toml_str_with(&text, &self.scenario_path, load).map_err(|e| {
            let keys: Vec<&str> = run.point.iter().map(|(k, _)| k.as_str()).collect();
            ConfigError {
                file: self.file.clone(),
                pos: None,
                what: format!(
                    "axes {} make an invalid scenario: {}",
                    keys.join(", "),
                    e.what
                ),
                expected: e.expected,
                hint: e.hint,
            }
        })?;
        Ok(scn)
    }

    /// Draws a run's generated fields (obstacles, fire) from its seed into its point's scenario.
    pub fn generate(&self, mut scn: Scenario, run: &RunSpec) -> Result<Scenario, ConfigError> {
        let generated: BTreeMap<&str, Value> = run
            .point
            .iter()
            .filter(|(k, _)| GENERATED.contains(&k.as_str()))
            .map(|(k, v)| (k.as_str(), v.clone()))
            .collect();
        scn.seed = run.seed;
        let streams = Streams::new(run.seed);
        if generated
            .get("fire.random_ignition")
            .and_then(Value::as_bool)
            == Some(true)
        {
            let mut d = streams.stream(Purpose::SweepIgnition, 0, 0);
            let free: Vec<Cell> = (0..scn.grid.len())
                .map(|i| scn.grid.cell(i))
                .filter(|c| scn.grid.is_free(*c) && !scn.actors.iter().any(|a| a.start == *c))
                .collect();
            if let Some(&cell) = free.get(d.up_to(free.len().saturating_sub(1) as u64) as usize) {
                scn.fire.ignitions = vec![Ignition { cell, at_ns: 0 }];
            }
        } else if let Some(v) = generated.get("fire.random_ignition") {
            if v.as_bool().is_none() {
                return Err(
                    self.axis_err("fire.random_ignition", format!("{v} is not true or false"))
                );
            }
        }
        let count = match (
            generated.get("obstacles.count"),
            generated.get("obstacles.density"),
        ) {
            (Some(_), Some(_)) => {
                return Err(self.axis_err(
                    "obstacles.density",
                    "cannot be combined with obstacles.count".into(),
                ))
            }
            (Some(c), None) => match c.as_integer() {
                Some(n) if n >= 0 => Some(n as usize),
                _ => {
                    return Err(self.axis_err(
                        "obstacles.count",
                        format!("{c} is not a whole number of at least 0"),
                    ))
                }
            },
            (None, Some(d)) => match d.as_float().or_else(|| d.as_integer().map(|i| i as f64)) {
                Some(x) if (0.0..=1.0).contains(&x) => {
                    Some((x * scn.grid.len() as f64).round() as usize)
                }
                _ => {
                    return Err(self.axis_err(
                        "obstacles.density",
                        format!("{d} is not a density from 0 to 1"),
                    ))
                }
            },
            (None, None) => None,
        };
        if let Some(n) = count {
            let keep: Vec<Cell> = scn
                .actors
                .iter()
                .map(|a| a.start)
                .chain(scn.fire.ignitions.iter().map(|i| i.cell))
                .collect();
            let mut free: Vec<Cell> = (0..scn.grid.len())
                .map(|i| scn.grid.cell(i))
                .filter(|c| scn.grid.is_free(*c) && !keep.contains(c))
                .collect();
            if n > free.len() {
                return Err(self.axis_err(
                    "obstacles.count",
                    format!("{n} obstacles do not fit ({} free cells)", free.len()),
                ));
            }
            // A seeded partial Fisher–Yates shuffle: the first n cells become obstacles.
            let mut d = streams.stream(Purpose::SweepObstacles, 0, 0);
            for i in 0..n {
                let j = i + d.up_to((free.len() - 1 - i) as u64) as usize;
                free.swap(i, j);
                scn.grid.set_blocked(free[i], true);
            }
        }
        Ok(scn)
    }

    fn axis_err(&self, key: &str, what: String) -> ConfigError {
        err(
            &self.file,
            &self.text,
            &[Seg::Key("axes"), Seg::Key(leak(key))],
            format!("invalid axis '{key}': {what}"),
            None,
        )
    }
}

fn range(t: &toml::Table) -> Result<Vec<Value>, String> {
    let num = |k: &str| -> Result<f64, String> {
        match t.get(k) {
            Some(Value::Float(f)) => Ok(*f),
            Some(Value::Integer(i)) => Ok(*i as f64),
            Some(v) => Err(format!("'{k}' = {v} is not a number")),
            None => Err(format!("missing '{k}'")),
        }
    };
    if let Some(k) = t
        .keys()
        .find(|k| !["from", "to", "step"].contains(&k.as_str()))
    {
        return Err(format!("unknown key '{k}'"));
    }
    let (from, to, step) = (num("from")?, num("to")?, num("step")?);
    if !(step > 0.0 && from.is_finite() && to.is_finite() && to >= from) {
        return Err("needs from <= to and step > 0".into());
    }
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > 100_000 {
        return Err(format!("{n} values is too many (at most 100000)"));
    }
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

/// Sets `key` (dotted; numbers index arrays) in a TOML document, creating tables as needed.
pub(crate) fn set(doc: &mut Value, key: &str, v: Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = doc;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            Value::Table(t) => {
                if last {
                    t.insert((*part).to_string(), v);
                    return Ok(());
                }
                t.entry((*part).to_string()).or_insert_with(|| {
                    if parts[i + 1].parse::<usize>().is_ok() {
                        Value::Array(vec![Value::Table(toml::Table::new())])
                    } else {
                        Value::Table(toml::Table::new())
                    }
                })
            }
            Value::Array(a) => {
                let n: usize = part
                    .parse()
                    .map_err(|_| format!("'{part}' is not an index into a list"))?;
                let len = a.len();
                let item = a
                    .get_mut(n)
                    .ok_or_else(|| format!("index {n} is past the {len} entries of the list"))?;
                if last {
                    *item = v;
                    return Ok(());
                }
                item
            }
            other => {
                return Err(format!(
                    "'{part}' is inside {}, not a table",
                    other.type_str()
                ))
            }
        };
    }
    Ok(())
}

//! Calls for other front ends (the Python package) that have no command line to go with.
//! Errors are the command line's one line, without its `wsan: error: ` prefix.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use wsan_model::text::oneline;

use crate::{input, Ctx};

/// Runs scenario text as `wsan run --json` runs a file and returns that JSON object:
/// `name` is what messages call the text, the files it names are read relative to
/// `dir`; the budget is the command line's default.
pub fn run_json(
    text: &str,
    name: &str,
    dir: &Path,
    seed: Option<u64>,
    trace: Option<&Path>,
) -> Result<String, String> {
    let mut sink = std::io::sink();
    let stop = AtomicBool::new(false);
    let budget = input::budget(None, None, None).map_err(|e| oneline(&e.to_string()))?;
    let mut ctx = Ctx {
        out: &mut sink,
        budget,
        stop: &stop,
        verbose: false,
    };
    crate::cmd::run::json_from_text(text, name, dir, seed, trace, &mut ctx)
        .map_err(|e| oneline(&e.to_string()))
}

/// A scenario as a front end hands it over: a file, or text of its own.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// The scenario file at this path, read as the command line reads it.
    File(&'a Path),
    /// Scenario text: `name` is what messages call it, the files it names are read
    /// relative to `dir`.
    Text {
        text: &'a str,
        name: &'a str,
        dir: &'a Path,
    },
}

/// A scenario read from its [`Source`], validated: with the text it came from, what a
/// trace records as its origin, and how messages name it.
pub(crate) struct Loaded {
    pub scn: wsan_model::Scenario,
    pub text: String,
    pub origin: String,
    pub what: String,
}

impl Source<'_> {
    /// The scenario, read as the command line reads it and held to `budget`.
    pub(crate) fn load(self, budget: &wsan_model::budget::Budget) -> Result<Loaded, String> {
        let line = |e: input::CliError| oneline(&e.to_string());
        match self {
            Source::File(path) => {
                let (scn, text) = input::load_scenario(path, budget).map_err(line)?;
                Ok(Loaded {
                    scn,
                    text,
                    origin: path.display().to_string(),
                    what: format!("scenario '{}'", input::shown(path)),
                })
            }
            Source::Text { text, name, dir } => Ok(Loaded {
                scn: input::parse_scenario_named(text, name, dir, budget).map_err(line)?,
                text: text.to_string(),
                origin: name.to_string(),
                what: format!("scenario {name}"),
            }),
        }
    }

    /// The scenario, validated, its seed overridden by `seed`.
    fn scenario(self, seed: Option<u64>) -> Result<wsan_model::Scenario, String> {
        let budget = input::budget(None, None, None).map_err(|e| oneline(&e.to_string()))?;
        let mut scn = self.load(&budget)?.scn;
        if let Some(seed) = seed {
            scn.seed = seed;
        }
        Ok(scn)
    }
}

/// What `wsan coverage --json` prints for the scenario, without its line's end.
pub fn coverage_json(source: Source<'_>, seed: Option<u64>) -> Result<String, String> {
    let scn = source.scenario(seed)?;
    let pts = wsan_world::coverage::positions(&scn);
    let c = wsan_world::coverage::coverage(&scn, &pts);
    Ok(crate::cmd::coverage::json_text(&scn, &c))
}

/// Where the scenario's sensors stand, as `wsan coverage --positions` writes them: metres
/// from the domain's top-left corner, x along the columns and y along the rows, in sensor
/// order.
pub fn positions(source: Source<'_>, seed: Option<u64>) -> Result<Vec<(f64, f64)>, String> {
    Ok(wsan_world::coverage::positions(&source.scenario(seed)?))
}

/// A trace error about `path` in the command line's words.
pub fn trace_error(path: &Path, e: wsan_trace::TraceError) -> String {
    oneline(&input::trace_error(path, e).to_string())
}

/// A JSON object as TOML text (a scenario given as data rather than as a file): a JSON
/// `null`, which TOML cannot hold, is refused with the key it is at.
pub fn toml_from_json(json: &str) -> Result<String, String> {
    let value: serde_json::Value =
        serde_json::from_str(json).map_err(|e| format!("not a JSON object: {e}"))?;
    fn find_null(v: &serde_json::Value, at: &str) -> Option<String> {
        match v {
            serde_json::Value::Null => Some(at.to_string()),
            serde_json::Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, x)| find_null(x, &format!("{at}[{i}]"))),
            serde_json::Value::Object(o) => o.iter().find_map(|(k, x)| {
                find_null(
                    x,
                    &if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    },
                )
            }),
            _ => None,
        }
    }
    if !value.is_object() {
        return Err("a scenario must be a table of keys (a dict)".into());
    }
    if let Some(at) = find_null(&value, "") {
        return Err(format!(
            "key '{}' is None, which a scenario cannot hold (leave the key out for its default)",
            oneline(&at)
        ));
    }
    toml::to_string(&value).map_err(|e| oneline(&format!("cannot write it as TOML: {e}")))
}

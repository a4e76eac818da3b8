//! The trace format itself, below everything else in the crate: its version and constants,
//! the topics, the `wsan.run` metadata and the message as a reader hands it on.

use std::collections::BTreeMap;

use wsan_model::Scenario;

/// The trace format version this build writes (and the newest it reads).
pub const FORMAT_VERSION: u32 = 1;

/// Every message's `log_time` is virtual time plus this, so none is 0 (read as "no time").
pub const LOG_TIME_OFFSET_NS: u64 = 1;

/// Target uncompressed chunk size: a crash loses at most about this much.
pub const CHUNK_SIZE: u64 = 256 * 1024;

/// Name of the metadata record that makes a file a wsan trace.
pub const RUN_METADATA: &str = "wsan.run";

/// The MCAP header's profile of a wsan trace.
pub const PROFILE: &str = "wsan";

/// What a trace needs to re-run itself: the exact scenario text and the files it names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunMeta {
    /// The scenario text, byte for byte.
    pub scenario: String,
    /// The scenario file's name (without its folders, so the trace's bytes do not depend on
    /// where it lay or how its path was typed).
    pub scenario_path: String,
    /// The seed of the run.
    pub seed: u64,
    /// Files the scenario names (`grid.map`, the fire's maps and rasters), by the name written
    /// in it.
    pub files: BTreeMap<String, String>,
    /// The wsan version that wrote the trace.
    pub wsan_version: String,
    /// The trace format version.
    pub format_version: u32,
}

impl RunMeta {
    /// The metadata of a run of `scn` (parsed from `text` at `path`, with its seed).
    pub fn new(text: &str, path: &str, scn: &Scenario) -> Self {
        let mut files = BTreeMap::new();
        if let Some(m) = &scn.map {
            files.insert(m.path.clone(), m.text.clone());
        }
        for source in scn.fire.model.sources() {
            files.insert(source.path.clone(), source.text.clone());
        }
        Self {
            scenario: text.to_string(),
            scenario_path: file_name(path),
            seed: scn.seed,
            files,
            wsan_version: env!("CARGO_PKG_VERSION").to_string(),
            format_version: FORMAT_VERSION,
        }
    }

    /// As the `wsan.run` metadata map.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        m.insert("format_version".into(), self.format_version.to_string());
        m.insert("wsan_version".into(), self.wsan_version.clone());
        m.insert("seed".into(), self.seed.to_string());
        m.insert("scenario".into(), self.scenario.clone());
        m.insert("scenario_path".into(), self.scenario_path.clone());
        m.insert("log_time_offset_ns".into(), LOG_TIME_OFFSET_NS.to_string());
        for (name, text) in &self.files {
            m.insert(format!("file:{name}"), text.clone());
        }
        m
    }

    /// Parses the scenario again, its files served from the trace, with the trace's seed.
    pub fn scenario(&self) -> Result<Scenario, wsan_model::ConfigError> {
        let mut load = |p: &str| {
            self.files.get(p).cloned().ok_or_else(|| {
                format!(
                    "'{}' is not stored in the trace",
                    wsan_model::text::oneline(p)
                )
            })
        };
        let mut scn = Scenario::from_toml_str_with(&self.scenario, &self.scenario_path, &mut load)?;
        scn.seed = self.seed;
        Ok(scn)
    }
}

/// The last component of a path as typed (`configs/paper.toml` → `paper.toml`).
pub fn file_name(path: &str) -> String {
    std::path::Path::new(path)
        .file_name()
        .map_or_else(|| path.to_string(), |n| n.to_string_lossy().into_owned())
}

pub use wsan_event::{Topic, TraceMessage};

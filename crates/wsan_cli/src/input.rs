//! Everything the CLI reads from disk, and the errors (with exit codes) it reports.

use std::fmt;
use std::path::Path;

use wsan_model::{Cell, Scenario};

/// A command failure and its exit code: 2 for bad input, 1 for a failed check.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: config, arguments, trace file.
    Input(String),
    /// The command ran but a check failed.
    Check(String),
}

impl CliError {
    pub fn code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Check(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Check(m) => f.write_str(m),
        }
    }
}

/// Reads and validates a trace file, naming it in the error.
pub fn load_trace(path: &Path) -> Result<wsan_trace::Trace, CliError> {
    load_trace_topics(path, |_| true)
}

/// Reads and validates a whole trace file, keeping the messages on topics `keep` accepts.
pub fn load_trace_topics(
    path: &Path,
    keep: impl Fn(wsan_trace::Topic) -> bool,
) -> Result<wsan_trace::Trace, CliError> {
    let bytes = std::fs::read(path).map_err(|e| {
        input(format_args!(
            "cannot read trace '{}': {}",
            path.display(),
            io_reason(&e)
        ))
    })?;
    wsan_trace::read_topics(&bytes, keep)
        .map_err(|e| input(format_args!("{e} in trace '{}'", path.display())))
}

impl std::error::Error for CliError {}

pub fn input(msg: impl fmt::Display) -> CliError {
    CliError::Input(msg.to_string())
}

/// Reads a text file, naming it in the error.
pub fn read_text(path: &Path, what: &str) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| {
        input(format_args!(
            "cannot read {what} '{}': {}",
            path.display(),
            io_reason(&e)
        ))
    })
}

/// Reads a binary file, naming it in the error.
pub fn read_bytes(path: &Path, what: &str) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|e| {
        input(format_args!(
            "cannot read {what} '{}': {}",
            path.display(),
            io_reason(&e)
        ))
    })
}

/// Writes an output file safely: to `path.partial`, synced, then renamed, so an interrupted
/// command never leaves a file that looks complete.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    use std::io::Write as _;
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = std::path::PathBuf::from(partial);
    let fail = |p: &Path, e: std::io::Error| {
        input(format_args!(
            "cannot write '{}': {}",
            p.display(),
            io_reason(&e)
        ))
    };
    let result = (|| {
        let mut f = std::fs::File::create(&partial).map_err(|e| fail(&partial, e))?;
        f.write_all(bytes).map_err(|e| fail(&partial, e))?;
        f.sync_all().map_err(|e| fail(&partial, e))?;
        std::fs::rename(&partial, path).map_err(|e| fail(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result
}

fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        std::io::ErrorKind::InvalidData => "not UTF-8 text".to_string(),
        _ => {
            let s = e.to_string();
            s.split(" (os error").next().unwrap_or(&s).to_lowercase()
        }
    }
}

/// Reads and validates a scenario file; files it names are read relative to it.
pub fn load_scenario(path: &Path) -> Result<(Scenario, String), CliError> {
    let text = read_text(path, "scenario")?;
    let scn = parse_scenario(&text, path)?;
    Ok((scn, text))
}

/// Validates scenario text that came from `path`.
pub fn parse_scenario(text: &str, path: &Path) -> Result<Scenario, CliError> {
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let name = path.display().to_string();
    let mut load = |p: &str| -> Result<String, String> {
        let full = dir.join(p);
        std::fs::read_to_string(&full).map_err(|e| io_reason(&e))
    };
    Scenario::from_toml_str_with(text, &name, &mut load).map_err(input)
}

/// A `--flag SECONDS` value as virtual ns, or an error naming the flag.
pub fn seconds(flag: &str, v: Option<f64>) -> Result<Option<u64>, CliError> {
    v.map(|s| {
        wsan_model::time::seconds_to_ns(s).ok_or_else(|| {
            input(format_args!(
                "invalid {flag} {s} (expected seconds, at least 0)"
            ))
        })
    })
    .transpose()
}

/// Parses `ROW,COL` (1-based).
pub fn parse_cell(flag: &str, s: &str) -> Result<Cell, CliError> {
    let bad = || {
        input(format_args!(
            "invalid {flag} '{s}' (expected ROW,COL with 1-based whole numbers, such as 10,10)"
        ))
    };
    let (r, c) = s.split_once(',').ok_or_else(bad)?;
    let r: u32 = r.trim().parse().map_err(|_| bad())?;
    let c: u32 = c.trim().parse().map_err(|_| bad())?;
    if r == 0 || c == 0 {
        return Err(bad());
    }
    Ok(Cell::new(r, c))
}

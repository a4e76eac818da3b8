//! Everything the CLI reads from disk, and the errors (with exit codes) it reports.
//!
//! Files that scenarios and sweeps name are read only when they are regular files (never a
//! device, a pipe or a folder, so nothing blocks or reads without end) of at most
//! [`MAX_INPUT_BYTES`], checked before a byte is read; their content is never echoed beyond
//! a short, escaped excerpt.

use std::fmt;
use std::io::Read;
use std::path::Path;

use wsan_model::budget::Budget;
use wsan_model::text::{io_reason, oneline};
use wsan_model::{Cell, Scenario};

/// The largest scenario, sweep or map file read: 64 MiB (a 4096 × 4096 map is 16 MiB).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// A command failure and its exit code: 2 for bad input, 1 for a failed check.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: config, arguments, trace file, a run over its budget.
    Input(String),
    /// The command ran but a check failed.
    Check(String),
}

impl CliError {
    /// The exit code.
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

impl std::error::Error for CliError {}

pub fn input(msg: impl fmt::Display) -> CliError {
    CliError::Input(msg.to_string())
}

/// A path for a message: control characters escaped.
pub fn shown(path: &Path) -> String {
    oneline(&path.display().to_string())
}

/// Why a named input cannot be read, or its text: a regular file of at most
/// [`MAX_INPUT_BYTES`], UTF-8. `-` is standard input.
pub fn file_text(path: &Path) -> Result<String, String> {
    if path == Path::new("-") {
        let mut text = String::new();
        std::io::stdin()
            .take(MAX_INPUT_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(|e| io_reason(&e))?;
        if text.len() as u64 > MAX_INPUT_BYTES {
            return Err(format!("more than {} bytes", MAX_INPUT_BYTES));
        }
        return Ok(text);
    }
    let bytes = wsan_fs::read_input(path, MAX_INPUT_BYTES).map_err(|e| io_reason(&e))?;
    String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())
}

/// Reads an input file, naming it in the error.
pub fn read_text(path: &Path, what: &str) -> Result<String, CliError> {
    file_text(path).map_err(|e| input(format_args!("cannot read {what} '{}': {e}", shown(path))))
}

/// Reads a binary input (a CSV table), naming it in the error.
pub fn read_bytes(path: &Path, what: &str) -> Result<Vec<u8>, CliError> {
    let fail = |e: String| input(format_args!("cannot read {what} '{}': {e}", shown(path)));
    wsan_fs::read_input(path, MAX_INPUT_BYTES).map_err(|e| fail(io_reason(&e)))
}

/// A trace error about `path`, in one line.
pub fn trace_error(path: &Path, e: wsan_trace::TraceError) -> CliError {
    match e {
        wsan_trace::TraceError::File { reason } => input(format_args!(
            "cannot read trace '{}': {reason}",
            shown(path)
        )),
        e => input(format_args!("{e} in trace '{}'", shown(path))),
    }
}

/// Opens a trace file: its footer, summary section and run metadata read and checked.
pub fn open_trace(path: &Path) -> Result<wsan_trace::TraceFile, CliError> {
    wsan_trace::TraceFile::open(path).map_err(|e| trace_error(path, e))
}

/// Reads and validates a trace file, keeping only the messages on topics `keep` accepts (and
/// the first and the last): the chunks of a trace wsan wrote are decompressed and checked on
/// every core at once (the messages and the checks are the same at any thread count).
pub fn load_trace_topics_parallel(
    path: &Path,
    keep: impl Fn(wsan_trace::Topic) -> bool + Sync,
) -> Result<wsan_trace::Trace, CliError> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(8));
    wsan_trace::read_file_topics_parallel(path, keep, threads).map_err(|e| trace_error(path, e))
}

/// Writes an output file safely: to a temporary file of its own beside it (created
/// exclusively, never through a link), synced, then renamed, so an interrupted command never
/// leaves a file that looks complete; on failure the temporary file is removed.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    wsan_fs::write(path, bytes).map_err(|e| {
        input(format_args!(
            "cannot write '{}': {}",
            shown(path),
            io_reason(&e)
        ))
    })
}

/// Reads and validates a scenario file; files it names are read relative to it.
pub fn load_scenario(path: &Path, budget: &Budget) -> Result<(Scenario, String), CliError> {
    let text = read_text(path, "scenario")?;
    let scn = parse_scenario(&text, path, budget)?;
    Ok((scn, text))
}

/// Holds reading TOML `text` to the memory budget, before it is parsed: `what` names it.
pub fn text_within_budget(budget: &Budget, text: &str, what: &str) -> Result<(), CliError> {
    budget
        .check_text(text)
        .map_err(|e| input(format_args!("{what}: {e}")))
}

/// Validates scenario text that came from `path`.
pub fn parse_scenario(text: &str, path: &Path, budget: &Budget) -> Result<Scenario, CliError> {
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let name = if path == Path::new("-") {
        "<stdin>".to_string()
    } else {
        path.display().to_string()
    };
    parse_scenario_named(text, &name, &dir, budget)
}

/// Validates scenario text called `name` in messages (held to the budget before it is
/// parsed); the files it names are read relative to `dir`.
pub fn parse_scenario_named(
    text: &str,
    name: &str,
    dir: &Path,
    budget: &Budget,
) -> Result<Scenario, CliError> {
    text_within_budget(budget, text, &format!("scenario '{}'", oneline(name)))?;
    let mut load = |p: &str| file_text(&dir.join(p));
    Scenario::from_toml_str_with(text, name, &mut load).map_err(input)
}

/// Holds a scenario to the budget before anything is allocated for it.
pub fn within_budget(budget: &Budget, scn: &Scenario, what: &str) -> Result<(), CliError> {
    if scn.needs_caller() {
        return Err(input(format_args!("{what}: {}", Scenario::NEEDS_CALLER)));
    }
    if let Some(why) = scn.deployment_blocker() {
        return Err(input(format_args!("{what}: {why}")));
    }
    match budget.check(scn) {
        Ok(e) => {
            tracing::info!(target: "wsan_cli", estimate = %e, "{what} fits its budget");
            Ok(())
        }
        Err(e) => Err(input(format_args!("{what}: {e}"))),
    }
}

/// A count flag's value (`2e10`, `1000000`): a whole number from 1 to 2⁶⁴ − 1.
fn count_flag(flag: &str, s: &str) -> Result<u64, CliError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x >= 1.0 && *x <= u64::MAX as f64)
        .map(|x| x as u64)
        .ok_or_else(|| {
            input(format_args!(
                "invalid {flag} '{}' (expected a count such as 2e10)",
                oneline(s)
            ))
        })
}

/// The budget from `--max-memory`, `--max-deliveries` and `--max-dispatch-steps`, or their
/// defaults.
pub fn budget(
    memory: Option<&str>,
    deliveries: Option<&str>,
    dispatch: Option<&str>,
) -> Result<Budget, CliError> {
    let memory_bytes = match memory {
        Some(s) => parse_size(s).ok_or_else(|| {
            input(format_args!(
                "invalid --max-memory '{}' (expected a size such as 512M, 8G or 1.5T)",
                oneline(s)
            ))
        })?,
        None => {
            let limit = crate::limits::default_memory();
            tracing::info!(target: "wsan_cli", bytes = limit.bytes, source = limit.source, "default memory budget");
            limit.bytes
        }
    };
    let deliveries = match deliveries {
        Some(s) => count_flag("--max-deliveries", s)?,
        None => wsan_model::budget::DEFAULT_DELIVERIES,
    };
    let dispatch_steps = match dispatch {
        Some(s) => count_flag("--max-dispatch-steps", s)?,
        None => wsan_model::budget::DEFAULT_DISPATCH_STEPS,
    };
    Ok(Budget {
        memory_bytes,
        deliveries,
        dispatch_steps,
    })
}

/// A size with an optional K, M, G or T suffix (powers of 1024; `iB` and `B` allowed).
fn parse_size(s: &str) -> Option<u64> {
    let t = s.trim();
    let t = t
        .strip_suffix("iB")
        .or_else(|| t.strip_suffix('B'))
        .unwrap_or(t);
    let (num, scale) = match t.chars().last()? {
        'k' | 'K' => (&t[..t.len() - 1], 1u64 << 10),
        'm' | 'M' => (&t[..t.len() - 1], 1 << 20),
        'g' | 'G' => (&t[..t.len() - 1], 1 << 30),
        't' | 'T' => (&t[..t.len() - 1], 1 << 40),
        _ => (t, 1),
    };
    let x: f64 = num.trim().parse().ok()?;
    let bytes = x * scale as f64;
    (bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// A `--flag SECONDS` value as virtual ns, or an error naming the flag.
pub fn seconds(flag: &str, v: Option<f64>) -> Result<Option<u64>, CliError> {
    v.map(|s| {
        wsan_model::time::seconds_to_ns(s).ok_or_else(|| {
            input(format_args!(
                "invalid {flag} {s} (expected seconds from 0 up to {:e})",
                wsan_model::time::MAX_SECONDS
            ))
        })
    })
    .transpose()
}

/// Parses `ROW,COL` (1-based).
pub fn parse_cell(flag: &str, s: &str) -> Result<Cell, CliError> {
    let bad = || {
        input(format_args!(
            "invalid {flag} '{}' (expected ROW,COL with 1-based whole numbers, such as 10,10)",
            oneline(s)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_take_binary_suffixes() {
        assert_eq!(parse_size("512M"), Some(512 << 20));
        assert_eq!(parse_size("8G"), Some(8 << 30));
        assert_eq!(parse_size("8GiB"), Some(8 << 30));
        assert_eq!(parse_size("1.5T"), Some(3 << 39));
        assert_eq!(parse_size("4096"), Some(4096));
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_size("-1G"), None);
    }
}

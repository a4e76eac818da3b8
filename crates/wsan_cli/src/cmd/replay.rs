//! `wsan replay`: a recorded run from its trace alone.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use wsan_trace::replay::{known_topic_filter, summary, timeline, Filter};

use crate::input::{input, load_trace, seconds, CliError};
use crate::report;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The trace.
    trace: PathBuf,
    /// Print exactly the summary JSON that `run --json` printed for this run.
    #[arg(long)]
    json: bool,
    /// Only these topics: a name (/actors/move), a group (/actors) or a last segment (move).
    /// Repeat or separate with commas.
    #[arg(long, value_delimiter = ',')]
    topic: Vec<String>,
    /// Only events at or after this time, seconds.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    from: Option<f64>,
    /// Only events at or before this time, seconds.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    to: Option<f64>,
    /// Print the summary only, no timeline.
    #[arg(long)]
    summary_only: bool,
}

pub fn run(a: Args) -> Result<ExitCode, CliError> {
    for t in &a.topic {
        if !known_topic_filter(t) {
            let names: Vec<&str> = wsan_trace::Topic::ALL.iter().map(|t| t.name()).collect();
            return Err(input(format_args!(
                "unknown topic '{t}' for --topic (expected one of: {})",
                names.join(", ")
            )));
        }
    }
    let filter = Filter {
        topics: a.topic.clone(),
        from_ns: seconds("--from", a.from)?,
        to_ns: seconds("--to", a.to)?,
    };
    let trace = load_trace(&a.trace)?;
    let where_ =
        |e: wsan_trace::TraceError| input(format_args!("{e} in trace '{}'", a.trace.display()));
    let lines = timeline(&trace, &filter).map_err(where_)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if a.json {
        let _ = out.write_all(trace.summary_json());
        let _ = out.write_all(b"\n");
        return Ok(ExitCode::SUCCESS);
    }
    let s = summary(&trace).map_err(where_)?;
    let scn = trace.meta.scenario().map_err(|e| {
        input(format_args!(
            "{e} (stored in trace '{}')",
            a.trace.display()
        ))
    })?;
    if !a.summary_only {
        let _ = writeln!(
            out,
            "timeline of {} (seed {}, wsan {}):",
            trace.meta.scenario_path, trace.meta.seed, trace.meta.wsan_version
        );
        for l in &lines {
            let _ = writeln!(out, "{l}");
        }
        let _ = writeln!(out);
    }
    let _ = write!(out, "{}", report::summary_text(&scn, &s));
    Ok(ExitCode::SUCCESS)
}

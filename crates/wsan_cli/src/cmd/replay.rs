//! `wsan replay`: a recorded run from its trace alone.

use std::path::PathBuf;

use wsan_model::text::oneline;
use wsan_trace::replay::{each_line_from, known_topic_filter, Filter};

use crate::input::{input, open_trace, seconds, shown, trace_error, CliError};
use crate::{report, Ctx};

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
    /// With --topic: print the summary after the topic's lines too (without --topic the
    /// summary always follows the timeline).
    #[arg(long)]
    summary: bool,
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    for t in &a.topic {
        if !known_topic_filter(t) {
            let names: Vec<&str> = wsan_trace::Topic::ALL.iter().map(|t| t.name()).collect();
            return Err(input(format_args!(
                "unknown topic '{}' for --topic (expected one of: {})",
                wsan_model::text::excerpt(t, 40),
                names.join(", ")
            )));
        }
    }
    let filter = Filter {
        topics: a.topic.clone(),
        from_ns: seconds("--from", a.from)?,
        to_ns: seconds("--to", a.to)?,
    };
    if let (Some(f), Some(t)) = (filter.from_ns, filter.to_ns) {
        if f > t {
            return Err(input(format_args!(
                "--from {} is after --to {} (expected a window with from <= to)",
                a.from.unwrap_or_default(),
                a.to.unwrap_or_default()
            )));
        }
    }
    let mut file = open_trace(&a.trace)?;
    let where_ = |e: wsan_trace::TraceError| trace_error(&a.trace, e);
    let meta = file.meta().clone();
    let mut text = String::new();
    // The summary is the last message: read from the last chunk alone.
    let last = file.last_message().map_err(where_)?;
    if a.json {
        text.push_str(&String::from_utf8_lossy(&last.data));
        text.push('\n');
    } else {
        let s: wsan_event::Summary =
            wsan_trace::replay::parse_message(&last).map_err(|e| where_(e.into()))?;
        let scn = meta
            .scenario()
            .map_err(|e| input(format_args!("{e} (stored in trace '{}')", shown(&a.trace))))?;
        if !a.summary_only {
            // Every message is checked before a line is printed, then read again to print;
            // a time window reads (and checks) only the chunks that overlap it.
            let windowed = filter.from_ns.is_some() || filter.to_ns.is_some();
            if !windowed {
                file.check().map_err(where_)?;
            }
            let first = file.first_message().map_err(where_)?;
            let layout = wsan_trace::replay::layout_of(&first).map_err(where_)?;
            text.push_str(&format!(
                "timeline of {} (seed {}, wsan {}):\n",
                oneline(&meta.scenario_path),
                meta.seed,
                oneline(&meta.wsan_version)
            ));
            let out = &mut *ctx.out;
            out.write_all(text.as_bytes())
                .map_err(|e| input(format_args!("cannot print the replay: {e}")))?;
            text.clear();
            let mut failed = None;
            let messages: Box<dyn Iterator<Item = _>> = if windowed {
                Box::new(file.window(filter.from_ns, filter.to_ns))
            } else {
                Box::new(file.messages())
            };
            each_line_from(Some(layout), messages, &filter, |l| {
                if failed.is_none() {
                    if let Err(e) = writeln!(out, "{}", oneline(&l)) {
                        failed = Some(e);
                    }
                }
            })
            .map_err(where_)?;
            if let Some(e) = failed {
                return Err(input(format_args!("cannot print the replay: {e}")));
            }
            // A topic asked for is all that is printed, unless the summary is asked for too.
            if !a.topic.is_empty() && !a.summary {
                return Ok(0);
            }
            text.push('\n');
        }
        text.push_str(&report::summary_text(&scn, &s, ctx.verbose));
    }
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the replay: {e}")))?;
    Ok(0)
}

//! The `wsan` command line: argument parsing, files, budgets and printing, over one library
//! call per command. [`main_with`] is the whole program, so tests (and other front ends)
//! run it in-process with their own output streams.
//!
//! Exit codes: 0 success; 1 a check failed (`verify`); 2 bad input — a malformed or
//! impossible scenario, sweep or trace, a wrong flag, a run over its budget — always one
//! line on stderr naming the file, key or byte and what was expected.

pub mod api;
mod cmd;
pub mod held;
mod input;
mod limits;
mod report;

use std::ffi::OsString;
use std::io::Write;
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};

pub use input::CliError;

/// A deterministic simulator of wireless sensor and actor networks that detect and put out
/// forest fires.
///
/// A grid of cells with a temperature sensor each, four corner nodes that forward alarms to
/// mobile actors, and actors that plan a path, put the fire out and go home, all in virtual
/// time: the same scenario and seed give the same result, event for event, on every machine.
#[derive(Parser, Debug)]
#[command(name = "wsan", version, propagate_version = true, styles = clap::builder::Styles::plain())]
pub(crate) struct Cli {
    /// More log output on stderr (-v info, -vv debug, -vvv trace); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    /// Memory one run may use, such as 8G or 512M (default: the least of half this machine's
    /// memory, the process's ulimit -v and -d, and its control group's memory limit).
    #[arg(long, value_name = "SIZE", global = true)]
    max_memory: Option<String>,
    /// Alarm deliveries one run may make (default 1e10, some minutes on one core).
    #[arg(long, value_name = "N", global = true)]
    max_deliveries: Option<String>,
    /// Steps the dispatcher may take in one run, path-cost search and assignment, estimated
    /// for the worst case (default 1e12).
    #[arg(long, value_name = "N", global = true)]
    max_dispatch_steps: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one scenario and print its summary.
    Run(cmd::run::Args),
    /// Plan one path on a scenario's grid or a Moving AI map.
    Plan(cmd::plan::Args),
    /// Print a recorded run from its trace alone: summary and timeline.
    Replay(cmd::replay::Args),
    /// Re-run each trace's stored scenario and seed and compare event by event.
    Verify(cmd::verify::Args),
    /// Run a sweep: many seeded runs over worker threads, resumable, shardable.
    Batch(cmd::batch::Args),
    /// Merge the output folders of a sharded batch.
    Merge(cmd::batch::MergeArgs),
    /// Draw a trace as the paper draws its figures (PNG, SVG) or animate it (GIF).
    Render(cmd::render::Args),
    /// Plot a metric of a batch's runs.csv against an axis, with 95% error bars.
    Plot(cmd::plot::Args),
    /// Print the JSON Schema of scenario or sweep files.
    Schema(cmd::schema::Args),
    /// Rothermel's surface fire for a standard fuel model, moisture, midflame wind and
    /// slope: rates of spread, shape, intensity and flame length, as BehavePlus gives them.
    FireBehaviour(cmd::fire::Args),
    /// Where a scenario's sensors stand and how well their sensing discs cover the domain,
    /// without running it: covered shares, uncovered area a cell, holes, sensors cut off.
    Coverage(cmd::coverage::Args),
    /// Print shell completions (bash, zsh, fish).
    Completions(cmd::shell::CompletionsArgs),
    /// Print the manual page (roff): `wsan man > wsan.1; man ./wsan.1`.
    Man(cmd::shell::ManArgs),
}

/// What every command shares: where to print, the budget a run must fit, and the flag
/// that interrupts a batch.
pub struct Ctx<'a> {
    /// Standard output.
    pub out: &'a mut dyn Write,
    /// The budget of one run.
    pub budget: wsan_model::budget::Budget,
    /// Set (by another thread) to stop a batch: its runs under way finish and are kept.
    pub stop: &'a AtomicBool,
    /// `-v` given (at any level): the readable summary lists every cell.
    pub verbose: bool,
}

/// Runs `wsan` with `args` (the program name first), printing to `out` and `err`; returns
/// the exit code.
pub fn main_with<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    main_with_stop(args, out, err, &AtomicBool::new(false))
}

/// [`main_with`], with a flag another thread sets to interrupt a batch (exit 2, "interrupted
/// after N of M runs"; the same command then resumes it).
pub fn main_with_stop<I, T>(
    args: I,
    out: &mut dyn Write,
    err: &mut dyn Write,
    stop: &AtomicBool,
) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            // One line, like every other bad input: clap's first paragraph (up to its first
            // blank line) joined, without its prefix. Rendered without styles and read raw
            // (its Display drops escape sequences, the user's among them, so it would echo
            // another value than the one given); control characters are escaped below.
            let text = e.render().ansi().to_string();
            let para: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let joined = para.join(" ");
            let first = joined.trim_start_matches("error: ");
            // clap's did-you-mean ("tip: a similar argument exists: '--seed'") comes in a
            // later paragraph: kept, in our words.
            let tips: String = text
                .lines()
                .filter_map(|l| l.trim().strip_prefix("tip: "))
                .filter_map(|t| t.rsplit_once(": ").map(|(_, x)| x.trim().to_string()))
                .map(|x| format!("; did you mean {x}?"))
                .collect();
            let _ = writeln!(
                err,
                "wsan: error: {}{} (see 'wsan --help')",
                wsan_model::text::oneline(first),
                wsan_model::text::oneline(&tips)
            );
            return 2;
        }
        Err(e) => {
            let _ = write!(out, "{}", e.render());
            return 0;
        }
    };
    init_logging(cli.verbose);
    let result = input::budget(
        cli.max_memory.as_deref(),
        cli.max_deliveries.as_deref(),
        cli.max_dispatch_steps.as_deref(),
    )
    .and_then(|budget| {
        let mut ctx = Ctx {
            out,
            budget,
            stop,
            verbose: cli.verbose > 0,
        };
        match cli.command {
            Command::Run(a) => cmd::run::run(a, &mut ctx),
            Command::Plan(a) => cmd::plan::run(a, &mut ctx),
            Command::Replay(a) => cmd::replay::run(a, &mut ctx),
            Command::Verify(a) => cmd::verify::run(a, &mut ctx),
            Command::Batch(a) => cmd::batch::run(a, &mut ctx),
            Command::Merge(a) => cmd::batch::merge(a, &mut ctx),
            Command::Render(a) => cmd::render::run(a, &mut ctx),
            Command::Plot(a) => cmd::plot::run(a, &mut ctx),
            Command::Schema(a) => cmd::schema::run(a, &mut ctx),
            Command::FireBehaviour(a) => cmd::fire::run(a, &mut ctx),
            Command::Coverage(a) => cmd::coverage::run(a, &mut ctx),
            Command::Completions(a) => cmd::shell::completions(a, &mut ctx),
            Command::Man(a) => cmd::shell::man(a, &mut ctx),
        }
    });
    match result {
        Ok(code) => code,
        Err(e) => {
            let _ = writeln!(
                err,
                "wsan: error: {}",
                wsan_model::text::oneline(&e.to_string())
            );
            e.code()
        }
    }
}

/// Makes a file grown past `ulimit -f` an ordinary write error (EFBIG) instead of a
/// signal that kills the process mid-write: the command then reports it and cleans up.
pub fn guard_writes() {
    #[cfg(unix)]
    {
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let _ = signal_hook::flag::register(signal_hook::consts::SIGXFSZ, flag);
    }
}

/// Logs go to stderr, quiet by default: `-v` for info, `-vv` debug, `-vvv` trace; `RUST_LOG`
/// (`wsan_kernel=debug,info`: a level per target and a default) overrides.
fn init_logging(verbose: u8) {
    use tracing_subscriber::filter::{LevelFilter, Targets};
    use tracing_subscriber::layer::SubscriberExt as _;
    use tracing_subscriber::util::SubscriberInitExt as _;
    let default = match verbose {
        0 => LevelFilter::WARN,
        1 => LevelFilter::INFO,
        2 => LevelFilter::DEBUG,
        _ => LevelFilter::TRACE,
    };
    let filter = std::env::var("RUST_LOG")
        .ok()
        .and_then(|v| v.parse::<Targets>().ok())
        .unwrap_or_else(|| Targets::new().with_default(default));
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let _ = tracing_subscriber::registry()
        .with(
            tracing_subscriber::fmt::layer()
                .with_writer(std::io::stderr)
                .with_ansi(ansi)
                .with_target(true),
        )
        .with(filter)
        .try_init();
}

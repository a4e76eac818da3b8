//! The `wsan` binary: parses arguments and dispatches to one library call per command.

mod cmd;
mod input;
mod report;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A million small node tasks: mimalloc packs tokio's 128-byte task cells tightly.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// wsan — a deterministic simulator of wireless sensor and actor networks fighting forest fires.
#[derive(Parser, Debug)]
#[command(name = "wsan", version, about, propagate_version = true)]
struct Cli {
    /// More log output on stderr (-v info, -vv debug, -vvv trace); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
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
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            // One line, like every other bad input: clap's first paragraph (up to its first
            // blank line) joined, without its prefix.
            let text = e.to_string();
            let para: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let joined = para.join(" ");
            let first = joined.trim_start_matches("error: ");
            eprintln!("wsan: error: {first} (see 'wsan --help')");
            return ExitCode::from(2);
        }
        Err(e) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    init_logging(cli.verbose);
    let result = match cli.command {
        Command::Run(a) => cmd::run::run(a),
        Command::Plan(a) => cmd::plan::run(a),
        Command::Replay(a) => cmd::replay::run(a),
        Command::Verify(a) => cmd::verify::run(a),
        Command::Batch(a) => cmd::batch::run(a),
        Command::Merge(a) => cmd::batch::merge(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Plot(a) => cmd::plot::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("wsan: error: {e}");
            ExitCode::from(e.code())
        }
    }
}

fn init_logging(verbose: u8) {
    use tracing_subscriber::EnvFilter;
    let default = match verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(default));
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(ansi)
        .with_target(true)
        .try_init();
}

//! `wsan verify`: re-run each trace and compare event by event.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::input::{input, load_trace, CliError};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The traces.
    #[arg(required = true)]
    traces: Vec<PathBuf>,
}

pub fn run(a: Args) -> Result<ExitCode, CliError> {
    for path in &a.traces {
        let trace = load_trace(path)?;
        match wsan_trace::verify(&trace)
            .map_err(|e| input(format_args!("{e} in trace '{}'", path.display())))?
        {
            None => println!(
                "{}: ok, {} messages match a fresh run",
                path.display(),
                trace.messages.len()
            ),
            Some(m) => return Err(CliError::Check(format!("{}: {m}", path.display()))),
        }
    }
    Ok(ExitCode::SUCCESS)
}

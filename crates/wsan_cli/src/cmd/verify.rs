//! `wsan verify`: re-run each trace and compare event by event, as both stream by.

use std::path::PathBuf;

use crate::input::{
    input, open_trace, shown, text_within_budget, trace_error, within_budget, CliError,
};
use crate::Ctx;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The traces.
    #[arg(required = true)]
    traces: Vec<PathBuf>,
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    for path in &a.traces {
        let mut file = open_trace(path)?;
        // The stored scenario is input like any other: validated and held to the budget
        // before it is re-run.
        let what = format!("the scenario stored in trace '{}'", shown(path));
        text_within_budget(&ctx.budget, &file.meta().scenario, &what)?;
        let scn = file
            .meta()
            .scenario()
            .map_err(|e| input(format_args!("{e} (stored in trace '{}')", shown(path))))?;
        within_budget(&ctx.budget, &scn, &what)?;
        match wsan_record::verify_file(&mut file).map_err(|e| trace_error(path, e))? {
            None => {
                let _ = writeln!(
                    ctx.out,
                    "{}: ok, {} messages match a fresh run",
                    shown(path),
                    file.message_count()
                        .map_or("all".to_string(), |n| n.to_string())
                );
            }
            Some(m) => return Err(CliError::Check(format!("{}: {m}", shown(path)))),
        }
    }
    Ok(0)
}

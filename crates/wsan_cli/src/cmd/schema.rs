//! `wsan schema`: the JSON Schemas of scenario and sweep files, for editors and validators.

use crate::input::{input, CliError};
use crate::Ctx;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which file: scenario or sweep.
    #[arg(value_enum)]
    kind: Kind,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum Kind {
    /// A scenario file (every key with its description).
    Scenario,
    /// A sweep file.
    Sweep,
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let schema = match a.kind {
        Kind::Scenario => wsan_model::Scenario::json_schema(),
        Kind::Sweep => wsan_batch::Sweep::json_schema(),
    };
    let mut text = serde_json::to_string_pretty(&schema)
        .map_err(|e| input(format_args!("cannot write the schema: {e}")))?;
    text.push('\n');
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the schema: {e}")))?;
    Ok(0)
}

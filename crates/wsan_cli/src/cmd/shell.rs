//! `wsan completions SHELL` and `wsan man`: what a shell and `man` need, generated from the
//! same argument definitions the program parses with, so they cannot fall behind.

use clap::CommandFactory;

use crate::input::{input, CliError};
use crate::{Cli, Ctx};

#[derive(clap::Args, Debug)]
pub struct CompletionsArgs {
    /// The shell to complete in.
    #[arg(value_enum)]
    shell: Shell,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum Shell {
    /// `wsan completions bash > ~/.local/share/bash-completion/completions/wsan`
    Bash,
    /// `wsan completions zsh > ~/.zfunc/_wsan` (with `fpath+=~/.zfunc` before `compinit`)
    Zsh,
    /// `wsan completions fish > ~/.config/fish/completions/wsan.fish`
    Fish,
}

#[derive(clap::Args, Debug)]
pub struct ManArgs {}

pub fn completions(a: CompletionsArgs, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    use clap_complete::Shell as S;
    let shell = match a.shell {
        Shell::Bash => S::Bash,
        Shell::Zsh => S::Zsh,
        Shell::Fish => S::Fish,
    };
    let mut text = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "wsan", &mut text);
    print(ctx, &text, "the completions")
}

/// The manual page: `wsan man > wsan.1; man ./wsan.1`, one page with every command.
pub fn man(_: ManArgs, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let cmd = Cli::command();
    let mut text = Vec::new();
    let man = clap_mangen::Man::new(cmd.clone());
    let written = man.render_title(&mut text).and_then(|_| {
        man.render_name_section(&mut text)?;
        man.render_synopsis_section(&mut text)?;
        man.render_description_section(&mut text)?;
        man.render_options_section(&mut text)?;
        // Each command's synopsis, what it does and its options, under its own heading.
        for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
            let name = format!("wsan {}", sub.get_name());
            let page = clap_mangen::Man::new(sub.clone().bin_name(name));
            let mut body = Vec::new();
            page.render_synopsis_section(&mut body)?;
            page.render_description_section(&mut body)?;
            page.render_options_section(&mut body)?;
            let body = String::from_utf8_lossy(&body)
                .replace(
                    ".SH SYNOPSIS",
                    &format!(".SH \"WSAN {}\"", sub.get_name().to_uppercase()),
                )
                .replace(".SH DESCRIPTION\n", ".PP\n")
                .replace(".SH OPTIONS", ".SS Options");
            text.extend_from_slice(body.as_bytes());
        }
        man.render_version_section(&mut text)
    });
    written.map_err(|e| input(format_args!("cannot write the manual page: {e}")))?;
    print(ctx, &text, "the manual page")
}

fn print(ctx: &mut Ctx<'_>, text: &[u8], what: &str) -> Result<u8, CliError> {
    ctx.out
        .write_all(text)
        .map_err(|e| input(format_args!("cannot print {what}: {e}")))?;
    Ok(0)
}

//! The `wsan` binary: everything is in the library, [`wsan_cli::main_with`].

use std::process::ExitCode;

/// A million small node tasks: mimalloc packs tokio's 128-byte task cells tightly.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    wsan_cli::guard_writes();
    let code = wsan_cli::main_with(
        std::env::args_os(),
        &mut std::io::stdout().lock(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code)
}

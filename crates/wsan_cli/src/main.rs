//! The `wsan` binary: everything is in the library, [`wsan_cli::main_with`].

use std::io::Write;
use std::process::ExitCode;

/// A million small node tasks: mimalloc packs tokio's 128-byte task cells tightly.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Standard output that ends the process quietly, with the status a shell gives a program
/// its reader stopped listening to (128 + SIGPIPE), when the reader closes the pipe:
/// `wsan replay t.mcap | head` prints its ten lines and no error.
struct Stdout(std::io::StdoutLock<'static>);

impl Stdout {
    fn check<T>(r: std::io::Result<T>) -> std::io::Result<T> {
        match r {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(141),
            r => r,
        }
    }
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        Stdout::check(self.0.write(buf))
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        Stdout::check(self.0.write_all(buf))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Stdout::check(self.0.flush())
    }
}

fn main() -> ExitCode {
    wsan_cli::guard_writes();
    let mut out = Stdout(std::io::stdout().lock());
    let code = wsan_cli::main_with(std::env::args_os(), &mut out, &mut std::io::stderr());
    // What is still buffered goes out before the exit code (a closed pipe ends quietly).
    let _ = out.flush();
    ExitCode::from(code)
}

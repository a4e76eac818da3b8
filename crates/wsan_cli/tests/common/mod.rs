//! Helpers shared by the binary's end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `wsan` binary built for these tests.
pub fn wsan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wsan"))
        .args(args)
        .output()
        .expect("wsan runs")
}

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The files under the repository's `dir` whose extension is `ext`, sorted.
pub fn files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap_or_else(|e| panic!("{dir}/: {e}"))
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

/// What the command printed on stdout.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// What the command printed on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Records the shipped paper scenario to `dir/name`.
pub fn traced_paper(dir: &Path, name: &str) -> PathBuf {
    let out = dir.join(name);
    let paper = root().join("configs/paper-20x20.toml");
    let o = wsan(&[
        "run",
        paper.to_str().expect("utf-8"),
        "--trace",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    out
}

/// Writes `messages` as a trace with `meta` (a recording with its metadata edited).
pub fn write_trace(path: &Path, meta: &wsan_trace::RunMeta, messages: &[wsan_trace::TraceMessage]) {
    let bytes = wsan_trace::write_messages(meta, messages, std::io::Cursor::new(Vec::new()))
        .expect("writes")
        .into_inner();
    std::fs::write(path, bytes).expect("write");
}

/// The `.partial` files in `dir`: what an interrupted or failed write leaves.
pub fn partials(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "partial"))
        .collect();
    v.sort();
    v
}

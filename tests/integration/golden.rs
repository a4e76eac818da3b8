//! CI regression on seeded runs: every shipped scenario has a golden trace in `traces/`,
//! `<scenario>__seed<N>.mcap`; a fresh run must give the same canonical digest.
//! `WSAN_BLESS=1 cargo test -p wsan_tests golden` rewrites them.

use std::path::{Path, PathBuf};

use wsan_record::record_run;
use wsan_tests::{root, shipped_configs};
use wsan_trace::digest::{digest, first_difference};
use wsan_trace::{read, RunMeta};

fn golden_path(config: &Path, seed: u64) -> PathBuf {
    let stem = config
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("utf-8 name");
    root()
        .join("traces")
        .join(format!("{stem}__seed{seed}.mcap"))
}

fn record(config: &Path) -> (RunMeta, Vec<u8>) {
    let text = std::fs::read_to_string(config).expect("config");
    let scn = wsan_tests::load(config);
    let rel = format!(
        "configs/{}",
        config.file_name().and_then(|s| s.to_str()).expect("utf-8")
    );
    let meta = RunMeta::new(&text, &rel, &scn);
    let (_, out, _) = record_run(&scn, &meta, std::io::Cursor::new(Vec::new())).expect("records");
    (meta, out.into_inner())
}

#[test]
fn golden_traces_match_fresh_runs() {
    let bless = std::env::var_os("WSAN_BLESS").is_some_and(|v| v == "1");
    for config in shipped_configs() {
        let scn = wsan_tests::load(&config);
        let path = golden_path(&config, scn.seed);
        if bless {
            let (_, bytes) = record(&config);
            std::fs::write(&path, bytes).expect("write golden");
            eprintln!("blessed {}", path.display());
            continue;
        }
        let bytes = std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; run `WSAN_BLESS=1 cargo test -p wsan_tests golden` to create it",
                path.display()
            )
        });
        let golden = read(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let current_text = std::fs::read_to_string(&config).expect("config");
        assert_eq!(
            golden.meta.scenario,
            current_text,
            "{} was recorded from another version of {}; re-bless with WSAN_BLESS=1",
            path.display(),
            config.display()
        );
        let (_, fresh) = record(&config);
        let fresh = read(&fresh).expect("fresh trace reads");
        let (a, b) = (digest(&golden), digest(&fresh));
        if let Some((i, g, f)) = first_difference(&a, &b) {
            panic!(
                "{}: seeded run changed at digest line {i}:\n  golden: {g}\n  now:    {f}\n(re-bless with WSAN_BLESS=1 if intended)",
                path.display()
            );
        }
        assert!(wsan_record::verify(&golden).expect("verifies").is_none());
    }
}

#[test]
fn every_golden_trace_belongs_to_a_shipped_scenario() {
    let configs: Vec<PathBuf> = shipped_configs()
        .iter()
        .map(|c| golden_path(c, wsan_tests::load(c).seed))
        .collect();
    for entry in std::fs::read_dir(root().join("traces")).expect("traces/") {
        let p = entry.expect("entry").path();
        if p.extension().is_some_and(|e| e == "mcap") {
            assert!(
                configs.contains(&p),
                "{} has no shipped scenario with that seed",
                p.display()
            );
        }
    }
}

//! Dependencies run one way: model ← plan ← kernel ← trace ← batch ← view ← cli (checked from the manifests).

use std::collections::BTreeMap;

fn deps_of(manifest: &str) -> Vec<String> {
    let v: toml::Value = toml::from_str(manifest).expect("manifest parses");
    let mut out = Vec::new();
    for table in ["dependencies", "dev-dependencies", "build-dependencies"] {
        if let Some(t) = v.get(table).and_then(|t| t.as_table()) {
            out.extend(t.keys().filter(|k| k.starts_with("wsan_")).cloned());
        }
    }
    out
}

#[test]
fn crates_depend_only_downward() {
    let order = [
        "wsan_model",
        "wsan_plan",
        "wsan_kernel",
        "wsan_trace",
        "wsan_batch",
        "wsan_view",
        "wsan_cli",
    ];
    let rank: BTreeMap<&str, usize> = order.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    for name in order {
        let path = wsan_tests::root()
            .join("crates")
            .join(name)
            .join("Cargo.toml");
        let text = std::fs::read_to_string(&path).expect("manifest");
        for d in deps_of(&text) {
            let (a, b) = (
                rank[name],
                rank.get(d.as_str()).copied().unwrap_or(usize::MAX),
            );
            assert!(b < a, "{name} must not depend on {d} (dependencies run model ← plan ← kernel ← trace ← batch ← view ← cli)");
        }
    }
}

#[test]
fn the_kernel_knows_nothing_of_files_or_mcap() {
    let text = std::fs::read_to_string(wsan_tests::root().join("crates/wsan_kernel/Cargo.toml"))
        .expect("manifest");
    assert!(
        !text.contains("mcap"),
        "the kernel reports to an observer; MCAP lives in wsan_trace"
    );
    for entry in std::fs::read_dir(wsan_tests::root().join("crates/wsan_kernel/src")).expect("src")
    {
        let p = entry.expect("entry").path();
        let src = std::fs::read_to_string(&p).expect("source");
        assert!(
            !src.contains("std::fs"),
            "{} touches the file system",
            p.display()
        );
        assert!(
            !src.contains("Instant::now") && !src.contains("SystemTime"),
            "{} reads the wall clock",
            p.display()
        );
        assert!(
            !src.contains("tokio::time"),
            "{} reads tokio time",
            p.display()
        );
        assert!(
            !src.contains("HashMap"),
            "{} uses a HashMap (order must never reach output)",
            p.display()
        );
    }
}

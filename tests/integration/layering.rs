//! The crates' shape, checked from their manifests: each library depends only on the crates
//! below it, the batch and the picture crates are siblings (neither depends on the other),
//! no library depends on the command line's own crates, and every dependency comes from the
//! workspace's list.

use std::collections::{BTreeMap, BTreeSet};

fn manifest(name: &str) -> toml::Value {
    let path = wsan_tests::root()
        .join("crates")
        .join(name)
        .join("Cargo.toml");
    toml::from_str(&std::fs::read_to_string(&path).expect("manifest")).expect("manifest parses")
}

/// The packages a manifest names, by table.
fn deps_of(v: &toml::Value, table: &str) -> Vec<(String, toml::Value)> {
    v.get(table)
        .and_then(|t| t.as_table())
        .map(|t| t.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
        .unwrap_or_default()
}

/// What each crate may use of the others: the picture in the README's Architecture section.
fn allowed() -> BTreeMap<&'static str, Vec<&'static str>> {
    BTreeMap::from([
        ("wsan_model", vec![]),
        ("wsan_plan", vec!["wsan_model"]),
        ("wsan_world", vec!["wsan_model"]),
        ("wsan_kernel", vec!["wsan_model", "wsan_plan", "wsan_world"]),
        ("wsan_trace", vec!["wsan_model", "wsan_kernel"]),
        (
            "wsan_batch",
            vec![
                "wsan_model",
                "wsan_plan",
                "wsan_world",
                "wsan_kernel",
                "wsan_trace",
            ],
        ),
        ("wsan_view", vec!["wsan_model", "wsan_trace"]),
        (
            "wsan_cli",
            vec![
                "wsan_model",
                "wsan_plan",
                "wsan_world",
                "wsan_kernel",
                "wsan_trace",
                "wsan_batch",
                "wsan_view",
            ],
        ),
    ])
}

#[test]
fn crates_depend_only_on_the_crates_below_them() {
    let on_disk: BTreeSet<String> = std::fs::read_dir(wsan_tests::root().join("crates"))
        .expect("crates/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    let allowed = allowed();
    let known: BTreeSet<String> = allowed.keys().map(|k| k.to_string()).collect();
    assert_eq!(on_disk, known, "every crate has its place in the picture");
    for (name, may) in &allowed {
        let m = manifest(name);
        for table in ["dependencies", "dev-dependencies", "build-dependencies"] {
            for (d, _) in deps_of(&m, table) {
                if d.starts_with("wsan_") {
                    assert!(
                        may.contains(&d.as_str()),
                        "{name} must not depend on {d} ({table}); it may use {may:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn batch_and_pictures_are_siblings_and_libraries_leave_the_terminal_to_the_cli() {
    for (a, b) in [("wsan_batch", "wsan_view"), ("wsan_view", "wsan_batch")] {
        let m = manifest(a);
        for table in ["dependencies", "dev-dependencies"] {
            assert!(
                deps_of(&m, table).iter().all(|(d, _)| d != b),
                "{a} depends on {b}: they are siblings"
            );
        }
    }
    for lib in allowed().keys().filter(|k| **k != "wsan_cli") {
        for (d, _) in deps_of(&manifest(lib), "dependencies") {
            assert!(
                !["clap", "indicatif", "tracing-subscriber", "anyhow"].contains(&d.as_str()),
                "library {lib} depends on {d}, which only the command line may"
            );
        }
    }
}

#[test]
fn every_dependency_comes_from_the_workspace() {
    let root: toml::Value = toml::from_str(
        &std::fs::read_to_string(wsan_tests::root().join("Cargo.toml")).expect("manifest"),
    )
    .expect("parses");
    let listed: BTreeSet<String> = root["workspace"]["dependencies"]
        .as_table()
        .expect("[workspace.dependencies]")
        .keys()
        .cloned()
        .collect();
    let mut manifests: Vec<(String, toml::Value)> = allowed()
        .keys()
        .map(|k| (k.to_string(), manifest(k)))
        .collect();
    manifests.push((
        "tests".into(),
        toml::from_str(
            &std::fs::read_to_string(wsan_tests::root().join("tests/Cargo.toml"))
                .expect("manifest"),
        )
        .expect("parses"),
    ));
    for (name, m) in &manifests {
        for table in ["dependencies", "dev-dependencies", "build-dependencies"] {
            for (d, spec) in deps_of(m, table) {
                let from_workspace =
                    spec.get("workspace").and_then(toml::Value::as_bool) == Some(true);
                assert!(
                    from_workspace && listed.contains(&d),
                    "{name}: {d} in [{table}] is not taken from [workspace.dependencies]"
                );
            }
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
    for dir in ["crates/wsan_kernel/src", "crates/wsan_world/src"] {
        for entry in std::fs::read_dir(wsan_tests::root().join(dir)).expect("src") {
            let p = entry.expect("entry").path();
            if p.is_dir() {
                continue;
            }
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
}

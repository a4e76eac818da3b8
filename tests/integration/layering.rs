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
        // Files written and read safely: a leaf, used by whatever touches the file system.
        ("wsan_fs", vec![]),
        ("wsan_plan", vec!["wsan_model"]),
        ("wsan_world", vec!["wsan_model"]),
        // The event vocabulary, below the kernel: the trace and the pictures read it.
        ("wsan_event", vec!["wsan_model", "wsan_plan", "wsan_world"]),
        (
            "wsan_kernel",
            vec!["wsan_model", "wsan_plan", "wsan_world", "wsan_event"],
        ),
        (
            "wsan_trace",
            vec![
                "wsan_model",
                "wsan_plan",
                "wsan_world",
                "wsan_event",
                "wsan_fs",
            ],
        ),
        // Where the kernel and the trace meet: runs recorded, traces verified.
        (
            "wsan_record",
            vec![
                "wsan_model",
                "wsan_event",
                "wsan_kernel",
                "wsan_trace",
                "wsan_fs",
            ],
        ),
        (
            "wsan_batch",
            vec![
                "wsan_model",
                "wsan_plan",
                "wsan_world",
                "wsan_event",
                "wsan_kernel",
                "wsan_trace",
                "wsan_record",
                "wsan_fs",
            ],
        ),
        ("wsan_view", vec!["wsan_model", "wsan_event", "wsan_trace"]),
        (
            "wsan_cli",
            vec![
                "wsan_model",
                "wsan_plan",
                "wsan_world",
                "wsan_event",
                "wsan_kernel",
                "wsan_trace",
                "wsan_record",
                "wsan_batch",
                "wsan_view",
                "wsan_fs",
            ],
        ),
        // The Python package: its own workspace, over the command line's library.
        (
            "wsan_py",
            vec![
                "wsan_cli",
                "wsan_trace",
                "wsan_kernel",
                "wsan_event",
                "wsan_model",
            ],
        ),
    ])
}

/// The crates `name` reaches through its dependencies (not its dev-dependencies), itself
/// excluded.
fn reach(name: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut todo = vec![name.to_string()];
    while let Some(n) = todo.pop() {
        for (d, _) in deps_of(&manifest(&n), "dependencies") {
            if d.starts_with("wsan_") && seen.insert(d.clone()) {
                todo.push(d);
            }
        }
    }
    seen
}

#[test]
fn the_trace_and_the_pictures_have_no_path_to_the_kernel() {
    for lib in ["wsan_event", "wsan_trace", "wsan_view"] {
        let r = reach(lib);
        assert!(
            !r.contains("wsan_kernel"),
            "{lib} reaches wsan_kernel through {r:?}"
        );
        for table in ["dev-dependencies", "build-dependencies"] {
            assert!(
                deps_of(&manifest(lib), table)
                    .iter()
                    .filter(|(d, _)| d.starts_with("wsan_"))
                    .all(|(d, _)| d != "wsan_kernel" && !reach(d).contains("wsan_kernel")),
                "{lib}'s {table} reach wsan_kernel"
            );
        }
    }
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
    // wsan_py is a workspace of its own (an extension module), with its own lock file.
    let mut manifests: Vec<(String, toml::Value)> = allowed()
        .keys()
        .filter(|k| **k != "wsan_py")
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

/// Every `.rs` file under `dir`.
fn sources(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(p) = todo.pop() {
        if p.is_dir() {
            for e in std::fs::read_dir(&p).expect("dir") {
                todo.push(e.expect("entry").path());
            }
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// Everything that outlives a run on a thread lives in the kernel's executor module.
#[test]
fn only_the_executor_keeps_thread_locals() {
    let dir = wsan_tests::root().join("crates/wsan_kernel/src");
    for p in sources(&dir) {
        let src = std::fs::read_to_string(&p).expect("source");
        let src = src.split("#[cfg(test)]\nmod tests").next().unwrap_or(&src);
        if p.file_name().is_some_and(|n| n != "executor.rs") {
            assert!(
                !src.contains("thread_local!"),
                "{} keeps a thread-local; the executor owns those",
                p.display()
            );
        }
    }
}

/// The top-level module of `crate::` paths named in `src` (comments and tests left out):
/// `crate::a::b` and `crate::{a, b::c}` name `a` (and `b`).
fn crate_modules(src: &str) -> BTreeSet<String> {
    // The tests at the end; a test-only item before them (counted) does not hide the rest.
    let src = src.split("#[cfg(test)]\nmod tests").next().unwrap_or(src);
    let src: String = src
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    for (i, _) in src.match_indices("crate::") {
        let rest = &src[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            for part in inner.split(',') {
                out.insert(ident(part.trim()));
            }
        } else {
            out.insert(ident(rest));
        }
    }
    out.retain(|m| m.chars().next().is_some_and(|c| c.is_lowercase()));
    out
}

/// Each crate's modules, and the modules each names: no two rooms lean on each other, in
/// any crate.
#[test]
fn no_crate_has_an_import_circle() {
    for entry in std::fs::read_dir(wsan_tests::root().join("crates")).expect("crates") {
        let src_dir = entry.expect("entry").path().join("src");
        let mut uses: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for p in sources(&src_dir) {
            let rel = p.strip_prefix(&src_dir).expect("inside");
            let top = rel
                .components()
                .next()
                .and_then(|c| c.as_os_str().to_str())
                .unwrap_or_default()
                .trim_end_matches(".rs")
                .to_string();
            if top == "lib" || top == "main" || top == "bin" {
                continue;
            }
            let src = std::fs::read_to_string(&p).expect("source");
            let named = crate_modules(&src);
            uses.entry(top.clone())
                .or_default()
                .extend(named.into_iter().filter(|m| *m != top));
        }
        // Depth-first search for a back edge.
        fn visit<'a>(
            m: &'a str,
            uses: &'a BTreeMap<String, BTreeSet<String>>,
            stack: &mut Vec<&'a str>,
            done: &mut BTreeSet<&'a str>,
        ) -> Option<Vec<String>> {
            if let Some(at) = stack.iter().position(|s| *s == m) {
                let mut circle: Vec<String> = stack[at..].iter().map(|s| s.to_string()).collect();
                circle.push(m.to_string());
                return Some(circle);
            }
            if !done.insert(m) {
                return None;
            }
            stack.push(m);
            for n in uses.get(m).into_iter().flatten() {
                if let Some(c) = visit(n, uses, stack, done) {
                    return Some(c);
                }
            }
            stack.pop();
            None
        }
        let mut done = BTreeSet::new();
        for m in uses.keys() {
            if let Some(circle) = visit(m, &uses, &mut Vec::new(), &mut done) {
                panic!(
                    "{}: an import circle {}",
                    src_dir.display(),
                    circle.join(" -> ")
                );
            }
        }
    }
}

#[test]
fn the_circle_check_finds_a_circle() {
    assert_eq!(
        crate_modules("use crate::{reader::Trace, view};\nuse crate::TraceError;\n/// [`crate::doc`]\nfn f() { crate::x::y(); }\n#[cfg(test)]\nfn g() { crate::early::z(); }\nfn h() { crate::more::z(); }\n#[cfg(test)]\nmod tests {\n    use crate::later;\n}"),
        // A test-only item before the tests does not hide what follows it.
        BTreeSet::from(["early", "more", "reader", "view", "x"].map(String::from))
    );
}

/// The Python package builds with the same versions of every crate the command line uses:
/// each version its lock file holds of a package the workspace's also holds is one of the
/// workspace's.
#[test]
fn the_python_package_locks_the_same_versions_as_the_workspace() {
    let versions = |path: &str| -> BTreeMap<String, BTreeSet<String>> {
        let lock: toml::Value = toml::from_str(
            &std::fs::read_to_string(wsan_tests::root().join(path)).expect("lock file"),
        )
        .expect("parses");
        let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for p in lock["package"].as_array().expect("[[package]]") {
            map.entry(p["name"].as_str().expect("name").to_string())
                .or_default()
                .insert(p["version"].as_str().expect("version").to_string());
        }
        map
    };
    let root = versions("Cargo.lock");
    let py = versions("crates/wsan_py/Cargo.lock");
    for (name, v) in &py {
        if let Some(w) = root.get(name) {
            assert!(
                v.is_subset(w),
                "{name}: crates/wsan_py/Cargo.lock has {v:?}, Cargo.lock {w:?} (copy Cargo.lock there and run `cargo update -w` in crates/wsan_py)"
            );
        }
    }
}

/// The Python extension shares the root's target folder and builds with the root's release
/// profile, setting for setting, so what `cargo build --release` compiled is reused by
/// `pip install ./crates/wsan_py`.
#[test]
fn the_python_extension_builds_with_the_roots_release_profile_in_its_target_folder() {
    let read = |p: &str| -> toml::Value {
        toml::from_str(&std::fs::read_to_string(wsan_tests::root().join(p)).expect("read"))
            .expect("parses")
    };
    let root = read("Cargo.toml");
    let py = read("crates/wsan_py/Cargo.toml");
    assert_eq!(
        py["profile"]["release"], root["profile"]["release"],
        "crates/wsan_py/Cargo.toml's [profile.release] differs from the root's"
    );
    let config = read("crates/wsan_py/.cargo/config.toml");
    assert_eq!(config["build"]["target-dir"].as_str(), Some("../../target"));
}

/// Each function in `src` (tests left out) that runs longer than `limit` lines, as
/// `(name, lines)`: from its `fn` line to the `}` at the same indent.
fn long_functions(src: &str, limit: usize) -> Vec<(String, usize)> {
    let src = src.split("#[cfg(test)]\nmod tests").next().unwrap_or(src);
    let lines: Vec<&str> = src.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let body = line.trim_start();
        let indent = &line[..line.len() - body.len()];
        let rest = ["pub(crate) ", "pub(super) ", "pub ", "const ", "async "]
            .iter()
            .fold(body, |b, p| b.strip_prefix(p).unwrap_or(b));
        let Some(name) = rest.strip_prefix("fn ") else {
            continue;
        };
        if body.ends_with(';') {
            continue;
        }
        let close = format!("{indent}}}");
        if let Some(end) = lines[i + 1..].iter().position(|l| *l == close) {
            let n = end + 2;
            if n > limit {
                let name = name.split(['(', '<']).next().unwrap_or(name);
                out.push((name.to_string(), n));
            }
        }
    }
    out
}

/// The kernel stays a house of small rooms: no source file over 700 lines and no function
/// over 120 (tests aside), so each concern can be read whole.
#[test]
fn the_kernel_has_no_file_over_700_lines_and_no_function_over_120() {
    let dir = wsan_tests::root().join("crates/wsan_kernel/src");
    for p in sources(&dir) {
        let src = std::fs::read_to_string(&p).expect("source");
        let code = src.split("#[cfg(test)]\nmod tests").next().unwrap_or(&src);
        let n = code.lines().count();
        assert!(n <= 700, "{} has {n} lines before its tests", p.display());
        let long = long_functions(&src, 120);
        assert!(long.is_empty(), "{}: {long:?}", p.display());
    }
}

#[test]
fn the_length_check_finds_a_long_function() {
    let body = "    x += 1;\n".repeat(130);
    let src = format!("fn short() {{\n}}\n\npub(crate) fn long(a: u32) {{\n{body}}}\n");
    assert_eq!(long_functions(&src, 120), vec![("long".to_string(), 132)]);
    assert!(long_functions(&src, 140).is_empty());
}

//! The repository's own reference cannot drift from the code: every key the scenario
//! validator accepts is in `docs/scenario.md` (and every key documented there is accepted),
//! and every field of the run summary and every `runs.csv` column is in `docs/summary.md`.

use serde_json::Value;

/// The dotted keys of a JSON Schema's objects: `grid.rows`, `fire.ignitions[].cell`.
fn keys(root: &Value) -> Vec<String> {
    fn resolve<'a>(root: &'a Value, s: &'a Value) -> &'a Value {
        if let Some(r) = s.get("$ref").and_then(Value::as_str) {
            let name = r.rsplit('/').next().unwrap_or(r);
            if let Some(t) = root.get("$defs").and_then(|d| d.get(name)) {
                return resolve(root, t);
            }
        }
        for k in ["anyOf", "oneOf"] {
            if let Some(Value::Array(alts)) = s.get(k) {
                if let Some(a) = alts
                    .iter()
                    .map(|a| resolve(root, a))
                    .find(|a| a.get("type") != Some(&Value::String("null".into())))
                {
                    return a;
                }
            }
        }
        s
    }
    fn walk(root: &Value, s: &Value, prefix: &str, out: &mut Vec<String>) {
        let s = resolve(root, s);
        if let Some(props) = s.get("properties").and_then(Value::as_object) {
            for (k, v) in props {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.push(key.clone());
                walk(root, v, &key, out);
            }
        } else if let Some(items) = s.get("items") {
            let items = resolve(root, items);
            if items.get("properties").is_some() {
                walk(root, items, &format!("{prefix}[]"), out);
            }
        }
    }
    let mut out = Vec::new();
    walk(root, root, "", &mut out);
    out
}

fn doc(name: &str) -> String {
    std::fs::read_to_string(wsan_tests::root().join("docs").join(name)).expect("the reference")
}

#[test]
fn every_scenario_key_is_documented_and_every_documented_key_is_accepted() {
    let schema = wsan_model::Scenario::json_schema();
    let keys = keys(&schema);
    assert!(keys.len() > 40, "{keys:?}");
    let reference = doc("scenario.md");
    for k in &keys {
        // A table is documented by its heading, `[grid]` or `[[actors]]`.
        let forms = [format!("`{k}`"), format!("`[{k}]`"), format!("`[[{k}]]`")];
        assert!(
            forms.iter().any(|f| reference.contains(f)),
            "docs/scenario.md does not document `{k}`"
        );
    }
    // The reverse: every `a.b` in the first column of a table is a key the validator knows.
    for line in reference.lines().filter(|l| l.starts_with("| `")) {
        let first = line.split('|').nth(1).unwrap_or_default();
        for key in first.split('`').skip(1).step_by(2) {
            assert!(
                keys.iter().any(|k| k == key),
                "docs/scenario.md documents `{key}`, which the validator does not accept"
            );
        }
    }
}

#[test]
fn every_summary_field_and_runs_csv_column_is_documented() {
    let schema = serde_json::to_value(schemars::schema_for!(wsan_kernel::Summary)).expect("json");
    let reference = doc("summary.md");
    let keys = keys(&schema);
    assert!(keys.len() > 30, "{keys:?}");
    for k in keys {
        assert!(
            reference.contains(&format!("`{k}`")),
            "docs/summary.md does not document `{k}`"
        );
    }
    for (name, ..) in wsan_batch::metrics::NUMERIC {
        assert!(
            reference.contains(&format!("| `{name}` |")),
            "docs/summary.md: runs.csv column `{name}`"
        );
    }
    for name in ["success", "failure", "failure_goal"] {
        assert!(
            reference.contains(&format!("| `{name}` |")),
            "docs/summary.md: `{name}`"
        );
    }
}

#[test]
fn every_sweep_key_and_generated_axis_is_documented_and_accepted() {
    let schema = wsan_batch::Sweep::json_schema();
    let reference = doc("sweep.md");
    let top: Vec<String> = schema["properties"]
        .as_object()
        .expect("properties")
        .keys()
        .cloned()
        .collect();
    let generated: Vec<&str> = wsan_batch::sweep::GENERATED
        .iter()
        .copied()
        .chain([
            wsan_batch::sweep::FLEET_SIZE,
            wsan_batch::sweep::SENSOR_DENSITY,
        ])
        .collect();
    for k in &top {
        assert!(
            reference.contains(&format!("| `{k}` |")),
            "docs/sweep.md: `{k}`"
        );
    }
    let axes = schema["properties"]["axes"]["description"]
        .as_str()
        .expect("a description");
    for g in &generated {
        assert!(
            reference.contains(&format!("| `{g}` |")),
            "docs/sweep.md: axis `{g}`"
        );
        assert!(
            axes.contains(g),
            "the schema's axes description names `{g}`"
        );
    }
    for k in wsan_batch::sweep::KEEPS {
        assert!(
            reference.contains(&format!("`\"{k}\"`")),
            "docs/sweep.md: keep `{k}`"
        );
    }
    // The reverse: every key in a table's first column is one the sweep reader knows.
    for line in reference.lines().filter(|l| l.starts_with("| `")) {
        let first = line.split('|').nth(1).unwrap_or_default();
        for key in first.split('`').skip(1).step_by(2) {
            assert!(
                top.iter().any(|k| k == key) || generated.contains(&key),
                "docs/sweep.md documents `{key}`, which a sweep does not accept"
            );
        }
    }
}

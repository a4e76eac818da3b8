//! A small JSON Schema validator for the keywords the trace's schemas use (`type`,
//! `properties`, `required`, `additionalProperties`, `items`, `enum`, `const`, `oneOf`,
//! `anyOf`, `minimum`, `maximum`, `minItems`, `maxItems`, `$ref` into `$defs`), so the test
//! suite checks every message without a heavy validator crate. CI also compiles the schemas
//! with Ajv in strict mode and validates every golden trace's messages with it.

use serde_json::Value;

/// The first place `v` breaks `schema` (whose root holds any `$defs`), as `path: why`.
pub fn violation(root: &Value, v: &Value) -> Option<String> {
    check(root, root, v, "$")
}

fn type_ok(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "integer" => v.as_i64().is_some() || v.as_u64().is_some(),
        "number" => v.is_number(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        _ => false,
    }
}

fn check(root: &Value, s: &Value, v: &Value, at: &str) -> Option<String> {
    let Some(s) = s.as_object() else {
        return (s == &Value::Bool(false)).then(|| format!("{at}: nothing is allowed here"));
    };
    if let Some(r) = s.get("$ref").and_then(Value::as_str) {
        let name = r.rsplit('/').next().unwrap_or(r);
        let target = root
            .get("$defs")
            .or_else(|| root.get("definitions"))
            .and_then(|d| d.get(name));
        match target {
            Some(t) => {
                if let Some(e) = check(root, t, v, at) {
                    return Some(e);
                }
            }
            None => return Some(format!("{at}: unknown $ref {r}")),
        }
    }
    if let Some(t) = s.get("type") {
        let ok = match t {
            Value::String(t) => type_ok(t, v),
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).any(|t| type_ok(t, v)),
            _ => true,
        };
        if !ok {
            return Some(format!("{at}: {v} is not of type {t}"));
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            return Some(format!("{at}: {v} is not {c}"));
        }
    }
    if let Some(Value::Array(options)) = s.get("enum") {
        if !options.contains(v) {
            return Some(format!("{at}: {v} is not one of {options:?}"));
        }
    }
    for (key, exactly_one) in [("oneOf", true), ("anyOf", false)] {
        if let Some(Value::Array(alts)) = s.get(key) {
            let n = alts
                .iter()
                .filter(|a| check(root, a, v, at).is_none())
                .count();
            if (exactly_one && n != 1) || n == 0 {
                return Some(format!("{at}: {v} matches {n} of the {key} alternatives"));
            }
        }
    }
    if let Some(x) = v.as_f64() {
        if s.get("minimum")
            .and_then(Value::as_f64)
            .is_some_and(|m| x < m)
        {
            return Some(format!("{at}: {x} is below the minimum"));
        }
        if s.get("maximum")
            .and_then(Value::as_f64)
            .is_some_and(|m| x > m)
        {
            return Some(format!("{at}: {x} is above the maximum"));
        }
    }
    if let Some(items) = v.as_array() {
        let n = items.len() as u64;
        if s.get("minItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| n < m)
            || s.get("maxItems")
                .and_then(Value::as_u64)
                .is_some_and(|m| n > m)
        {
            return Some(format!("{at}: {n} items"));
        }
        if let Some(item) = s.get("items") {
            for (i, x) in items.iter().enumerate() {
                if let Some(e) = check(root, item, x, &format!("{at}[{i}]")) {
                    return Some(e);
                }
            }
        }
    }
    if let Some(obj) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        if let Some(Value::Array(req)) = s.get("required") {
            for r in req.iter().filter_map(Value::as_str) {
                if !obj.contains_key(r) {
                    return Some(format!("{at}: missing required '{r}'"));
                }
            }
        }
        for (k, x) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(ps) => {
                    if let Some(e) = check(root, ps, x, &format!("{at}.{k}")) {
                        return Some(e);
                    }
                }
                None => {
                    if s.get("additionalProperties") == Some(&Value::Bool(false)) {
                        return Some(format!("{at}: '{k}' is not allowed"));
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn catches_what_it_claims_to() {
        let s = json!({
            "type": "object",
            "required": ["a"],
            "additionalProperties": false,
            "properties": {
                "a": {"type": "integer", "minimum": 0},
                "b": {"$ref": "#/$defs/Cell"},
                "c": {"oneOf": [{"type": "null"}, {"type": "string", "enum": ["x"]}]}
            },
            "$defs": {"Cell": {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2}}
        });
        assert_eq!(
            violation(&s, &json!({"a": 1, "b": [1, 2], "c": null})),
            None
        );
        assert!(violation(&s, &json!({"b": [1, 2]})).is_some(), "required");
        assert!(violation(&s, &json!({"a": -1})).is_some(), "minimum");
        assert!(violation(&s, &json!({"a": 1.5})).is_some(), "integer");
        assert!(
            violation(&s, &json!({"a": 1, "b": [1]})).is_some(),
            "minItems"
        );
        assert!(
            violation(&s, &json!({"a": 1, "z": 0})).is_some(),
            "additional"
        );
        assert!(
            violation(&s, &json!({"a": 1, "c": "y"})).is_some(),
            "enum in oneOf"
        );
    }
}

//! JSON Schemas every validator takes: `schemars` writes number formats (`uint32`,
//! `double`) that are not part of JSON Schema and that strict validators (Ajv) refuse; here
//! they become the `minimum` and `maximum` they mean.

use serde_json::{Map, Value};

/// `schema` with every non-standard number `format` replaced by its range.
pub fn strict(mut schema: Value) -> Value {
    fix(&mut schema);
    schema
}

fn fix(v: &mut Value) {
    match v {
        Value::Object(o) => {
            if let Some(Value::String(f)) = o.get("format").cloned() {
                let range: Option<(Value, Value)> = match f.as_str() {
                    "uint8" => Some((0.into(), u8::MAX.into())),
                    "uint16" => Some((0.into(), u16::MAX.into())),
                    "uint32" | "uint" => Some((0.into(), u32::MAX.into())),
                    "uint64" => Some((0.into(), u64::MAX.into())),
                    "int8" => Some((i8::MIN.into(), i8::MAX.into())),
                    "int16" => Some((i16::MIN.into(), i16::MAX.into())),
                    "int32" | "int" => Some((i32::MIN.into(), i32::MAX.into())),
                    "int64" => Some((i64::MIN.into(), i64::MAX.into())),
                    "double" | "float" => Some((Value::Null, Value::Null)),
                    _ => None,
                };
                if let Some((lo, hi)) = range {
                    o.remove("format");
                    set_bound(o, "minimum", lo, true);
                    set_bound(o, "maximum", hi, false);
                }
            }
            for x in o.values_mut() {
                fix(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(fix),
        _ => {}
    }
}

/// Sets a bound unless the schema already has a tighter one.
fn set_bound(o: &mut Map<String, Value>, key: &str, bound: Value, lower: bool) {
    if bound.is_null() {
        return;
    }
    let tighter = match (o.get(key).and_then(Value::as_f64), bound.as_f64()) {
        (Some(old), Some(new)) => {
            if lower {
                old >= new
            } else {
                old <= new
            }
        }
        _ => false,
    };
    if !tighter {
        o.insert(key.to_string(), bound);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn formats_become_ranges() {
        let s = strict(json!({
            "properties": {
                "a": {"type": "integer", "format": "uint32", "minimum": 1},
                "b": {"type": "number", "format": "double"},
                "c": {"type": "integer", "format": "int64"}
            }
        }));
        assert_eq!(
            s["properties"]["a"],
            json!({"type": "integer", "minimum": 1, "maximum": 4294967295u64})
        );
        assert_eq!(s["properties"]["b"], json!({"type": "number"}));
        assert_eq!(s["properties"]["c"]["minimum"], json!(i64::MIN));
        assert!(!s.to_string().contains("format"));
    }
}

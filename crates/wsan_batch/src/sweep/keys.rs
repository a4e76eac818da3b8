//! Axis values (lists, ranges, seeds), their cartesian product, and setting a dotted key in
//! a scenario document.

use super::*;

pub(super) fn seeds(file: &str, text: &str, raw: Option<Value>) -> Result<Vec<u64>, ConfigError> {
    const MAX_SEEDS: i64 = MAX_RUNS as i64;
    match raw {
        None => Ok(vec![1]),
        Some(Value::Integer(n)) if (1..=MAX_SEEDS).contains(&n) => Ok((1..=n as u64).collect()),
        Some(Value::Array(a)) if !a.is_empty() && a.len() <= MAX_RUNS => {
            let mut v = Vec::with_capacity(a.len());
            for (i, s) in a.iter().enumerate() {
                match s.as_integer() {
                    Some(n) if n >= 0 => v.push(n as u64),
                    _ => {
                        return Err(err(
                            file,
                            text,
                            &path!["seeds", i],
                            format!("invalid seed {}", shown(s)),
                            Some("a whole number of at least 0".to_string()),
                        ))
                    }
                }
            }
            Ok(v)
        }
        Some(other) => Err(err(
            file,
            text,
            &path!["seeds"],
            format!("invalid value {} for 'seeds'", shown(&other)),
            Some(format!(
                "a count from 1 to {MAX_SEEDS} or a non-empty list of seeds"
            )),
        )),
    }
}

/// Every combination of the axes' values, the first axis varying slowest.
pub(super) fn cartesian(axes: &[Axis]) -> Vec<Point> {
    let mut points: Vec<Point> = vec![Vec::new()];
    for a in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                a.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((a.key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    points
}

pub(super) fn range(t: &toml::Table) -> Result<Vec<Value>, String> {
    let num = |k: &str| -> Result<f64, String> {
        match t.get(k) {
            Some(Value::Float(f)) => Ok(*f),
            Some(Value::Integer(i)) => Ok(*i as f64),
            Some(v) => Err(format!("'{k}' = {} is not a number", shown(v))),
            None => Err(format!("missing '{k}'")),
        }
    };
    if let Some(k) = t
        .keys()
        .find(|k| !["from", "to", "step"].contains(&k.as_str()))
    {
        return Err(format!("unknown key '{}'", excerpt(k, 40)));
    }
    let (from, to, step) = (num("from")?, num("to")?, num("step")?);
    if !(step > 0.0 && from.is_finite() && to.is_finite() && to >= from) {
        return Err("needs from <= to and step > 0".into());
    }
    let n = ((to - from) / step + 1e-9).floor();
    if n.is_nan() || n >= MAX_RANGE_VALUES as f64 {
        return Err(format!(
            "{n:.0} values is too many (at most {MAX_RANGE_VALUES})"
        ));
    }
    let n = n as usize + 1;
    let ints = t.values().all(Value::is_integer);
    Ok((0..n)
        .map(|i| {
            let x = from + step * i as f64;
            if ints {
                Value::Integer(x.round() as i64)
            } else {
                Value::Float((x * 1e9).round() / 1e9)
            }
        })
        .collect())
}

/// An axis key that is not a scenario key but says how to cut the scenario: `fleet.size = N`
/// keeps the first N of the scenario's `[[actors]]`.
pub const FLEET_SIZE: &str = "fleet.size";

/// Applies one axis value to a scenario document: [`FLEET_SIZE`] cuts its actors, any other
/// key is [`set`].
pub(crate) fn apply(doc: &mut Value, key: &str, v: Value) -> Result<(), String> {
    if key != FLEET_SIZE {
        return set(doc, key, v);
    }
    let listed = match doc.get("actors") {
        Some(Value::Array(a)) => a.len(),
        // Without `[[actors]]` a scenario has one actor, with the defaults.
        None => 1,
        Some(_) => return Err("the scenario's 'actors' is not a list of tables".into()),
    };
    let n = match v.as_integer() {
        Some(n) if n >= 1 && n as usize <= listed => n as usize,
        _ => {
            return Err(format!(
                "{} is not a fleet size from 1 to the {listed} actor(s) the scenario lists (fleet.size keeps the first N)",
                shown(&v)
            ))
        }
    };
    if let Some(Value::Array(a)) = doc.get_mut("actors") {
        a.truncate(n);
    }
    Ok(())
}

/// Sets `key` (dotted; numbers index arrays) in a TOML document, creating tables as needed.
fn set(doc: &mut Value, key: &str, v: Value) -> Result<(), String> {
    let parts = undotted(key);
    let mut cur = doc;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match (cur, part) {
            (Value::Table(t), Seg::Key(k)) => {
                if last {
                    t.insert(k.clone(), v);
                    return Ok(());
                }
                t.entry(k.clone()).or_insert_with(|| {
                    if matches!(parts[i + 1], Seg::Index(_)) {
                        Value::Array(vec![Value::Table(toml::Table::new())])
                    } else {
                        Value::Table(toml::Table::new())
                    }
                })
            }
            (Value::Table(t), Seg::Index(n)) => {
                let n = n.to_string();
                if last {
                    t.insert(n, v);
                    return Ok(());
                }
                t.entry(n)
                    .or_insert_with(|| Value::Table(toml::Table::new()))
            }
            (Value::Array(a), Seg::Index(n)) => {
                let len = a.len();
                let item = a
                    .get_mut(*n)
                    .ok_or_else(|| format!("index {n} is past the {len} entries of the list"))?;
                if last {
                    *item = v;
                    return Ok(());
                }
                item
            }
            (Value::Array(_), Seg::Key(k)) => {
                return Err(format!("'{}' is not an index into a list", excerpt(k, 40)))
            }
            (other, seg) => {
                return Err(format!(
                    "'{}' is inside {}, not a table",
                    excerpt(&dotted(std::slice::from_ref(seg)), 40),
                    other.type_str()
                ))
            }
        };
    }
    Ok(())
}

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

/// An axis key that is not a scenario key but sets the deployment's density, sensors per
/// km²: a `uniform` deployment's `count`, a `poisson` one's `density_per_km2`, a
/// `triangular` one's `spacing_m`; the grid's deployments take only their own.
pub const SENSOR_DENSITY: &str = "sensors.per_km2";

/// The deployment keys [`SENSOR_DENSITY`] stands for, left out to read the grid alone.
const DEPLOYMENT_KEYS: [&str; 5] = [
    "deployment",
    "count",
    "density_per_km2",
    "spacing_m",
    "positions",
];

/// A copy of `doc` without its deployment keys (so the grid parses on its own), and the
/// deployment `doc` names (`grid-centre` if none).
pub(crate) fn without_deployment(doc: &Value) -> (Value, String) {
    let mut bare = doc.clone();
    let mut name = "grid-centre".to_string();
    if let Some(Value::Table(s)) = bare.get_mut("sensors") {
        if let Some(Value::String(d)) = s.get("deployment") {
            name = d.clone();
        }
        for k in DEPLOYMENT_KEYS {
            s.remove(k);
        }
    }
    (bare, name)
}

/// Sets [`SENSOR_DENSITY`] = `v` on `doc`, whose deployment is `name`, on a grid of `cells`
/// cells of side `l` metres, `rows` x `cols`.
pub(crate) fn set_density(
    doc: &mut Value,
    name: &str,
    v: &Value,
    (rows, cols, l): (u32, u32, f64),
) -> Result<(), String> {
    let rho = match v {
        Value::Integer(i) => *i as f64,
        Value::Float(f) => *f,
        _ => f64::NAN,
    };
    if !(rho.is_finite() && rho > 0.0) {
        return Err(format!(
            "{} is not a density above 0 sensors per km²",
            shown(v)
        ));
    }
    let km2 = f64::from(rows) * f64::from(cols) * l * l / 1e6;
    let own = |n: f64, what: &str| {
        let d = n / km2;
        if (rho - d).abs() <= 1e-9 * d {
            Ok(())
        } else {
            Err(format!(
                "{} per km² for a {name} deployment, which has {what}, {} per km² on this grid (sweep other densities with uniform, poisson or triangular)",
                shown(v),
                (d * 1e6).round() / 1e6
            ))
        }
    };
    match name {
        "uniform" => {
            let n = (rho * km2).round();
            if n < 1.0 {
                return Err(format!(
                    "{} per km² puts no sensor on the grid's {km2} km²",
                    shown(v)
                ));
            }
            set(doc, "sensors.count", Value::Integer(n as i64))
        }
        "poisson" => set(doc, "sensors.density_per_km2", Value::Float(rho)),
        "triangular" => {
            // A triangular lattice at spacing s holds 2 / (√3 s²) sensors per m².
            let s = (2e6 / (3f64.sqrt() * rho)).sqrt();
            set(
                doc,
                "sensors.spacing_m",
                Value::Float((s * 1e9).round() / 1e9),
            )
        }
        "grid-centre" => own(f64::from(rows) * f64::from(cols), "one sensor a cell"),
        "grid-corners" => own(
            f64::from(rows + 1) * f64::from(cols + 1),
            "one sensor at every corner point",
        ),
        _ => Err(format!(
            "{} per km² for a {name} deployment, whose sensors stand where its file says",
            shown(v)
        )),
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(text: &str) -> Value {
        Value::Table(toml::from_str(text).expect("toml"))
    }

    #[test]
    fn a_density_sets_each_deployment_s_own_key() {
        // 20 x 20 cells of 10 m: 0.04 km².
        let dims = (20, 20, 10.0);
        let cases = [
            ("uniform", 5000.0, "count", Value::Integer(200)),
            ("poisson", 5000.0, "density_per_km2", Value::Float(5000.0)),
            // 2 / (√3 s²) = 0.01 per m² at s = 10.746 m.
            (
                "triangular",
                10000.0,
                "spacing_m",
                Value::Float(10.745699318),
            ),
        ];
        for (name, rho, key, want) in cases {
            let mut d = doc(&format!("[sensors]\ndeployment = \"{name}\"\n"));
            set_density(&mut d, name, &Value::Float(rho), dims).expect("sets");
            assert_eq!(d["sensors"][key], want, "{name}");
        }
        // The grid's deployments take their own density only.
        let mut d = doc("");
        assert!(set_density(&mut d, "grid-centre", &Value::Integer(10000), dims).is_ok());
        let e = set_density(&mut d, "grid-centre", &Value::Float(5000.0), dims).expect_err("no");
        assert!(e.contains("one sensor a cell, 10000 per km²"), "{e}");
        assert!(set_density(&mut d, "grid-corners", &Value::Float(11025.0), dims).is_ok());
        assert!(set_density(&mut d, "file", &Value::Float(1.0), dims).is_err());
        assert!(set_density(&mut d, "uniform", &Value::Float(-1.0), dims).is_err());
        assert!(
            set_density(&mut d, "uniform", &Value::Float(1.0), dims).is_err(),
            "no sensor"
        );
    }

    #[test]
    fn the_grid_is_read_without_the_deployment_keys() {
        let d = doc("[grid]\nrows = 3\n[sensors]\ndeployment = \"uniform\"\ncount = 7\nalarm = \"first-only\"\n");
        let (bare, name) = without_deployment(&d);
        assert_eq!(name, "uniform");
        assert_eq!(bare["sensors"].as_table().map(|t| t.len()), Some(1));
        assert_eq!(bare["grid"]["rows"], Value::Integer(3));
        assert_eq!(without_deployment(&doc("")).1, "grid-centre");
    }
}

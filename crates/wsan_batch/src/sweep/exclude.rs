//! Points a sweep leaves out of its cartesian product (`exclude = [...]`): each entry a
//! table of axis keys, each with a value or a list of values; a point that has one of an
//! entry's values on every key it names is left out.

use toml::Value;
use wsan_model::path;
use wsan_model::text::oneline;
use wsan_model::ConfigError;

use super::{err, shown, Axis, Point};

/// The entries of `exclude`, each key with the values it leaves out.
#[derive(Clone, Debug, Default)]
pub(super) struct Exclude(Vec<Vec<(String, Vec<Value>)>>);

/// Two axis values alike: equal, or the same number written as an integer and a float.
fn alike(a: &Value, b: &Value) -> bool {
    let num = |v: &Value| match v {
        Value::Integer(i) => Some(*i as f64),
        Value::Float(f) => Some(*f),
        _ => None,
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

impl Exclude {
    /// Checks `entries` against `axes`: every key an axis, every value one of its values.
    pub(super) fn parse(
        entries: Vec<toml::Table>,
        axes: &[Axis],
        file: &str,
        text: &str,
    ) -> Result<Self, ConfigError> {
        let mut out = Vec::new();
        for (i, entry) in entries.into_iter().enumerate() {
            if entry.is_empty() {
                return Err(err(
                    file,
                    text,
                    &path!["exclude", i],
                    "an empty exclude entry would leave out every point".to_string(),
                    Some("a table of axis keys and the values to leave out, such as { \"sensors.deployment\" = \"grid-centre\", \"sensors.per_km2\" = [5000.0, 20000.0] }".to_string()),
                ));
            }
            let mut keys = Vec::new();
            for (key, v) in entry {
                let at = path!["exclude", i, key.as_str()];
                let Some(axis) = axes.iter().find(|a| a.key == key) else {
                    let names: Vec<String> = axes.iter().map(|a| a.key.clone()).collect();
                    let mut e = err(
                        file,
                        text,
                        &at,
                        format!("exclude names '{}', which is not an axis", oneline(&key)),
                        Some(format!("one of the axes: {}", names.join(", "))),
                    );
                    e.hint = wsan_model::error::did_you_mean(&key, &names)
                        .map(|b| format!("did you mean '{b}'?"));
                    return Err(e);
                };
                let values = match v {
                    Value::Array(a) if !a.is_empty() => a,
                    Value::Array(_) => {
                        return Err(err(
                            file,
                            text,
                            &at,
                            format!("exclude gives '{}' no values", oneline(&key)),
                            Some("a value of the axis, or a non-empty list of them".to_string()),
                        ))
                    }
                    one => vec![one],
                };
                for v in &values {
                    if !axis.values.iter().any(|x| alike(x, v)) {
                        let have: Vec<String> = axis.values.iter().map(shown).collect();
                        return Err(err(
                            file,
                            text,
                            &at,
                            format!(
                                "exclude leaves out '{}' = {}, which is not one of the axis's values",
                                oneline(&key),
                                shown(v)
                            ),
                            Some(format!("one of: {}", have.join(", "))),
                        ));
                    }
                }
                keys.push((key, values));
            }
            out.push(keys);
        }
        Ok(Exclude(out))
    }

    /// Whether point `p` is left out.
    pub(super) fn leaves_out(&self, p: &Point) -> bool {
        self.0.iter().any(|entry| {
            entry.iter().all(|(key, values)| {
                p.iter()
                    .find(|(k, _)| k == key)
                    .is_some_and(|(_, v)| values.iter().any(|x| alike(x, v)))
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::Sweep;

    const SCENARIO: &str = "[grid]\nrows = 20\ncols = 20\ncell_size_m = 10.0\n[[actors]]\n";

    fn parse(rest: &str) -> Result<Sweep, wsan_model::ConfigError> {
        let text = format!(
            "scenario = \"s.toml\"\nseeds = 2\n{rest}\n[axes]\n\"sensors.deployment\" = [\"grid-centre\", \"uniform\", \"poisson\"]\n\"sensors.per_km2\" = [5000.0, 10000.0, 20000]\n"
        );
        Sweep::parse(&text, "sweep.toml", &mut |_: &str| Ok(SCENARIO.to_string()))
    }

    /// The grid takes only its own density: leaving out its other two leaves 7 of the 9
    /// points, in the product's order (axes by key, values as listed), each with every
    /// seed; an integer and a float of the same number are alike.
    #[test]
    fn excluded_points_are_left_out_of_the_run_list() {
        let all = parse("");
        assert!(all.is_err(), "the grid at 5000 / km² is refused");
        let s = parse(
            "exclude = [{ \"sensors.deployment\" = \"grid-centre\", \"sensors.per_km2\" = [5000, 20000.0] }]",
        )
        .expect("sweep");
        assert_eq!(s.len(), 7 * 2);
        let names: Vec<String> = (0..7)
            .map(|i| {
                let p = s.point(i);
                format!("{} {}", p[0].1, p[1].1)
            })
            .collect();
        assert_eq!(
            names,
            [
                "\"grid-centre\" 10000.0",
                "\"uniform\" 5000.0",
                "\"uniform\" 10000.0",
                "\"uniform\" 20000",
                "\"poisson\" 5000.0",
                "\"poisson\" 10000.0",
                "\"poisson\" 20000"
            ]
        );
    }

    /// Each wrong entry is refused in one line naming it.
    #[test]
    fn a_wrong_exclude_is_refused_naming_it() {
        for (rest, says) in [
            ("exclude = [{}]", "empty exclude entry"),
            (
                "exclude = [{ \"sensors.deploymnt\" = \"uniform\" }]",
                "not an axis",
            ),
            (
                "exclude = [{ \"sensors.per_km2\" = 7.0 }]",
                "not one of the axis's values",
            ),
            ("exclude = [{ \"sensors.per_km2\" = [] }]", "no values"),
            (
                "exclude = [{ \"sensors.per_km2\" = [5000.0, 10000.0, 20000.0] }]",
                "every point",
            ),
            ("exclude = [3]", "expected a table"),
        ] {
            let e = parse(rest).expect_err(rest);
            let line = e.to_string();
            assert!(line.contains(says), "{rest}: {line}");
            assert_eq!(line.lines().count(), 1, "{line}");
            assert!(line.contains("sweep.toml"), "{line}");
        }
        let e = parse("exclude = [{ \"sensors.deploymnt\" = \"uniform\" }]").expect_err("typo");
        assert_eq!(
            e.hint.as_deref(),
            Some("did you mean 'sensors.deployment'?")
        );
    }
}

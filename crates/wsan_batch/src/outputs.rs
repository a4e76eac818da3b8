//! The results of a batch, written from the journal in run-list order: `runs.csv` (a row per
//! run), `columns.json` (what every column means), `summary.json` and `summary.csv` (the
//! statistics of every metric at every axis point). The same bytes for any `--jobs`, and
//! after `wsan merge` of shards.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use wsan_model::stats::{stat, Stat};

use crate::metrics::{self, values, Column, Kind, NUMERIC};
use crate::{write_atomic, BatchError, RunResult, Sweep};

/// A number as a `runs.csv` cell of a float column: always with a decimal point or an
/// exponent, so every reader takes the whole column for floats.
fn float(x: f64) -> String {
    format!("{x:?}")
}

/// A TOML value as a CSV cell.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn value_kind(v: &toml::Value) -> Kind {
    match v {
        toml::Value::Integer(_) => Kind::Int,
        toml::Value::Float(_) => Kind::Float,
        toml::Value::Boolean(_) => Kind::Bool,
        _ => Kind::String,
    }
}

/// Every column of `runs.csv`, in order.
pub fn columns(sweep: &Sweep) -> Vec<Column> {
    let mut out = vec![Column {
        name: "run".into(),
        kind: Kind::Int,
        unit: None,
        meaning: "index in the run list (axes in key order, the first slowest, seeds innermost)"
            .into(),
    }];
    for a in &sweep.axes {
        let kinds: Vec<Kind> = a.values.iter().map(value_kind).collect();
        let kind = if kinds.iter().all(|k| *k == kinds[0]) {
            kinds[0]
        } else if kinds.iter().all(|k| matches!(k, Kind::Int | Kind::Float)) {
            Kind::Float
        } else {
            Kind::String
        };
        out.push(Column {
            name: a.key.clone(),
            kind,
            unit: None,
            meaning: format!("the sweep's axis '{}'", a.key),
        });
    }
    out.push(Column {
        name: "seed".into(),
        kind: Kind::Int,
        unit: None,
        meaning: "the run's seed".into(),
    });
    for (name, kind, unit, meaning) in NUMERIC {
        out.push(Column {
            name: name.into(),
            kind,
            unit,
            meaning: meaning.into(),
        });
    }
    out.push(Column {
        name: "success".into(),
        kind: Kind::Bool,
        unit: None,
        meaning: "every fire out and every plan reached its goal".into(),
    });
    out.push(Column {
        name: "failure".into(),
        kind: Kind::String,
        unit: None,
        meaning: "why not: livelock, no-free-neighbour, unreachable, no-alarm or still-burning"
            .into(),
    });
    out.push(Column {
        name: "failure_goal".into(),
        kind: Kind::String,
        unit: None,
        meaning: "for a planner failure, what the failed plan was for: fire or home".into(),
    });
    out
}

/// One axis point of `summary.json`.
#[derive(Serialize)]
struct PointSummary<'a> {
    point: BTreeMap<&'a str, &'a toml::Value>,
    runs: usize,
    success_rate: f64,
    /// Wilson's 95% score interval of the success rate.
    success_ci95: [f64; 2],
    failures: BTreeMap<String, usize>,
    metrics: BTreeMap<&'static str, Option<Stat>>,
}

/// `summary.json`.
#[derive(Serialize)]
struct Summary<'a> {
    wsan_version: &'static str,
    sweep: &'a str,
    sweep_digest: String,
    runs: usize,
    points: Vec<PointSummary<'a>>,
}

fn round(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// Writes every output file for `results` (in run-list order).
pub fn write(sweep: &Sweep, dir: &Path, results: &[RunResult]) -> Result<(), BatchError> {
    let cols = columns(sweep);
    let kinds: Vec<Kind> = cols.iter().map(|c| c.kind).collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |e: csv::Error| BatchError::io(&dir.join("runs.csv"), std::io::Error::other(e));
    w.write_record(cols.iter().map(|c| c.name.as_str()))
        .map_err(csv_err)?;
    let axes = sweep.axes.len();
    for r in results {
        let spec = sweep.run(r.index);
        let mut row = vec![r.index.to_string()];
        for (i, (_, v)) in sweep.point(spec.point).iter().enumerate() {
            row.push(match (kinds[1 + i], v) {
                (Kind::Float, toml::Value::Integer(n)) => float(*n as f64),
                (Kind::Float, toml::Value::Float(x)) => float(*x),
                _ => value_text(v),
            });
        }
        row.push(r.seed.to_string());
        for (k, v) in values(&r.metrics).iter().enumerate() {
            row.push(match (v, NUMERIC[k].1) {
                (None, _) => String::new(),
                (Some(x), Kind::Float) => float(*x),
                (Some(x), _) => format!("{}", *x as u64),
            });
        }
        row.push(r.metrics.success.to_string());
        row.push(r.metrics.failure.clone().unwrap_or_default());
        row.push(r.metrics.failure_goal.clone().unwrap_or_default());
        debug_assert_eq!(row.len(), 1 + axes + 1 + NUMERIC.len() + 3);
        w.write_record(&row).map_err(csv_err)?;
    }
    let csv = w.into_inner().map_err(|e| csv_err(e.into_error().into()))?;
    write_atomic(&dir.join("runs.csv"), &csv)?;
    let mut json = serde_json::to_vec_pretty(&cols).map_err(BatchError::json)?;
    json.push(b'\n');
    write_atomic(&dir.join("columns.json"), &json)?;

    // Per axis point, in run-list order (the runs of a point are consecutive).
    let mut points = Vec::new();
    let mut long = csv::Writer::from_writer(Vec::new());
    let long_err =
        |e: csv::Error| BatchError::io(&dir.join("summary.csv"), std::io::Error::other(e));
    let mut header: Vec<&str> = sweep.axes.iter().map(|a| a.key.as_str()).collect();
    header.extend([
        "metric",
        "count",
        "mean",
        "sd",
        "ci95_low",
        "ci95_high",
        "min",
        "max",
    ]);
    long.write_record(&header).map_err(long_err)?;
    let mut i = 0;
    while i < results.len() {
        let p = sweep.run(results[i].index).point;
        let mut j = i;
        while j < results.len() && sweep.run(results[j].index).point == p {
            j += 1;
        }
        let runs = &results[i..j];
        let per: Vec<[Option<f64>; metrics::NUMERIC.len()]> =
            runs.iter().map(|r| values(&r.metrics)).collect();
        let mut metrics = BTreeMap::new();
        let mut rows: Vec<(&str, Option<Stat>)> = Vec::new();
        for (k, (name, ..)) in NUMERIC.iter().enumerate() {
            let xs: Vec<f64> = per.iter().filter_map(|v| v[k]).collect();
            let s = stat(&xs);
            rows.push((name, s.clone()));
            metrics.insert(*name, s);
        }
        let ok: Vec<f64> = runs
            .iter()
            .map(|r| f64::from(u8::from(r.metrics.success)))
            .collect();
        let success = wsan_model::stats::proportion(&ok);
        let success_ci95 = success.as_ref().and_then(|s| s.ci95).unwrap_or([0.0, 1.0]);
        rows.push(("success", success));
        let mut failures = BTreeMap::new();
        for r in runs {
            if let Some(f) = &r.metrics.failure {
                *failures.entry(f.clone()).or_insert(0) += 1;
            }
        }
        let values_of_point = sweep.point(p);
        for (name, s) in rows {
            let mut row: Vec<String> = values_of_point.iter().map(|(_, v)| value_text(v)).collect();
            row.push(name.to_string());
            match s {
                Some(s) => {
                    let opt = |x: Option<f64>| x.map_or(String::new(), float);
                    row.extend([
                        s.count.to_string(),
                        float(s.mean),
                        opt(s.sd),
                        opt(s.ci95.map(|c| c[0])),
                        opt(s.ci95.map(|c| c[1])),
                        float(s.min),
                        float(s.max),
                    ]);
                }
                None => row.extend(
                    ["0".to_string()]
                        .into_iter()
                        .chain(std::iter::repeat_n(String::new(), 6)),
                ),
            }
            long.write_record(&row).map_err(long_err)?;
        }
        points.push(PointSummary {
            point: values_of_point
                .iter()
                .map(|(k, v)| (k.as_str(), v))
                .collect(),
            runs: runs.len(),
            success_rate: round(ok.iter().sum::<f64>() / runs.len() as f64),
            success_ci95,
            failures,
            metrics,
        });
        i = j;
    }
    let long = long
        .into_inner()
        .map_err(|e| long_err(e.into_error().into()))?;
    write_atomic(&dir.join("summary.csv"), &long)?;
    let summary = Summary {
        wsan_version: env!("CARGO_PKG_VERSION"),
        sweep: &sweep.file,
        sweep_digest: crate::digest(sweep),
        runs: results.len(),
        points,
    };
    let mut json = serde_json::to_vec_pretty(&summary).map_err(BatchError::json)?;
    json.push(b'\n');
    write_atomic(&dir.join("summary.json"), &json)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_cells_always_read_as_floats() {
        assert_eq!(float(2.0), "2.0");
        assert_eq!(float(0.125), "0.125");
        assert!(float(1e-7).contains('e'));
    }
}

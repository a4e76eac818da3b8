//! Aggregates per axis point: count, mean, standard deviation, 95% confidence interval,
//! min, max, and success rate.

use serde::Serialize;

use crate::{Metrics, RunResult};

/// The numeric metrics, in column order.
pub const METRICS: [&str; 14] = [
    "detection_latency_s",
    "alarm_latency_s",
    "sent",
    "delivered",
    "duplicates",
    "lost",
    "path_moves",
    "path_length",
    "optimal_length",
    "stretch",
    "extinguish_s",
    "return_s",
    "burned_cells",
    "burned_extent_cells",
];

/// A run's metrics as numbers, in [`METRICS`] order (`None`: not defined for that run).
pub fn values(m: &Metrics) -> [Option<f64>; 14] {
    let u = |x: u64| Some(x as f64);
    [
        m.detection_latency_s,
        m.alarm_latency_s,
        u(m.sent),
        u(m.delivered),
        u(m.duplicates),
        u(m.lost),
        m.path_moves.map(|x| x as f64),
        m.path_length,
        m.optimal_length,
        m.stretch,
        m.extinguish_s,
        m.return_s,
        u(m.burned_cells),
        u(m.burned_extent_cells),
    ]
}

/// Axis values of one point, in axis order.
pub type Point = Vec<(String, toml::Value)>;

/// Statistics of one metric at one point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// Runs where the metric is defined.
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one run).
    pub sd: f64,
    /// 95% confidence interval of the mean, `mean ± t · sd / √n` (Student's t).
    pub ci95: [f64; 2],
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// One axis point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointSummary {
    /// Axis values.
    pub point: Vec<(String, toml::Value)>,
    /// Runs (seeds).
    pub runs: usize,
    /// Share of successful runs.
    pub success_rate: f64,
    /// Runs by failure reason.
    pub failures: Vec<(String, usize)>,
    /// Per metric.
    pub metrics: Vec<(String, Option<Stat>)>,
}

/// Two-sided 95% Student's t quantile for `df` degrees of freedom.
fn t95(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => 0.0,
        1..=30 => T[df - 1],
        31..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

fn round(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// The statistics of some numbers (`None` if there are none).
pub fn stat(xs: &[f64]) -> Option<Stat> {
    let n = xs.len();
    if n == 0 {
        return None;
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = if n > 1 {
        xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    let sd = var.sqrt();
    let half = t95(n - 1) * sd / (n as f64).sqrt();
    Some(Stat {
        count: n,
        mean: round(mean),
        sd: round(sd),
        ci95: [round(mean - half), round(mean + half)],
        min: xs.iter().copied().fold(f64::INFINITY, f64::min),
        max: xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// Groups results (in run-list order) by axis point and summarises each.
pub fn summarise(results: &[RunResult]) -> Vec<PointSummary> {
    let mut out: Vec<PointSummary> = Vec::new();
    let mut groups: Vec<(&Point, Vec<&RunResult>)> = Vec::new();
    for r in results {
        match groups.iter_mut().find(|(p, _)| **p == r.point) {
            Some((_, v)) => v.push(r),
            None => groups.push((&r.point, vec![r])),
        }
    }
    for (point, runs) in groups {
        let per: Vec<[Option<f64>; 14]> = runs.iter().map(|r| values(&r.metrics)).collect();
        let metrics = METRICS
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let xs: Vec<f64> = per.iter().filter_map(|v| v[k]).collect();
                (name.to_string(), stat(&xs))
            })
            .collect();
        let mut failures: Vec<(String, usize)> = Vec::new();
        for r in &runs {
            if let Some(f) = &r.metrics.failure {
                match failures.iter_mut().find(|(n, _)| n == f) {
                    Some((_, c)) => *c += 1,
                    None => failures.push((f.clone(), 1)),
                }
            }
        }
        failures.sort();
        let ok = runs.iter().filter(|r| r.metrics.success).count();
        out.push(PointSummary {
            success_rate: round(ok as f64 / runs.len() as f64),
            runs: runs.len(),
            point: point.clone(),
            failures,
            metrics,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_known_numbers() {
        let s = stat(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).expect("some");
        assert_eq!(s.count, 8);
        assert_eq!(s.mean, 5.0);
        assert!((s.sd - 2.138089935).abs() < 1e-6);
        assert!((s.ci95[0] - (5.0 - 2.365 * s.sd / 8f64.sqrt())).abs() < 1e-6);
        assert_eq!((s.min, s.max), (2.0, 9.0));
        assert_eq!(stat(&[]), None);
        assert_eq!(
            stat(&[3.0]).map(|s| (s.sd, s.ci95)),
            Some((0.0, [3.0, 3.0]))
        );
    }
}

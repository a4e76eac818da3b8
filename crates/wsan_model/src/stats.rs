//! Statistics of some numbers, as `summary.json` and the plots report them: count, mean,
//! sample standard deviation, the 95% confidence interval of the mean with Student's t
//! (from `statrs`) — or, for 0/1 numbers such as success, Wilson's score interval of the
//! proportion — min and max.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Statistics of one metric at one point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// How many numbers (runs where the metric is defined).
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation; `None` with fewer than two numbers.
    pub sd: Option<f64>,
    /// 95% confidence interval of the mean, `mean ± t · sd / √n` (Student's t with n − 1
    /// degrees of freedom); `None` with fewer than two numbers.
    pub ci95: Option<[f64; 2]>,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// The two-sided 95% quantile of Student's t with `df` degrees of freedom (`df` ≥ 1).
///
/// `statrs` loses precision at very many degrees of freedom (7·10⁻⁶ off at 10⁵); past
/// 1000 the Cornish–Fisher expansion around the normal quantile z (Abramowitz & Stegun
/// 26.7.5) to the ν⁻³ term is used instead, which agrees with `statrs` to 10⁻¹² at 1000
/// and only gets better.
pub fn t95(df: usize) -> f64 {
    const LARGE: usize = 1000;
    if df > LARGE {
        let z = statrs::distribution::Normal::standard().inverse_cdf(0.975);
        let v = df as f64;
        return z
            + (z.powi(3) + z) / (4.0 * v)
            + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
            + (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z)
                / (384.0 * v * v * v);
    }
    StudentsT::new(0.0, 1.0, df as f64)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(f64::NAN)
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
    let (sd, ci95) = if n > 1 {
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let sd = var.sqrt();
        let half = t95(n - 1) * sd / (n as f64).sqrt();
        (
            Some(round(sd)),
            Some([round(mean - half), round(mean + half)]),
        )
    } else {
        (None, None)
    };
    Some(Stat {
        count: n,
        mean: round(mean),
        sd,
        ci95,
        min: xs.iter().copied().fold(f64::INFINITY, f64::min),
        max: xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// The statistics of 0/1 numbers (a success rate): as [`stat`], except that the 95%
/// interval is Wilson's score interval for a proportion, which stays within [0, 1] and is
/// not empty at 0% or 100% (Student's t around the mean does neither). Defined from one run.
pub fn proportion(xs: &[f64]) -> Option<Stat> {
    let mut s = stat(xs)?;
    let k = xs.iter().filter(|x| **x >= 0.5).count() as u64;
    let [lo, hi] = wilson95(k, xs.len() as u64);
    s.ci95 = Some([round(lo), round(hi)]);
    Some(s)
}

/// Wilson's 95% score interval for `k` successes in `n` trials (`n` ≥ 1): with p = k/n and
/// z the normal 97.5% quantile, `(p + z²/2n ± z·√(p(1−p)/n + z²/4n²)) / (1 + z²/n)`.
pub fn wilson95(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = statrs::distribution::Normal::standard().inverse_cdf(0.975);
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let centre = p + z2 / (2.0 * n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let d = 1.0 + z2 / n;
    [
        ((centre - half) / d).max(0.0),
        ((centre + half) / d).min(1.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_proportions_interval_is_wilsons_and_stays_in_zero_one() {
        // Wilson (1927): 0 of 10 → [0, 0.2775], 10 of 10 → [0.7225, 1], 5 of 10 →
        // [0.2366, 0.7634] (as R's prop.test without continuity correction, and
        // statsmodels' proportion_confint(method="wilson")).
        let near =
            |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4;
        assert!(
            near(wilson95(0, 10), [0.0, 0.27753]),
            "{:?}",
            wilson95(0, 10)
        );
        assert!(
            near(wilson95(10, 10), [0.72247, 1.0]),
            "{:?}",
            wilson95(10, 10)
        );
        assert!(
            near(wilson95(5, 10), [0.23659, 0.76341]),
            "{:?}",
            wilson95(5, 10)
        );
        assert!(
            near(wilson95(195, 200), [0.94277, 0.98928]),
            "{:?}",
            wilson95(195, 200)
        );
        let all = proportion(&[1.0; 20]).expect("some");
        let ci = all.ci95.expect("an interval at 100%");
        assert!(ci[0] < 1.0 && ci[1] == 1.0, "{ci:?}");
        let one = proportion(&[1.0]).expect("one run");
        assert!(one.ci95.is_some(), "defined from one run");
        // Student's t around 19 of 20 goes above 1; Wilson's does not.
        let mut xs = vec![1.0; 19];
        xs.push(0.0);
        assert!(stat(&xs).expect("s").ci95.expect("t")[1] > 1.0);
        assert!(proportion(&xs).expect("s").ci95.expect("w")[1] <= 1.0);
    }

    #[test]
    fn statistics_of_known_numbers() {
        let s = stat(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).expect("some");
        assert_eq!(s.count, 8);
        assert_eq!(s.mean, 5.0);
        let sd = s.sd.expect("two or more");
        assert!((sd - 2.138089935).abs() < 1e-6);
        let ci = s.ci95.expect("two or more");
        assert!((ci[0] - (5.0 - 2.364624 * sd / 8f64.sqrt())).abs() < 1e-6);
        assert_eq!((s.min, s.max), (2.0, 9.0));
        assert_eq!(stat(&[]), None);
        let one = stat(&[3.0]).expect("one");
        assert_eq!((one.sd, one.ci95), (None, None), "no spread from one run");
    }

    #[test]
    fn t_quantiles_are_exact_not_tabled() {
        // At 31 degrees of freedom a table with one row for 31..60 says 2.000.
        assert!((t95(31) - 2.039513).abs() < 1e-6, "{}", t95(31));
        assert!((t95(1) - 12.706205).abs() < 1e-5);
        assert!((t95(1_000_000) - 1.959966).abs() < 1e-6);
        // Both sides of the switch to the expansion agree.
        assert!((t95(1000) - 1.962339081).abs() < 1e-9);
        assert!((t95(3000) - 1.960755055).abs() < 1e-9);
        assert!((t95(100_000) - 1.959987708).abs() < 1e-8);
    }
}

//! Each sensor's part of the ground, by bucket order, kept in the runs it was found in: a
//! decay found by several helpers keeps their runs as they are instead of copying them out
//! into one table.

use std::ops::{Index, IndexMut};

/// The parts, m²: run after run, in bucket order.
#[derive(Clone, Debug, Default)]
pub(super) struct Parts {
    runs: Vec<Vec<f64>>,
    /// Where each run starts in bucket order (one more entry than runs).
    cuts: Vec<usize>,
}

impl Parts {
    /// The parts in one run.
    pub(super) fn whole(part: Vec<f64>) -> Self {
        Self::in_runs(vec![part])
    }

    /// The parts in these runs, one after another.
    pub(super) fn in_runs(runs: Vec<Vec<f64>>) -> Self {
        let mut cuts = Vec::with_capacity(runs.len() + 1);
        cuts.push(0);
        for r in &runs {
            cuts.push(cuts[cuts.len() - 1] + r.len());
        }
        Parts { runs, cuts }
    }

    /// Their sum, added in bucket order.
    pub(super) fn sum(&self) -> f64 {
        self.runs.iter().flatten().sum()
    }

    /// The run and the place in it of the part `m`-th in bucket order.
    #[inline]
    fn place(&self, m: usize) -> (usize, usize) {
        let k = self.cuts.partition_point(|&c| c <= m) - 1;
        (k, m - self.cuts[k])
    }
}

impl Index<usize> for Parts {
    type Output = f64;

    fn index(&self, m: usize) -> &f64 {
        let (k, j) = self.place(m);
        &self.runs[k][j]
    }
}

impl IndexMut<usize> for Parts {
    fn index_mut(&mut self, m: usize) -> &mut f64 {
        let (k, j) = self.place(m);
        &mut self.runs[k][j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs of any lengths, empty ones among them, read and written as one table, and
    /// summed in the same order, so to the same bits.
    #[test]
    fn parts_in_runs_read_as_one_table() {
        let all: Vec<f64> = (0..40).map(|i| 1.0 / f64::from(i + 3)).collect();
        let runs = vec![
            all[..7].to_vec(),
            Vec::new(),
            all[7..8].to_vec(),
            all[8..31].to_vec(),
            Vec::new(),
            all[31..].to_vec(),
        ];
        let mut parts = Parts::in_runs(runs);
        assert_eq!(parts.sum().to_bits(), all.iter().sum::<f64>().to_bits());
        for (m, &p) in all.iter().enumerate() {
            assert_eq!(parts[m], p, "{m}");
        }
        parts[30] = 9.0;
        parts[31] += 1.0;
        assert_eq!(
            (parts[29], parts[30], parts[31]),
            (all[29], 9.0, all[31] + 1.0)
        );
    }
}

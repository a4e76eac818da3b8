//! Where a run's sensors stand and which cells each one senses: one at every cell centre
//! (the paper's, sensor `i` cell `i`'s), or anywhere the deployment puts them. A sensor
//! senses every cell whose square meets its open sensing disc, and dies of fire in the cell
//! it stands in.

use wsan_model::{Deployment, Scenario};

use crate::lists::{along, starts_in_order, Lists};

/// The sensors of a run.
#[derive(Debug)]
pub(crate) enum Sensing {
    /// One at every cell centre: `watch` the offsets `(dr, dc)` of the cells a sensor's disc
    /// meets, its own first ([`watched`]).
    Grid { watch: Vec<(i32, i32)> },
    /// Sensors standing anywhere.
    Placed(Placed),
}

/// Sensors standing anywhere: where, and the cells each stands in and senses.
#[derive(Debug)]
pub(crate) struct Placed {
    /// Where each stands, metres from the domain's top-left corner (x along the columns):
    /// shared with the kernel's routing.
    pub positions: std::sync::Arc<Vec<(f64, f64)>>,
    /// The cell each stands in, row-major (a sensor on the domain's right or bottom edge
    /// stands in the last column's or row's cell), and the sensors standing in each.
    pub standing: Standing,
    /// The cell side L, the sensing radius in cells, and how many cells from its own a
    /// sensor's disc may meet one: ⌈r / L⌉ (a sensor stands within its cell's square).
    l: f64,
    radius: f64,
    reach: u32,
    rows: u32,
    cols: u32,
    /// The last [`Placed::watchers`].
    seen: Vec<u32>,
}

impl Placed {
    /// The sensors whose disc meets cell `c` (row-major), in increasing order: found among
    /// those standing within [`Placed`]'s reach of it, when it catches fire, rather than
    /// kept for every cell (a table four times the sensors).
    pub fn watchers(&mut self, c: u32) -> &[u32] {
        let (row, col) = (c / self.cols, c % self.cols);
        let k = self.reach;
        self.seen.clear();
        for sr in row.saturating_sub(k)..=(row + k).min(self.rows - 1) {
            for sc in col.saturating_sub(k)..=(col + k).min(self.cols - 1) {
                for s in self.standing.sensors(sr * self.cols + sc) {
                    let (x, y) = self.positions[s as usize];
                    if meets((x / self.l, y / self.l), self.radius, row, col) {
                        self.seen.push(s);
                    }
                }
            }
        }
        self.seen.sort_unstable();
        &self.seen
    }

    /// The cells' starts, when the sensors come in cell order.
    pub fn cell_starts(&self) -> Option<crate::CellStarts> {
        match &self.standing {
            Standing::InOrder { start } => Some(crate::CellStarts {
                rows: self.rows,
                cols: self.cols,
                start: start.clone(),
            }),
            Standing::Listed { .. } => None,
        }
    }
}

/// Which cell each sensor stands in, and which sensors stand in each cell.
#[derive(Debug)]
pub(crate) enum Standing {
    /// Numbered by the cell they stand in (row-major), as sensors dropped at random are:
    /// cell `c`'s are `start[c]..start[c + 1]`.
    InOrder { start: std::sync::Arc<Vec<u32>> },
    /// In any order: each one's cell, and each cell's list.
    Listed { own: Vec<u32>, in_cell: Lists },
}

/// The sensors standing in a cell, in increasing order.
pub(crate) enum Sensors<'a> {
    Run(std::ops::Range<u32>),
    Listed(std::iter::Copied<std::slice::Iter<'a, u32>>),
}

impl Iterator for Sensors<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        match self {
            Sensors::Run(r) => r.next(),
            Sensors::Listed(l) => l.next(),
        }
    }
}

impl Standing {
    /// Where the sensors at `positions` stand on `rows` × `cols` cells of side `l`: a
    /// table of a cell's first sensor when they come in cell order, else both tables.
    fn new(positions: &[(f64, f64)], l: f64, rows: u32, cols: u32) -> Standing {
        let cell = |&p: &(f64, f64)| stands_in(p, l, rows, cols);
        let cells = rows as usize * cols as usize;
        if let Some(start) = starts_in_order(cells, positions.iter().map(|p| cell(p) as usize)) {
            return Standing::InOrder {
                start: std::sync::Arc::new(start),
            };
        }
        let own: Vec<u32> = positions.iter().map(cell).collect();
        Standing::Listed {
            in_cell: Lists::of(cells, &own),
            own,
        }
    }

    /// The cell sensor `i` stands in.
    #[inline]
    pub fn cell(&self, i: u32) -> u32 {
        match self {
            // The last cell whose first sensor is at most i.
            Standing::InOrder { start } => (start.partition_point(|&s| s <= i) - 1) as u32,
            Standing::Listed { own, .. } => own[i as usize],
        }
    }

    /// The sensors standing in cell `c`.
    #[inline]
    pub fn sensors(&self, c: u32) -> Sensors<'_> {
        match self {
            Standing::InOrder { start } => Sensors::Run(start[c as usize]..start[c as usize + 1]),
            Standing::Listed { in_cell, .. } => Sensors::Listed(in_cell.of_cell(c).iter().copied()),
        }
    }

    /// How many sensors.
    pub fn len(&self) -> usize {
        match self {
            Standing::InOrder { start } => start.last().map_or(0, |&n| n as usize),
            Standing::Listed { own, .. } => own.len(),
        }
    }
}

impl Sensing {
    /// The sensors `scn` deploys.
    pub fn new(scn: &Scenario) -> Sensing {
        let l = scn.cell_size_m;
        let r = scn.deployment.sensing_range_m;
        if scn.deployment.deployment == Deployment::GridCentre {
            return Sensing::Grid {
                watch: watched(r / l),
            };
        }
        let positions = crate::coverage::shared_positions(scn);
        let (rows, cols) = (scn.grid.rows(), scn.grid.cols());
        Sensing::Placed(Placed {
            standing: Standing::new(&positions, l, rows, cols),
            positions,
            l,
            radius: r / l,
            reach: (r / l).ceil().min(f64::from(rows.max(cols))) as u32,
            rows,
            cols,
            seen: Vec::new(),
        })
    }

    /// How many sensors, of a grid of `cells`.
    pub fn count(&self, cells: usize) -> usize {
        match self {
            Sensing::Grid { .. } => cells,
            Sensing::Placed(p) => p.standing.len(),
        }
    }
}

/// The cell (row-major) a sensor at `(x, y)` metres stands in, on `rows` × `cols` cells of
/// side `l`: the one whose square holds it, a sensor on a shared side in the cell below or
/// to the right, one on the domain's bottom or right edge in the cell along it.
pub fn stands_in((x, y): (f64, f64), l: f64, rows: u32, cols: u32) -> u32 {
    (along(y, l, rows as usize) * cols as usize + along(x, l, cols as usize)) as u32
}

/// Whether the open disc of radius `r` round `(x, y)` (in cell units) meets cell
/// (`row`, `col`)'s square: the square's nearest point is nearer than `r`.
fn meets((x, y): (f64, f64), r: f64, row: u32, col: u32) -> bool {
    let gap = |v: f64, lo: f64| (lo - v).max(v - (lo + 1.0)).max(0.0);
    let d2 = gap(x, f64::from(col)).powi(2) + gap(y, f64::from(row)).powi(2);
    d2 < r * r * (1.0 - 1e-12)
}

/// The offsets `(dr, dc)` of the cells whose square meets the open disc of radius `r` cells
/// round a cell's centre: its own first, then row by row. A disc that only touches a square
/// (the default range, half a cell, touches its four neighbours' sides) does not meet it.
pub fn watched(r: f64) -> Vec<(i32, i32)> {
    let k = (r + 0.5).ceil().min(1e4) as i32;
    // The sensor at the centre of cell (k, k) of a (2k + 1)-cell square, offsets from it.
    let centre = (f64::from(k) + 0.5, f64::from(k) + 0.5);
    let mut out = vec![(0, 0)];
    for dr in -k..=k {
        for dc in -k..=k {
            if (dr, dc) != (0, 0) && meets(centre, r, (k + dr) as u32, (k + dc) as u32) {
                out.push((dr, dc));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_placed_sensor_senses_the_cells_its_disc_meets_and_stands_in_one() {
        let scn = Scenario::from_toml_str(
            "actors = []\n[grid]\nrows = 4\ncols = 4\ncell_size_m = 10.0\n[sensors]\ndeployment = \"grid-corners\"\nsensing_range_m = 5.0\n",
            "t.toml",
        )
        .expect("valid");
        let Sensing::Placed(mut p) = Sensing::new(&scn) else {
            panic!("placed")
        };
        // 5 x 5 corner points; (0, 0) stands in cell 0, (40, 40) in the last cell.
        assert_eq!(p.standing.len(), 25);
        assert_eq!((p.standing.cell(0), p.standing.cell(24)), (0, 15));
        // The sensor at (10, 10) m is a corner of cells 0, 1, 4 and 5 and senses them.
        let s = 6;
        assert_eq!(p.positions[s], (10.0, 10.0));
        for c in 0..16u32 {
            let sees = p.watchers(c).contains(&(s as u32));
            assert_eq!(sees, [0, 1, 4, 5].contains(&c), "cell {c}");
        }
        // Cell 5's four corners' sensors are 6, 7, 11, 12; 6, on its top-left corner,
        // stands in it.
        assert_eq!(p.watchers(5), &[6, 7, 11, 12]);
        assert_eq!(p.standing.sensors(5).collect::<Vec<_>>(), [6]);
        assert_eq!(Sensing::new(&scn).count(16), 25);
    }

    #[test]
    fn where_sensors_stand_is_known_both_ways_in_cell_order_or_not() {
        // 3 x 4 cells of 10 m; positions in cell order, then the same reversed.
        let sorted: Vec<(f64, f64)> = [
            (1.0, 1.0),
            (2.0, 3.0),
            (35.0, 5.0),
            (40.0, 0.0),
            (15.0, 25.0),
            (40.0, 30.0),
        ]
        .to_vec();
        let mut reversed = sorted.clone();
        reversed.reverse();
        for (pts, in_order) in [(sorted, true), (reversed, false)] {
            let st = Standing::new(&pts, 10.0, 3, 4);
            assert_eq!(matches!(st, Standing::InOrder { .. }), in_order);
            assert_eq!(st.len(), pts.len());
            for (i, &p) in pts.iter().enumerate() {
                assert_eq!(st.cell(i as u32), stands_in(p, 10.0, 3, 4), "sensor {i}");
            }
            for c in 0..12u32 {
                let want: Vec<u32> = (0..pts.len() as u32).filter(|&i| st.cell(i) == c).collect();
                assert_eq!(st.sensors(c).collect::<Vec<_>>(), want, "cell {c}");
            }
        }
    }
}

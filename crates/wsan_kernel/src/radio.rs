//! Who hears whom: for one sensor at every cell centre, lattice offsets within radio range;
//! for sensors that stand anywhere, the geometric graph ([`wsan_world::RadioGraph`]); and
//! which sensors each corner hears.

use wsan_model::Grid;
use wsan_world::RadioGraph;

/// The four corner nodes' points in cell units, `(x, y)` = (column, row) from the grid's
/// top-left corner: (0, 0), (cols, 0), (0, rows), (cols, rows).
pub fn corner_points(rows: u32, cols: u32) -> [(f64, f64); 4] {
    let (r, c) = (f64::from(rows), f64::from(cols));
    [(0.0, 0.0), (c, 0.0), (0.0, r), (c, r)]
}

/// The centre of sensor `i`'s cell in cell units, `(x, y)` as [`corner_points`].
pub fn centre(cols: u32, i: u32) -> (f64, f64) {
    (f64::from(i % cols) + 0.5, f64::from(i / cols) + 0.5)
}

/// The squared distance between two points.
pub fn dist2((ax, ay): (f64, f64), (bx, by): (f64, f64)) -> f64 {
    (ax - bx).powi(2) + (ay - by).powi(2)
}

/// The radio neighbourhood of the sensors.
#[derive(Clone, Debug)]
pub enum Topology {
    /// One sensor at every cell centre.
    Lattice(Lattice),
    /// Sensors that stand anywhere.
    Graph(Graph),
}

/// Sensors that stand anywhere: their graph, where they stand (metres, the world's own
/// table, and the cell side that makes them cell units as [`corner_points`]) and which
/// corners hear each.
#[derive(Clone, Debug)]
pub struct Graph {
    graph: RadioGraph,
    at: std::sync::Arc<Vec<(f64, f64)>>,
    l: f64,
    /// Every sensor some corner hears (a few), in increasing order, with the corners that
    /// hear it (bit `k` for corner `k`): a broadcast looks here rather than at where its
    /// sensor stands, which a graph that keeps lists would read for nothing else.
    cornered: Vec<(u32, u8)>,
}

/// The radio neighbourhood of the grid's cell-centre sensors.
#[derive(Clone, Debug)]
pub struct Lattice {
    rows: u32,
    cols: u32,
    /// `(dr, dc)` of every other sensor within range, row-major.
    offsets: Vec<(i32, i32)>,
    /// The same offsets as steps in the row-major index, for sensors whose whole range lies
    /// inside the grid.
    steps: Vec<i64>,
    /// Largest `|dr|` (and `|dc|`) of an offset.
    k: u32,
    /// Row-major indices of the sensors within range of each corner.
    corner_cells: [Vec<u32>; 4],
    /// How many rows/cols from an edge a sensor can be and still reach a corner.
    reach: u32,
}

/// Every sensor offset from a lattice sensor, in offset order: `Some(id)` inside the grid.
pub struct LatticeNeighbours<'a> {
    offsets: std::slice::Iter<'a, (i32, i32)>,
    r: i64,
    c: i64,
    rows: i64,
    cols: i64,
}

impl Iterator for LatticeNeighbours<'_> {
    type Item = Option<u32>;

    #[inline]
    fn next(&mut self) -> Option<Option<u32>> {
        let &(dr, dc) = self.offsets.next()?;
        let (rr, cc) = (self.r + i64::from(dr), self.c + i64::from(dc));
        let inside = rr >= 0 && cc >= 0 && rr < self.rows && cc < self.cols;
        Some(inside.then(|| (rr * self.cols + cc) as u32))
    }
}

/// A sensor's neighbours, each `Some(id)` (a lattice's offsets past the grid's edge `None`).
pub enum Neighbours<'a> {
    Lattice(LatticeNeighbours<'a>),
    Graph(std::slice::Iter<'a, u32>),
}

impl Iterator for Neighbours<'_> {
    type Item = Option<u32>;

    #[inline]
    fn next(&mut self) -> Option<Option<u32>> {
        match self {
            Neighbours::Lattice(n) => n.next(),
            Neighbours::Graph(n) => n.next().map(|&j| Some(j)),
        }
    }
}

/// A sensor's neighbours when none is past the grid's edge: a lattice's steps from sensor
/// `i`, or the graph's neighbours.
pub enum Inner<'a> {
    Lattice(std::slice::Iter<'a, i64>, i64),
    Graph(std::slice::Iter<'a, u32>),
}

impl Inner<'_> {
    /// Appends `f` of each neighbour to `out`, in the order [`Topology::neighbours`] gives
    /// them: each kind of neighbourhood its own loop, the match taken once.
    #[inline]
    pub fn extend<T>(self, out: &mut Vec<T>, f: impl Fn(u32) -> T) {
        match self {
            Inner::Lattice(steps, i) => out.extend(steps.map(|&d| f((i + d) as u32))),
            Inner::Graph(n) => out.extend(n.map(|&j| f(j))),
        }
    }
}

/// The corners that hear a sensor, in increasing order.
pub struct Corners(u8);

impl Iterator for Corners {
    type Item = u8;

    #[inline]
    fn next(&mut self) -> Option<u8> {
        (self.0 != 0).then(|| {
            let k = self.0.trailing_zeros() as u8;
            self.0 &= self.0 - 1;
            k
        })
    }
}

impl Topology {
    /// The topology of `grid` with cells of side `l` metres and radio range `range_m`: of
    /// one sensor at every cell centre, or of sensors at `positions` (metres), `known`
    /// where each cell's start when they come numbered by cell (the world's table). With
    /// `lists`, a graph keeps each sensor's neighbours listed, rather than searching for
    /// them when asked (the same neighbours either way).
    pub fn new(
        grid: &Grid,
        l: f64,
        range_m: f64,
        positions: Option<std::sync::Arc<Vec<(f64, f64)>>>,
        known: Option<wsan_world::CellStarts>,
        lists: bool,
    ) -> Self {
        let Some(pts) = positions else {
            return Topology::Lattice(Lattice::new(grid, l, range_m));
        };
        let dom = (f64::from(grid.cols()) * l, f64::from(grid.rows()) * l);
        let graph = RadioGraph::shared(pts.clone(), range_m, dom, Some(l), known, lists);
        let mut cornered: Vec<(u32, u8)> = Vec::new();
        for k in 0..4u8 {
            cornered.extend(graph.corner_sensors(k).iter().map(|&i| (i, 1 << k)));
        }
        cornered.sort_unstable();
        cornered.dedup_by(|b, a| {
            let same = a.0 == b.0;
            if same {
                a.1 |= b.1;
            }
            same
        });
        Topology::Graph(Graph {
            graph,
            at: pts,
            l,
            cornered,
        })
    }

    /// Every sensor sensor `i` reaches: on a lattice in offset order, `None` for an offset
    /// past the grid's edge; in a graph in increasing order (`room` is where a graph that
    /// searches for them writes them, kept between calls).
    #[inline]
    pub fn neighbours<'a>(&'a self, i: u32, room: &'a mut Vec<u32>) -> Neighbours<'a> {
        match self {
            Topology::Lattice(t) => Neighbours::Lattice(t.neighbours(i)),
            Topology::Graph(g) => Neighbours::Graph(g.graph.neighbours(i, room).iter()),
        }
    }

    /// Every sensor sensor `i` reaches when none is past the grid's edge (a lattice's all
    /// but a rim of sensors, a graph's all); `None` otherwise. `room` as for
    /// [`Topology::neighbours`].
    #[inline]
    pub fn inner_neighbours<'a>(&'a self, i: u32, room: &'a mut Vec<u32>) -> Option<Inner<'a>> {
        match self {
            Topology::Lattice(t) => t.inner_neighbours(i),
            Topology::Graph(g) => Some(Inner::Graph(g.graph.neighbours(i, room).iter())),
        }
    }

    /// The corners sensor `i` reaches.
    #[inline]
    pub fn corners_of(&self, i: u32) -> Corners {
        match self {
            Topology::Lattice(t) => t.corners_of(i),
            Topology::Graph(g) => g.corners_of(i),
        }
    }

    /// Whether the network of live sensors is sure to be connected while none has died: a
    /// lattice whose range reaches the four orthogonal neighbours (a graph is searched).
    pub fn reaches_orthogonal(&self) -> bool {
        match self {
            Topology::Lattice(t) => t.reaches_orthogonal(),
            Topology::Graph(_) => false,
        }
    }

    /// The sensors corner `k` hears.
    pub fn corner_cells(&self, k: u8) -> &[u32] {
        match self {
            Topology::Lattice(t) => t.corner_cells(k),
            Topology::Graph(g) => g.graph.corner_sensors(k),
        }
    }

    /// Where sensor `i` stands, in cell units `(x, y)` as [`corner_points`] (a lattice
    /// sensor at its cell's centre).
    #[inline]
    pub fn point(&self, i: u32) -> (f64, f64) {
        match self {
            Topology::Lattice(t) => centre(t.cols, i),
            Topology::Graph(g) => {
                let (x, y) = g.at[i as usize];
                (x / g.l, y / g.l)
            }
        }
    }
}

impl Graph {
    /// The corners sensor `i` reaches: none for all but the few some corner hears.
    #[inline]
    fn corners_of(&self, i: u32) -> Corners {
        let at = self.cornered.binary_search_by_key(&i, |&(j, _)| j);
        Corners(at.map_or(0, |m| self.cornered[m].1))
    }
}

impl Lattice {
    /// The topology of `grid` with cells of side `l` metres and radio range `range_m`.
    pub fn new(grid: &Grid, l: f64, range_m: f64) -> Self {
        let (rows, cols) = (grid.rows(), grid.cols());
        // Small relative slack so that a neighbour at exactly the range is in range.
        // A range wider than the grid reaches what the grid's own span reaches: clamp in
        // floating point, before any conversion to an integer can saturate or wrap.
        let span = f64::from(rows.max(cols));
        let cells = (range_m / l).min(2.0 * span);
        let r2 = cells.powi(2) * (1.0 + 1e-12);
        let k = (cells.floor() as i64).min(i64::from(rows.max(cols)));
        let mut offsets = Vec::new();
        for dr in -k..=k {
            for dc in -k..=k {
                if (dr, dc) != (0, 0) && ((dr * dr + dc * dc) as f64) <= r2 {
                    offsets.push((dr as i32, dc as i32));
                }
            }
        }
        let corners = corner_points(rows, cols);
        let reach = ((cells.ceil() as u32).saturating_add(1)).min(rows.max(cols));
        let mut corner_cells: [Vec<u32>; 4] = Default::default();
        for (k, &(cx, cy)) in corners.iter().enumerate() {
            let near_rows: Vec<u32> = if k < 2 {
                (1..=reach.min(rows)).collect()
            } else {
                (rows.saturating_sub(reach) + 1..=rows).collect()
            };
            let near_cols: Vec<u32> = if k % 2 == 0 {
                (1..=reach.min(cols)).collect()
            } else {
                (cols.saturating_sub(reach) + 1..=cols).collect()
            };
            for &r in &near_rows {
                for &c in &near_cols {
                    let (x, y) = (f64::from(c) - 0.5, f64::from(r) - 0.5);
                    if (x - cx).powi(2) + (y - cy).powi(2) <= r2 {
                        corner_cells[k].push((r - 1) * cols + (c - 1));
                    }
                }
            }
            corner_cells[k].sort_unstable();
        }
        let steps = offsets
            .iter()
            .map(|&(dr, dc)| i64::from(dr) * i64::from(cols) + i64::from(dc))
            .collect();
        Self {
            rows,
            cols,
            offsets,
            steps,
            k: k as u32,
            corner_cells,
            reach,
        }
    }

    /// Offsets of the sensors a sensor reaches.
    #[cfg(test)]
    pub fn offsets(&self) -> &[(i32, i32)] {
        &self.offsets
    }

    /// Every sensor offset from sensor `i`, in offset order: `Some(id)` inside the grid.
    #[inline]
    pub fn neighbours(&self, i: u32) -> LatticeNeighbours<'_> {
        LatticeNeighbours {
            offsets: self.offsets.iter(),
            r: i64::from(i / self.cols),
            c: i64::from(i % self.cols),
            rows: i64::from(self.rows),
            cols: i64::from(self.cols),
        }
    }

    /// Every sensor sensor `i` reaches, in offset order, when its whole range lies inside
    /// the grid (as for all but a rim of sensors); `None` otherwise.
    #[inline]
    pub fn inner_neighbours(&self, i: u32) -> Option<Inner<'_>> {
        let (r, c) = (i / self.cols, i % self.cols);
        let inside = r >= self.k && c >= self.k && r + self.k < self.rows && c + self.k < self.cols;
        inside.then(|| Inner::Lattice(self.steps.iter(), i64::from(i)))
    }

    /// The corners sensor `i` reaches.
    #[inline]
    pub fn corners_of(&self, i: u32) -> Corners {
        let (r, c) = (i / self.cols + 1, i % self.cols + 1);
        let near = (r <= self.reach || r + self.reach > self.rows)
            && (c <= self.reach || c + self.reach > self.cols);
        if !near {
            return Corners(0);
        }
        let heard = (0..4u8).filter(|k| self.corner_cells[*k as usize].binary_search(&i).is_ok());
        Corners(heard.fold(0, |m, k| m | 1 << k))
    }

    /// Whether every sensor reaches its four orthogonal neighbours (the range is at least
    /// one cell), so that the lattice of live sensors is connected while none has died.
    pub fn reaches_orthogonal(&self) -> bool {
        self.offsets.contains(&(0, 1))
    }

    /// The sensors corner `k` hears.
    pub fn corner_cells(&self, k: u8) -> &[u32] {
        &self.corner_cells[k as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_range_reaches_eight_neighbours_and_one_corner_cell() {
        let g = Grid::new(20, 20);
        let t = Lattice::new(&g, 10.0, 15.0);
        assert_eq!(t.offsets().len(), 8);
        for k in 0..4 {
            assert_eq!(t.corner_cells(k).len(), 1, "corner {k}");
        }
        assert_eq!(t.corner_cells(0), &[0]);
        assert_eq!(t.corner_cells(1), &[19]);
        assert_eq!(t.corner_cells(2), &[380]);
        assert_eq!(t.corner_cells(3), &[399]);
        assert_eq!(t.corners_of(0).collect::<Vec<_>>(), vec![0]);
        assert_eq!(t.corners_of(1).count(), 0);
    }

    #[test]
    fn inner_neighbours_are_the_neighbours_inside_the_grid() {
        let g = Grid::new(7, 9);
        for range in [10.0, 15.0, 25.0] {
            let t = Lattice::new(&g, 10.0, range);
            let mut inner = 0;
            for i in 0..g.len() as u32 {
                let all: Vec<Option<u32>> = t.neighbours(i).collect();
                if let Some(n) = t.inner_neighbours(i) {
                    inner += 1;
                    let mut v: Vec<Option<u32>> = Vec::new();
                    n.extend(&mut v, Some);
                    assert_eq!(v, all, "sensor {i} at range {range}");
                } else {
                    let (k, (r, c)) = (t.k, (i / 9, i % 9));
                    assert!(r < k || c < k || r + k >= 7 || c + k >= 9, "sensor {i}");
                }
            }
            let k = t.k;
            assert_eq!(inner, (7 - 2 * k) * (9 - 2 * k), "range {range}");
        }
    }

    #[test]
    fn the_lattice_is_the_radio_graph_of_the_cell_centres() {
        // The lattice's offsets are what a geometric graph of sensors at the cell centres
        // gives: a run whose sensors stand anywhere routes over the same rule.
        let (rows, cols, l) = (7, 9, 10.0);
        let g = Grid::new(rows, cols);
        let pts: Vec<(f64, f64)> = (0..rows * cols)
            .map(|i| {
                let (x, y) = centre(cols, i);
                (x * l, y * l)
            })
            .collect();
        let dom = (f64::from(cols) * l, f64::from(rows) * l);
        for range in [10.0, 14.2, 15.0, 25.0, 40.0] {
            let t = Lattice::new(&g, l, range);
            let graph = wsan_world::RadioGraph::new(&pts, range, dom);
            let mut room = Vec::new();
            for i in 0..rows * cols {
                let mut lattice: Vec<u32> = t.neighbours(i).flatten().collect();
                lattice.sort_unstable();
                assert_eq!(
                    lattice,
                    graph.neighbours(i, &mut room),
                    "sensor {i}, range {range}"
                );
            }
            for k in 0..4 {
                assert_eq!(
                    t.corner_cells(k),
                    graph.corner_sensors(k),
                    "corner {k}, range {range}"
                );
            }
        }
    }

    #[test]
    fn sensors_that_stand_anywhere_hear_their_graph_s_neighbours_and_corners() {
        let g = Grid::new(4, 6);
        let pts = [
            (1.0, 1.0),
            (12.0, 3.0),
            (25.0, 14.0),
            (59.0, 39.5),
            (50.0, 33.0),
        ];
        let t = Topology::new(
            &g,
            10.0,
            12.0,
            Some(std::sync::Arc::new(pts.to_vec())),
            None,
            false,
        );
        let graph = RadioGraph::new(&pts, 12.0, (60.0, 40.0));
        let (mut room, mut theirs) = (Vec::new(), Vec::new());
        for i in 0..pts.len() as u32 {
            let n: Vec<u32> = t.neighbours(i, &mut room).flatten().collect();
            assert_eq!(n, graph.neighbours(i, &mut theirs));
            let mut inner = Vec::new();
            t.inner_neighbours(i, &mut room)
                .expect("no edge in a graph")
                .extend(&mut inner, |j| j);
            assert_eq!(inner, n);
            let heard: Vec<u8> = (0..4)
                .filter(|&k| graph.corner_sensors(k).contains(&i))
                .collect();
            assert_eq!(t.corners_of(i).collect::<Vec<_>>(), heard, "sensor {i}");
            let (x, y) = pts[i as usize];
            assert_eq!(t.point(i), (x / 10.0, y / 10.0));
        }
        assert_eq!(t.corners_of(0).collect::<Vec<_>>(), vec![0]);
        assert_eq!(t.corners_of(3).collect::<Vec<_>>(), vec![3]);
        assert!(!t.reaches_orthogonal());
        // Cell centres: the lattice's own answers.
        let lattice = Topology::new(&g, 10.0, 15.0, None, None, false);
        assert_eq!(lattice.point(7), (1.5, 1.5));
        assert!(lattice.reaches_orthogonal());
    }

    #[test]
    fn sensors_dropped_at_random_hear_the_graph_s_neighbours_and_corners() {
        // Numbered by cell, as random drops are: neighbours searched for over the cells.
        let (g, l, range) = (Grid::new(12, 20), 10.0, 16.0);
        let mut d =
            wsan_world::rng::Streams::new(3).stream(wsan_world::rng::Purpose::RADIO_LOSS, 0, 0);
        let mut pts: Vec<(f64, f64)> = (0..2400)
            .map(|_| (d.unit() * 200.0, d.unit() * 120.0))
            .collect();
        pts.push((0.0, 0.0));
        pts.push((200.0, 120.0));
        pts.sort_by_key(|&p| wsan_world::stands_in(p, l, 12, 20));
        let listed = RadioGraph::new(&pts, range, (200.0, 120.0));
        let (mut room, mut theirs) = (Vec::new(), Vec::new());
        let mut near_corners = 0;
        let shared = std::sync::Arc::new(pts.clone());
        // Where each cell's sensors start, as the world hands it over.
        let mut start = vec![0u32; 12 * 20 + 1];
        for &p in &pts {
            start[wsan_world::stands_in(p, l, 12, 20) as usize + 1] += 1;
        }
        for c in 0..12 * 20 {
            start[c + 1] += start[c];
        }
        let known = wsan_world::CellStarts {
            rows: 12,
            cols: 20,
            start: std::sync::Arc::new(start),
        };
        for (t, i) in [(false, None), (true, None), (false, Some(known))]
            .map(|(lists, known)| Topology::new(&g, l, range, Some(shared.clone()), known, lists))
            .iter()
            .flat_map(|t| (0..pts.len() as u32).map(move |i| (t, i)))
        {
            let want = listed.neighbours(i, &mut theirs).to_vec();
            let n: Vec<u32> = t.neighbours(i, &mut room).flatten().collect();
            assert_eq!(n, want, "sensor {i}");
            let mut inner = Vec::new();
            t.inner_neighbours(i, &mut room)
                .expect("no edge in a graph")
                .extend(&mut inner, |j| j);
            assert_eq!(inner, want, "sensor {i}, searched into a room");
            let heard: Vec<u8> = (0..4)
                .filter(|&k| listed.corner_sensors(k).contains(&i))
                .collect();
            near_corners += heard.len();
            assert_eq!(t.corners_of(i).collect::<Vec<_>>(), heard, "sensor {i}");
        }
        assert!(
            near_corners >= 4,
            "the sensors at two corners hear them, both ways"
        );
    }

    #[test]
    fn range_exactly_one_cell_reaches_four() {
        let t = Lattice::new(&Grid::new(5, 5), 10.0, 10.0);
        assert_eq!(t.offsets(), &[(-1, 0), (0, -1), (0, 1), (1, 0)]);
        // Corner points are √0.5·L from the corner cell's centre, out of reach of nobody else.
        assert_eq!(t.corner_cells(3), &[24]);
    }

    #[test]
    fn one_cell_grid_hears_all_corners() {
        let t = Lattice::new(&Grid::new(1, 1), 10.0, 15.0);
        assert_eq!(t.corners_of(0).collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    }
}

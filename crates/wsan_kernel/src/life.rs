//! The milestones of the network's life — its first death, half its sensors dead, and the
//! first instant some live sensor can no longer reach any live corner over live sensors
//! (partitioned) — looked at after every instant with a death.
//!
//! The partition search is incremental. While the network is whole, every live sensor
//! reaches a corner; when the sensors `D` die at one instant, a live sensor that has lost its
//! way to the corners lost it through `D`, so it is connected to a live neighbour of `D`.
//! The live neighbours of `D` are searched from at once, one breadth-first wave each, taking
//! turns: waves that meet join; a group that reaches a sensor a live corner hears is
//! anchored and stops. When every neighbour is in one group, that group is anchored too (the
//! way to a corner that passed through the last dead sensor on it leaves by a live
//! neighbour), so nothing is cut off; when a group's waves run out before it is anchored,
//! the sensors it holds are cut off: partitioned. A death of a sensor a corner hears, or of a
//! corner, is looked at with a search over the whole network. Waves taking turns, a death in
//! open country costs a few steps around the dead sensor, not a search of the network.

use wsan_model::SimTime;
use wsan_world::World;

use crate::radio::Topology;

/// When the network passed the milestones of its life.
#[derive(Default)]
pub(crate) struct Life {
    /// Deaths (sensors and corners) already looked at.
    deaths: u64,
    /// Of the world's list of dead sensors, how many were looked at.
    seen_dead: usize,
    /// Corner nodes dead when last looked at.
    corners_dead: u64,
    pub first_death: Option<SimTime>,
    /// How many sensors had died by the end of the first death's instant (the first of the
    /// world's list of the dead).
    pub first_dead: usize,
    pub half_dead: Option<SimTime>,
    pub partitioned: Option<SimTime>,
    /// Whether to look for a partition.
    track_partition: bool,
    /// Whether the sensors talk at all (`radio.enabled`): without a radio no sensor reaches a
    /// corner, so a network with a live sensor is partitioned from the start.
    radio: bool,
    search: Search,
}

/// The network a search runs over: which sensors and corners live, and who hears whom.
#[derive(Clone, Copy)]
struct Net<'a> {
    alive: &'a [bool],
    corners: [bool; 4],
    topo: &'a Topology,
}

/// The reusable state of the searches: a mark per sensor (the search's number when it
/// visited it, and which wave did), so no search clears a table.
#[derive(Default)]
struct Search {
    epoch: u32,
    mark: Vec<u32>,
    wave_of: Vec<u32>,
    /// Where a radio graph that searches for neighbours writes them.
    room: Vec<u32>,
    /// Search steps taken (for tests and logs).
    steps: u64,
}

impl Life {
    pub fn new(track_partition: bool, radio: bool) -> Self {
        Life {
            track_partition,
            radio,
            ..Life::default()
        }
    }

    /// After the instant `t`: the milestones it passed.
    pub fn look(&mut self, t: SimTime, world: &World, topo: &Topology, sensors: u32) {
        let corners_dead = (0..4u8).filter(|&k| !world.corner_alive(k)).count() as u64;
        let deaths = world.deaths() + corners_dead;
        if !(deaths > self.deaths || (t == 0 && self.deaths == 0)) {
            return;
        }
        let sensors_dead = world.deaths();
        if sensors_dead > 0 && self.first_death.is_none() {
            self.first_death = Some(t);
            self.first_dead = sensors_dead as usize;
        }
        if sensors_dead > 0 && sensors_dead >= u64::from(sensors).div_ceil(2) {
            self.half_dead.get_or_insert(t);
        }
        if self.track_partition && self.partitioned.is_none() {
            let newly = &world.dead()[self.seen_dead..];
            let net = Net {
                alive: world.alive_table(),
                corners: [0, 1, 2, 3].map(|k| world.corner_alive(k)),
                topo,
            };
            let cut = if !self.radio {
                sensors_dead < u64::from(sensors)
            } else if t == 0 || corners_dead != self.corners_dead {
                self.search.whole(&net)
            } else {
                self.search.around(&net, newly)
            };
            if cut {
                self.partitioned = Some(t);
            }
        }
        self.seen_dead = world.dead().len();
        self.corners_dead = corners_dead;
        self.deaths = deaths;
    }
}

impl Search {
    /// Whether some live sensor reaches no live corner: a search of the whole network.
    fn whole(&mut self, net: &Net<'_>) -> bool {
        let Net {
            alive,
            corners,
            topo,
        } = *net;
        let sensors = alive.len() as u32;
        // Before any death a lattice whose range reaches the four orthogonal neighbours is
        // connected: it is split only if no corner hears a sensor.
        let dead = alive.iter().filter(|a| !**a).count() as u64;
        if dead == 0 && corners.iter().all(|c| *c) && topo.reaches_orthogonal() {
            return (0..4u8).all(|k| topo.corner_cells(k).is_empty());
        }
        let live = u64::from(sensors) - dead;
        let s = self;
        let e = s.begin(sensors);
        let mut stack = Vec::new();
        let mut reached = 0u64;
        for k in 0..4u8 {
            if !corners[k as usize] {
                continue;
            }
            for &i in topo.corner_cells(k) {
                if alive[i as usize] && s.mark[i as usize] != e {
                    s.mark[i as usize] = e;
                    reached += 1;
                    stack.push(i);
                }
            }
        }
        while let Some(i) = stack.pop() {
            s.steps += 1;
            for j in topo.neighbours(i, &mut s.room).flatten() {
                if alive[j as usize] && s.mark[j as usize] != e {
                    s.mark[j as usize] = e;
                    reached += 1;
                    stack.push(j);
                }
            }
        }
        reached < live
    }

    /// Whether the deaths `newly` (the network whole before them) cut some live sensor off.
    fn around(&mut self, net: &Net<'_>, newly: &[u32]) -> bool {
        let Net {
            alive,
            corners,
            topo,
        } = *net;
        let sensors = alive.len() as u32;
        let heard_by_corner = |i: u32| topo.corners_of(i).any(|k| corners[k as usize]);
        if newly.iter().any(|&d| topo.corners_of(d).next().is_some()) {
            return self.whole(net);
        }
        let s = &mut *self;
        let e = s.begin(sensors);
        // The live neighbours of the dead, each the start of a wave.
        let mut starts: Vec<u32> = Vec::new();
        for &d in newly {
            for j in topo.neighbours(d, &mut s.room).flatten() {
                if alive[j as usize] && s.mark[j as usize] != e {
                    s.mark[j as usize] = e;
                    s.wave_of[j as usize] = starts.len() as u32;
                    starts.push(j);
                }
            }
        }
        if starts.len() <= 1 {
            return false;
        }
        let n = starts.len();
        let mut groups = Groups::new(n);
        let mut frontier: Vec<std::collections::VecDeque<u32>> = starts
            .iter()
            .map(|&j| std::iter::once(j).collect())
            .collect();
        let mut anchored = vec![false; n];
        for (w, &j) in starts.iter().enumerate() {
            if heard_by_corner(j) {
                anchored[w] = true;
            }
        }
        loop {
            let mut active = false;
            #[allow(clippy::needless_range_loop)] // w names a wave in groups and marks too
            for w in 0..n {
                let g = groups.find(w);
                if anchored[g] {
                    continue;
                }
                let Some(i) = frontier[w].pop_front() else {
                    // This wave is spent; its group lives on while another of its waves does.
                    continue;
                };
                active = true;
                s.steps += 1;
                for j in topo.neighbours(i, &mut s.room).flatten() {
                    if !alive[j as usize] {
                        continue;
                    }
                    if s.mark[j as usize] == e {
                        let other = groups.find(s.wave_of[j as usize] as usize);
                        let mine = groups.find(w);
                        if other != mine {
                            let both = anchored[other] || anchored[mine];
                            let root = groups.join(mine, other);
                            anchored[root] = both;
                            if groups.count == 1 {
                                return false;
                            }
                        }
                        continue;
                    }
                    s.mark[j as usize] = e;
                    s.wave_of[j as usize] = w as u32;
                    frontier[w].push_back(j);
                    if heard_by_corner(j) {
                        let g = groups.find(w);
                        anchored[g] = true;
                    }
                }
            }
            // A group whose every wave is spent and that reached no corner is cut off.
            let mut spent = vec![true; n];
            for (w, f) in frontier.iter().enumerate() {
                if !f.is_empty() {
                    spent[groups.find(w)] = false;
                }
            }
            for w in 0..n {
                let g = groups.find(w);
                if g == w && spent[g] && !anchored[g] {
                    return true;
                }
            }
            if !active || (0..n).all(|w| anchored[groups.find(w)]) {
                return false;
            }
        }
    }

    /// A new search over `sensors`: its number, every mark of an older one stale.
    fn begin(&mut self, sensors: u32) -> u32 {
        if self.mark.len() != sensors as usize {
            self.mark = vec![0; sensors as usize];
            self.wave_of = vec![0; sensors as usize];
            self.epoch = 0;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.epoch = 1;
        }
        self.epoch
    }
}

/// Union–find over the waves.
struct Groups {
    parent: Vec<usize>,
    count: usize,
}

impl Groups {
    fn new(n: usize) -> Self {
        Groups {
            parent: (0..n).collect(),
            count: n,
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    /// Joins two roots; the new root.
    fn join(&mut self, a: usize, b: usize) -> usize {
        let (lo, hi) = (a.min(b), a.max(b));
        self.parent[hi] = lo;
        self.count -= 1;
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use wsan_model::Grid;

    fn net<'a>(alive: &'a [bool], corners: [bool; 4], topo: &'a Topology) -> Net<'a> {
        Net {
            alive,
            corners,
            topo,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// Deaths in batches: after each, the search around them says what a search of the
        /// whole network says, until the first partition.
        #[test]
        fn the_search_around_the_dead_agrees_with_a_whole_search(
            rows in 2u32..14,
            cols in 2u32..14,
            range in prop::sample::select(vec![1.0, 1.5, 2.0, 2.9]),
            order in prop::collection::vec(any::<u32>(), 1..120),
            batch in 1usize..6,
        ) {
            let grid = Grid::new(rows, cols);
            let topo = Topology::new(&grid, 10.0, range * 10.0, None, None, false);
            let n = rows * cols;
            let mut alive = vec![true; n as usize];
            let corners = [true; 4];
            let mut whole = Search::default();
            let mut inc = Search::default();
            prop_assert!(!whole.whole(&net(&alive, corners, &topo)));
            let mut dead: Vec<u32> = Vec::new();
            for chunk in order.chunks(batch) {
                let mut newly = Vec::new();
                for &x in chunk {
                    let i = x % n;
                    if alive[i as usize] {
                        alive[i as usize] = false;
                        newly.push(i);
                    }
                }
                dead.extend(&newly);
                let a = whole.whole(&net(&alive, corners, &topo));
                let b = inc.around(&net(&alive, corners, &topo), &newly);
                prop_assert_eq!(a, b, "after {:?}", dead);
                if a {
                    break;
                }
            }
        }
    }

    #[test]
    fn a_death_in_open_country_costs_a_few_steps() {
        let grid = Grid::new(300, 300);
        let topo = Topology::new(&grid, 10.0, 15.0, None, None, false);
        let mut alive = vec![true; 90_000];
        let mut s = Search::default();
        let mut newly = Vec::new();
        for i in (300 * 150 + 20..300 * 150 + 280).step_by(7) {
            alive[i] = false;
            newly.push(i as u32);
            assert!(!s.around(&net(&alive, [true; 4], &topo), &[i as u32]));
        }
        assert!(s.steps < 100 * newly.len() as u64, "{} steps", s.steps);
        // A wall across the grid: the far side still reaches its corners.
        let wall: Vec<u32> = (0..300).map(|c| 300 * 100 + c).collect();
        for &w in &wall {
            alive[w as usize] = false;
        }
        assert!(!s.around(&net(&alive, [true; 4], &topo), &wall));
        // A ring around one sensor cuts it off.
        let ring: Vec<u32> = [-1i64, 0, 1]
            .iter()
            .flat_map(|&dr| [-1i64, 0, 1].map(move |dc| (dr, dc)))
            .filter(|&(dr, dc)| (dr, dc) != (0, 0))
            .map(|(dr, dc)| ((200 + dr) * 300 + 150 + dc) as u32)
            .collect();
        for &w in &ring {
            alive[w as usize] = false;
        }
        assert!(s.around(&net(&alive, [true; 4], &topo), &ring));
    }
}

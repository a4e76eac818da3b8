//! What an actor believes of the map in a changing world: the obstacles it knows of, the
//! burning cells it knows of (when it avoids them), and the two together, the map it plans
//! on. An actor in a run whose map never changes plans on the scenario's grid and has none.
//!
//! - `full` knowledge reads the world's news (every grid change, and every fire's start and
//!   end when it avoids burning cells) from where it stopped, each time it decides.
//! - `sensed` knowledge starts from the scenario's obstacles or from nothing, and learns the
//!   true state of every cell within its radius of the cell it stands in, each time it
//!   arrives in a cell or takes a task.

use std::borrow::Cow;

use wsan_model::{ActorConfig, Cell, Grid, Knowledge, KnownMap};
use wsan_world::{News, World};

/// One cell whose belief changed, as the actor believes it now.
pub(crate) type Learned = wsan_event::event::SensedCell;

/// An actor's beliefs.
#[derive(Clone, Debug)]
pub(crate) struct Known {
    obstacles: Grid,
    /// Cells it believes burning, when it avoids them.
    burning: Option<Grid>,
    /// Obstacles and burning cells: where it believes it may not go.
    view: Grid,
    /// `sensed`: how far it sees.
    radius: Option<u32>,
    /// `full`: how much of the world's news it has read; `sensed`: how much it had when it
    /// last looked round.
    read: usize,
    /// `sensed`: the square it saw when it last looked round (rows and columns, inclusive).
    seen: Option<Square>,
}

/// A square of cells clipped to the grid: first and last row, first and last column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Square {
    rows: (u32, u32),
    cols: (u32, u32),
}

impl Square {
    /// The cells within `r` of `at` (Chebyshev) inside a `rows × cols` grid.
    fn around(at: Cell, r: u32, rows: u32, cols: u32) -> Square {
        Square {
            rows: (
                at.row.saturating_sub(r).max(1),
                at.row.saturating_add(r).min(rows),
            ),
            cols: (
                at.col.saturating_sub(r).max(1),
                at.col.saturating_add(r).min(cols),
            ),
        }
    }

    fn contains(&self, c: Cell) -> bool {
        (self.rows.0..=self.rows.1).contains(&c.row) && (self.cols.0..=self.cols.1).contains(&c.col)
    }
}

impl Known {
    /// The beliefs of an actor with `cfg` at the start of a run on `grid`.
    pub fn new(cfg: &ActorConfig, grid: &Grid) -> Known {
        let (obstacles, radius) = match cfg.knowledge {
            Knowledge::Full => (grid.clone(), None),
            Knowledge::Sensed {
                known: KnownMap::Initial,
                radius,
            } => (grid.clone(), Some(radius)),
            Knowledge::Sensed {
                known: KnownMap::None,
                radius,
            } => (Grid::new(grid.rows(), grid.cols()), Some(radius)),
        };
        Known {
            burning: cfg
                .avoid_burning
                .then(|| Grid::new(grid.rows(), grid.cols())),
            view: obstacles.clone(),
            obstacles,
            radius,
            read: 0,
            seen: None,
        }
    }

    /// Where it believes it may not go.
    #[cfg(test)]
    pub fn view(&self) -> &Grid {
        &self.view
    }

    /// Whether it learns by sensing.
    pub fn senses(&self) -> bool {
        self.radius.is_some()
    }

    /// Whether `c` is closed on the map to plan from `from` to `to` on ([`Known::plan_grid`]).
    pub fn closed(&self, c: Cell, from: Cell, to: Cell) -> bool {
        self.view.is_blocked(c) && c != from && (c != to || self.obstacles.is_blocked(c))
    }

    /// The map to plan from `from` to `to` on: its view, with the cell it stands in
    /// passable (it can always leave it) and its goal passable if only fire closes it (it
    /// may enter the fire it goes to put out; a goal it knows is blocked stays blocked).
    pub fn plan_grid(&self, from: Cell, to: Cell) -> Cow<'_, Grid> {
        let inside = |c: Cell| self.view.contains(c);
        let open_from = inside(from) && self.view.is_blocked(from);
        let open_to = inside(to) && self.view.is_blocked(to) && self.obstacles.is_free(to);
        if !open_from && !open_to {
            return Cow::Borrowed(&self.view);
        }
        let mut g = self.view.clone();
        if open_from {
            g.set_blocked(from, false);
        }
        if open_to {
            g.set_blocked(to, false);
        }
        Cow::Owned(g)
    }

    /// Sets one belief; the cell if its view changed.
    fn believe(&mut self, cell: Cell, blocked: Option<bool>, burning: Option<bool>) -> bool {
        let before = self.view.is_blocked(cell);
        if let Some(b) = blocked {
            self.obstacles.set_blocked(cell, b);
        }
        if let (Some(f), Some(grid)) = (burning, self.burning.as_mut()) {
            grid.set_blocked(cell, f);
        }
        let now = self.obstacles.is_blocked(cell)
            || self.burning.as_ref().is_some_and(|g| g.is_blocked(cell));
        self.view.set_blocked(cell, now);
        before != now
    }

    fn learned(&self, cell: Cell) -> Learned {
        Learned {
            cell,
            blocked: self.obstacles.is_blocked(cell),
            burning: self.burning.as_ref().is_some_and(|g| g.is_blocked(cell)),
        }
    }

    /// `full`: reads the world's news since it last did; the cells whose view changed.
    pub fn read_news(&mut self, world: &World) -> Vec<Learned> {
        let news = &world.news()[self.read.min(world.news().len())..];
        self.read = world.news().len();
        let cols = self.view.cols();
        let cell_of = |i: u32| Cell::new(i / cols + 1, i % cols + 1);
        let mut out: Vec<Learned> = Vec::new();
        for n in news {
            let (cell, changed) = match *n {
                News::Track { cell, blocked } => {
                    let c = cell_of(cell);
                    (c, self.believe(c, Some(blocked), None))
                }
                News::Fire { cell, burning } => {
                    let c = cell_of(cell);
                    (
                        c,
                        self.burning.is_some() && self.believe(c, None, Some(burning)),
                    )
                }
            };
            if changed {
                out.retain(|l| l.cell != cell);
                out.push(self.learned(cell));
            }
        }
        out
    }

    /// `sensed`: looks at every cell within its radius of `at`; the cells whose belief
    /// changed (obstacle or fire), in row-major order, and whether each changed its view.
    ///
    /// Only what it could not know is looked at: the cells newly in sight (all of them the
    /// first time), and the cells still in sight that the world's news says changed since it
    /// last looked (a grid change, or a fire's start or end when it avoids fire). Every other
    /// cell in sight it saw then, and it has not changed since: its belief is the truth.
    pub fn sense(&mut self, world: &World, at: Cell) -> Vec<(Learned, bool)> {
        let (Some(r), Some(grid)) = (self.radius, world.track()) else {
            return Vec::new();
        };
        let (rows, cols) = (grid.rows(), grid.cols());
        let now = Square::around(at, r, rows, cols);
        let news = &world.news()[self.read.min(world.news().len())..];
        self.read = world.news().len();
        let mut look: Vec<Cell> = Vec::new();
        match self.seen.replace(now) {
            Some(old) if old == now => {}
            Some(old) => {
                for row in now.rows.0..=now.rows.1 {
                    let inside = (old.rows.0..=old.rows.1).contains(&row);
                    for col in now.cols.0..=now.cols.1 {
                        if inside && (old.cols.0..=old.cols.1).contains(&col) {
                            continue;
                        }
                        look.push(Cell::new(row, col));
                    }
                }
            }
            None => {
                for row in now.rows.0..=now.rows.1 {
                    look.extend((now.cols.0..=now.cols.1).map(|col| Cell::new(row, col)));
                }
            }
        }
        // A changed cell newly in sight is looked at already; the dedup keeps it once.
        for n in news {
            let i = match *n {
                News::Track { cell, .. } | News::Fire { cell, .. } => cell,
            };
            let c = Cell::new(i / cols + 1, i % cols + 1);
            if now.contains(c) {
                look.push(c);
            }
        }
        look.sort_unstable_by_key(|c| (c.row, c.col));
        look.dedup();
        let mut out = Vec::new();
        for c in look {
            let blocked = grid.is_blocked(c);
            let burning = self.burning.is_some() && world.cells()[grid.index(c)].is_burning();
            let old = self.learned(c);
            if old.blocked == blocked && old.burning == burning {
                continue;
            }
            let changed = self.believe(c, Some(blocked), Some(burning));
            out.push((self.learned(c), changed));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wsan_model::{Scenario, SimTime};
    use wsan_world::{Effects, Happened, WorldEvent};

    struct Quiet;
    impl Effects for Quiet {
        fn schedule(&mut self, _: SimTime, _: WorldEvent) {}
        fn happened(&mut self, _: Happened) {}
        fn detected(&mut self, _: SimTime, _: u32, _: u32) {}
    }

    fn scn(actor: &str) -> Scenario {
        Scenario::from_toml_str(
            &format!("[grid]\nrows = 5\ncols = 5\nobstacles = [[1, 1]]\nchanges = [{{ cell = [2, 2], at_s = 1.0, becomes = \"blocked\" }}, {{ cell = [1, 1], at_s = 2.0, becomes = \"free\" }}]\n[fire]\nmodel = \"automaton\"\nspread_probability = 0.0\n[[actors]]\n{actor}\n"),
            "k.toml",
        )
        .expect("valid")
    }

    #[test]
    fn full_knowledge_follows_the_news_and_burning_cells_open_again() {
        let s = scn("avoid_burning = true");
        let mut w = World::new(&s);
        let mut k = Known::new(&s.actors[0], &s.grid);
        assert!(k.view().is_blocked(Cell::new(1, 1)));
        w.apply(1, WorldEvent::Change(0), &mut Quiet);
        w.apply(1, WorldEvent::Ignite(12), &mut Quiet);
        let learned = k.read_news(&w);
        let cells: Vec<Cell> = learned.iter().map(|l| l.cell).collect();
        assert_eq!(cells, vec![Cell::new(2, 2), Cell::new(3, 3)]);
        assert!(k.view().is_blocked(Cell::new(3, 3)), "burning: closed");
        // The fire's end opens the cell again; the cleared obstacle opens too.
        w.apply(2, WorldEvent::BurnOut(12), &mut Quiet);
        w.apply(2, WorldEvent::Change(1), &mut Quiet);
        let learned = k.read_news(&w);
        assert!(
            learned.iter().all(|l| !l.blocked && !l.burning),
            "{learned:?}"
        );
        assert!(k.view().is_free(Cell::new(3, 3)) && k.view().is_free(Cell::new(1, 1)));
        // Read once: nothing new.
        assert!(k.read_news(&w).is_empty());
        // Where it stands is open even when closed in the view; a goal it knows is an
        // obstacle is not, a burning one is.
        let g = k.plan_grid(Cell::new(2, 2), Cell::new(5, 5));
        assert!(g.is_free(Cell::new(2, 2)) && k.view().is_blocked(Cell::new(2, 2)));
        assert!(k
            .plan_grid(Cell::new(5, 5), Cell::new(2, 2))
            .is_blocked(Cell::new(2, 2)));
        w.apply(3, WorldEvent::Ignite(18), &mut Quiet);
        k.read_news(&w);
        assert!(k.view().is_blocked(Cell::new(4, 4)));
        assert!(k
            .plan_grid(Cell::new(1, 1), Cell::new(4, 4))
            .is_free(Cell::new(4, 4)));
    }

    /// What looking round once learns: every cell in sight checked, as sensing did before it
    /// looked only at what it could not know.
    fn rescan(k: &mut Known, world: &World, at: Cell) -> Vec<(Learned, bool)> {
        let (r, grid) = (k.radius.expect("senses"), world.track().expect("track"));
        let sq = Square::around(at, r, grid.rows(), grid.cols());
        let mut out = Vec::new();
        for row in sq.rows.0..=sq.rows.1 {
            for col in sq.cols.0..=sq.cols.1 {
                let c = Cell::new(row, col);
                let blocked = grid.is_blocked(c);
                let burning = k.burning.is_some() && world.cells()[grid.index(c)].is_burning();
                let old = k.learned(c);
                if old.blocked != blocked || old.burning != burning {
                    let changed = k.believe(c, Some(blocked), Some(burning));
                    out.push((k.learned(c), changed));
                }
            }
        }
        out
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Looking only at the cells newly in sight and those the news names learns what
        /// looking at every cell in sight learns, step after step of a walk in a world whose
        /// trees fall and fires start and end.
        #[test]
        fn sensing_what_is_new_learns_what_a_full_look_learns(
            radius in 0u32..4,
            known_none in proptest::bool::ANY,
            steps in proptest::collection::vec((0u8..8, 0u8..4, 0u32..64), 1..60),
        ) {
            let changes: Vec<String> = (0..40)
                .map(|i| format!("{{ cell = [{}, {}], at_s = {}, becomes = \"{}\" }}", 1 + (i * 7) % 8, 1 + (i * 3) % 8, i + 1, if i % 3 == 0 { "free" } else { "blocked" }))
                .collect();
            let text = format!(
                "[grid]\nrows = 8\ncols = 8\nobstacles = [[2, 2], [5, 6]]\nchanges = [{}]\n[fire]\nmodel = \"automaton\"\nspread_probability = 0.0\n[[actors]]\nstart = [1, 8]\navoid_burning = true\nknowledge = \"sensed\"\nknown_map = \"{}\"\nsense_radius_cells = {radius}\n",
                changes.join(", "),
                if known_none { "none" } else { "initial" }
            );
            let s = Scenario::from_toml_str(&text, "k.toml").expect("valid");
            let mut w = World::new(&s);
            let mut fast = Known::new(&s.actors[0], &s.grid);
            let mut slow = fast.clone();
            let mut at = Cell::new(4, 4);
            let mut change = 0u32;
            for (t, (dir, what, x)) in steps.into_iter().enumerate() {
                let t = t as SimTime + 1;
                match what {
                    0 if change < 40 => {
                        w.apply(t, WorldEvent::Change(change), &mut Quiet);
                        change += 1;
                    }
                    1 => w.apply(t, WorldEvent::Ignite(x), &mut Quiet),
                    2 => w.apply(t, WorldEvent::BurnOut(x), &mut Quiet),
                    _ => {
                        let _ = w.put_out(x);
                    }
                }
                let (dr, dc) = [(-1i64, -1i64), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)][dir as usize];
                at = Cell::new(
                    (i64::from(at.row) + dr).clamp(1, 8) as u32,
                    (i64::from(at.col) + dc).clamp(1, 8) as u32,
                );
                let a = fast.sense(&w, at);
                let b = rescan(&mut slow, &w, at);
                proptest::prop_assert_eq!(a, b);
                proptest::prop_assert_eq!(fast.view(), slow.view());
            }
        }
    }

    #[test]
    fn sensing_sees_its_radius_and_no_further() {
        let s = scn("knowledge = \"sensed\"\nknown_map = \"none\"\nsense_radius_cells = 1");
        let mut w = World::new(&s);
        w.apply(1, WorldEvent::Change(0), &mut Quiet);
        let mut k = Known::new(&s.actors[0], &s.grid);
        assert!(k.view().is_free(Cell::new(1, 1)), "knows nothing");
        // From [4, 4] neither [1, 1] nor [2, 2] is in sight.
        assert!(k.sense(&w, Cell::new(4, 4)).is_empty());
        let seen = k.sense(&w, Cell::new(2, 1));
        let cells: Vec<Cell> = seen.iter().map(|(l, _)| l.cell).collect();
        assert_eq!(cells, vec![Cell::new(1, 1), Cell::new(2, 2)]);
        assert!(seen.iter().all(|(l, changed)| l.blocked && *changed));
        assert!(k.sense(&w, Cell::new(2, 1)).is_empty(), "nothing new");
    }
}

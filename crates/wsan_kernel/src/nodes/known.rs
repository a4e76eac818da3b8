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
pub(crate) type Learned = crate::event::SensedCell;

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
    /// `full`: how much of the world's news it has read.
    read: usize,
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
    pub fn sense(&mut self, world: &World, at: Cell) -> Vec<(Learned, bool)> {
        let (Some(r), Some(grid)) = (self.radius, world.track()) else {
            return Vec::new();
        };
        let r = i64::from(r);
        let mut out = Vec::new();
        for dr in -r..=r {
            for dc in -r..=r {
                let (row, col) = (i64::from(at.row) + dr, i64::from(at.col) + dc);
                if row < 1
                    || col < 1
                    || row > i64::from(grid.rows())
                    || col > i64::from(grid.cols())
                {
                    continue;
                }
                let c = Cell::new(row as u32, col as u32);
                let blocked = grid.is_blocked(c);
                let burning = self.burning.is_some() && world.cells()[grid.index(c)].is_burning();
                let old = self.learned(c);
                if old.blocked == blocked && old.burning == burning {
                    continue;
                }
                let changed = self.believe(c, Some(blocked), Some(burning));
                out.push((self.learned(c), changed));
            }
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
        fn detected(&mut self, _: SimTime, _: u32) {}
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

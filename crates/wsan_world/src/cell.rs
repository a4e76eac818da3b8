//! The fire state of a cell, in one byte: the one representation the kernel changes and the
//! run summary and the trace view read.

/// What a cell is and has been through: fuel, obstacle, burning now, ever burned, put out.
/// Three more bits are free for whoever keeps a table of them (the summary marks alarms).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CellFire(u8);

/// A cell's state as a picture shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Holds fuel, not burning.
    Fuel,
    /// No fuel.
    Bare,
    /// An obstacle.
    Obstacle,
    /// Burning.
    Burning,
    /// Burned out by itself.
    Burned,
    /// Put out by an actor.
    Extinguished,
}

impl CellFire {
    const FUEL: u8 = 1;
    const BURNING: u8 = 2;
    const BURNED: u8 = 4;
    const OBSTACLE: u8 = 8;
    const PUT_OUT: u8 = 16;
    /// The bits left for a table's own marks.
    pub const SPARE: [u8; 3] = [32, 64, 128];

    /// A cell with fuel or without, or an obstacle (which never holds fuel).
    pub fn new(fuel: bool, obstacle: bool) -> Self {
        if obstacle {
            CellFire(Self::OBSTACLE)
        } else if fuel {
            CellFire(Self::FUEL)
        } else {
            CellFire(0)
        }
    }

    /// Whether it holds fuel.
    pub fn has_fuel(self) -> bool {
        self.0 & Self::FUEL != 0
    }

    /// Whether it burns now.
    pub fn is_burning(self) -> bool {
        self.0 & Self::BURNING != 0
    }

    /// Whether it has ever burned.
    pub fn has_burned(self) -> bool {
        self.0 & Self::BURNED != 0
    }

    /// Whether it is an obstacle.
    pub fn is_obstacle(self) -> bool {
        self.0 & Self::OBSTACLE != 0
    }

    /// Whether it can catch fire: fuel, never burned, not an obstacle.
    pub fn can_ignite(self) -> bool {
        self.0 & (Self::FUEL | Self::BURNED | Self::OBSTACLE) == Self::FUEL
    }

    /// Sets it alight; false (and no change) if it cannot catch fire.
    pub fn ignite(&mut self) -> bool {
        let can = self.can_ignite();
        if can {
            self.0 |= Self::BURNING | Self::BURNED;
        }
        can
    }

    /// It burns out by itself; false (and no change) if it was not burning.
    pub fn burn_out(&mut self) -> bool {
        let was = self.is_burning();
        self.0 &= !Self::BURNING;
        was
    }

    /// An actor puts it out; false (and no change) if it was not burning.
    pub fn put_out(&mut self) -> bool {
        let was = self.is_burning();
        if was {
            self.0 = (self.0 & !Self::BURNING) | Self::PUT_OUT;
        }
        was
    }

    /// Its state as a picture shows it.
    pub fn phase(self) -> Phase {
        if self.is_obstacle() {
            Phase::Obstacle
        } else if self.is_burning() {
            Phase::Burning
        } else if self.0 & Self::PUT_OUT != 0 {
            Phase::Extinguished
        } else if self.has_burned() {
            Phase::Burned
        } else if self.has_fuel() {
            Phase::Fuel
        } else {
            Phase::Bare
        }
    }

    /// Sets one of the [`CellFire::SPARE`] marks.
    pub fn mark(&mut self, bit: u8) {
        debug_assert!(Self::SPARE.contains(&bit));
        self.0 |= bit;
    }

    /// Whether one of the [`CellFire::SPARE`] marks is set.
    pub fn marked(self, bit: u8) -> bool {
        self.0 & bit != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_burns_once_and_ends_burned_out_or_put_out() {
        let mut c = CellFire::new(true, false);
        assert_eq!(c.phase(), Phase::Fuel);
        assert!(c.ignite() && c.is_burning());
        assert!(!c.ignite(), "a cell burns once");
        assert!(c.put_out());
        assert_eq!(c.phase(), Phase::Extinguished);
        assert!(!c.put_out() && !c.burn_out() && !c.ignite());
        let mut d = CellFire::new(true, false);
        d.ignite();
        assert!(d.burn_out());
        assert_eq!(d.phase(), Phase::Burned);
        let mut bare = CellFire::new(false, false);
        assert!(!bare.ignite());
        assert_eq!(bare.phase(), Phase::Bare);
        let mut rock = CellFire::new(true, true);
        assert!(!rock.ignite() && !rock.has_fuel());
        assert_eq!(rock.phase(), Phase::Obstacle);
        rock.mark(CellFire::SPARE[0]);
        assert!(rock.marked(CellFire::SPARE[0]) && !rock.marked(CellFire::SPARE[1]));
        assert_eq!(rock.phase(), Phase::Obstacle, "marks change nothing else");
    }
}

//! The energy of sensors that stand anywhere: one level a sensor in each frame, drawn a
//! sensor at a time (where it stands) or a cell at a time (the mean of the live sensors
//! standing in it).

use super::{colour, ViewState};

/// The sensors standing in each cell.
pub(super) type Standing = wsan_world::Lists;

impl ViewState {
    /// Says where sensors that stand anywhere stand (`positions[i]` sensor `i`'s, metres
    /// from the domain's top-left corner, x along the columns), so that the energy layer
    /// can colour each cell by the sensors standing in it. Without it their energy is
    /// drawn sensor by sensor only. Ignored (and `false`) unless there is one position a
    /// sensor.
    pub fn place_sensors(&mut self, positions: &[(f64, f64)]) -> bool {
        let n = self.cells.len();
        if positions.len() != self.placed_dead.len() {
            return false;
        }
        let standing: Vec<u32> = positions
            .iter()
            .map(|&p| wsan_world::stands_in(p, self.cell_size_m, self.rows, self.cols))
            .collect();
        self.standing = Some(Standing::of(n, &standing));
        true
    }

    /// The energy layer's colour of sensor `i` of those that stand anywhere, once a frame
    /// has come: its battery, or dark grey once it died.
    pub fn sensor_energy_colour(&self, i: usize) -> Option<[u8; 4]> {
        let level = *self.energy.as_ref()?.get(i)?;
        Some(if self.placed_dead.get(i).copied().unwrap_or(false) {
            colour::ENERGY_DEAD
        } else {
            colour::energy(level)
        })
    }

    /// The energy layer's colour of cell `i` where sensors stand anywhere, once a frame has
    /// come and [`ViewState::place_sensors`] said where they stand: the mean battery of the
    /// live sensors in it, dark grey where all of them died, light grey where none stands.
    pub fn placed_energy_colour(&self, i: usize) -> Option<[u8; 4]> {
        let levels = self.energy.as_ref()?;
        let s = self.standing.as_ref()?;
        let here = s.of_cell(
            u32::try_from(i)
                .ok()
                .filter(|&c| (c as usize) < self.cells.len())?,
        );
        if here.is_empty() {
            return Some(colour::NO_SENSOR);
        }
        let (mut sum, mut live) = (0u32, 0u32);
        for &k in here {
            if !self.placed_dead[k as usize] {
                sum += u32::from(levels[k as usize]);
                live += 1;
            }
        }
        Some(match (sum + live / 2).checked_div(live) {
            None => colour::ENERGY_DEAD,
            Some(mean) => colour::energy(mean as u8),
        })
    }
}

//! `radial`: a front from each ignition at one speed; a cell catches when the nearest
//! front reaches its centre (the paper's §2.1 item 9).

use wsan_model::time::{after, seconds_to_clock};
use wsan_model::{RadialConfig, Scenario, SimTime};

use super::model::{Land, Model};
use super::{Effects, WorldEvent};

#[derive(Debug)]
pub(crate) struct Radial {
    speed_mps: f64,
    burn_ns: Option<SimTime>,
}

impl Radial {
    pub fn new(r: &RadialConfig) -> Self {
        Radial {
            speed_mps: r.speed_mps,
            burn_ns: r.burn_ns,
        }
    }
}

impl Model for Radial {
    /// Each free cell catches when the nearest front reaches it (a front too slow to reach
    /// a cell within the clock never lights it).
    fn start(&self, scn: &Scenario, fx: &mut dyn Effects) {
        let l = scn.cell_size_m;
        let g = &scn.grid;
        for i in 0..g.len() {
            let c = g.cell(i);
            if g.is_blocked(c) {
                continue;
            }
            let t = scn
                .fire
                .ignitions
                .iter()
                .filter_map(|ig| {
                    let dr = f64::from(c.row) - f64::from(ig.cell.row);
                    let dc = f64::from(c.col) - f64::from(ig.cell.col);
                    let secs = (dr * dr + dc * dc).sqrt() * l / self.speed_mps;
                    after(ig.at_ns, seconds_to_clock(secs)?)
                })
                .min();
            if let Some(t) = t {
                fx.schedule(t, WorldEvent::Ignite(i as u32));
            }
        }
    }

    fn ignited(&self, _: &Land<'_>, _: SimTime, _: u32, _: &mut dyn Effects) -> Option<SimTime> {
        self.burn_ns
    }
}

//! The batteries of the sensors (and of the corner nodes, when they have one), in whole
//! attojoules so every sum is exact.
//!
//! A node pays for what it does when it does it: a packet it sends or receives (the kernel
//! calls [`Batteries::charge`]), and a drain that runs on its own — a constant idle power
//! and a temperature sample every `sample_period_s` from time 0 — which is counted in closed
//! form from the clock rather than event by event. A node dies when it cannot pay for the
//! next thing it must do: a packet (the packet is then not sent or not heard), a sample, or
//! the next nanosecond of idle drain. What its battery still holds then is its remaining
//! energy; `battery = spent + remaining` holds for every node at every instant.

use wsan_model::time::CLOCK_MAX_NS;
use wsan_model::{Attojoules, EnergyConfig, SimTime};

/// The last instant a death can be scheduled at (the clock's end stands for never).
const LAST: SimTime = CLOCK_MAX_NS - 1;

/// What energy went to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spend {
    /// Sending a packet.
    Transmit,
    /// Receiving one.
    Receive,
}

/// Totals of one run, per kind, in attojoules.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Totals {
    /// Sending.
    pub transmit: Attojoules,
    /// Receiving.
    pub receive: Attojoules,
    /// Temperature samples.
    pub sample: Attojoules,
    /// Idle drain.
    pub idle: Attojoules,
}

/// Every battery-powered node's battery: sensors `0..n`, then the four corners if they have
/// batteries.
#[derive(Debug)]
pub struct Batteries {
    sensors: u32,
    nodes: u32,
    idle_nw: u128,
    sample_aj: Attojoules,
    sample_period_ns: SimTime,
    battery: Vec<Attojoules>,
    /// Packets sent and received, per node.
    spent: Vec<Attojoules>,
    /// The instant a node died (`SimTime::MAX` while it lives).
    died: Vec<SimTime>,
    /// When its drain will empty it, as last scheduled (`SimTime::MAX`: never).
    due: Vec<SimTime>,
    transmit: Attojoules,
    receive: Attojoules,
    /// Whether any node drains (idle power, or samples that cost): without, a payment is
    /// one comparison and one addition.
    drains: bool,
}

impl Batteries {
    /// The batteries of a grid of `sensors` cells with `cfg`, full.
    pub fn new(cfg: &EnergyConfig, sensors: u32, sample_period_ns: SimTime) -> Self {
        let mut battery = vec![cfg.battery_aj; sensors as usize];
        for &(i, b) in &cfg.overrides {
            battery[i as usize] = b;
        }
        if let Some(b) = cfg.corners_battery_aj {
            battery.extend([b; 4]);
        }
        let nodes = battery.len() as u32;
        Batteries {
            sensors,
            nodes,
            idle_nw: u128::from(cfg.idle_nw),
            sample_aj: cfg.sample_aj,
            sample_period_ns,
            spent: vec![0; nodes as usize],
            died: vec![SimTime::MAX; nodes as usize],
            due: vec![SimTime::MAX; nodes as usize],
            battery,
            transmit: 0,
            receive: 0,
            drains: cfg.idle_nw > 0 || (cfg.sample_aj > 0 && sample_period_ns > 0),
        }
    }

    /// Whether node `i` (a sensor index, or `sensors + k` for corner `k`) has a battery.
    #[inline]
    pub fn powered(&self, i: u32) -> bool {
        i < self.nodes
    }

    /// Whether a battery-powered node still lives (unpowered nodes always do).
    #[inline]
    pub fn lives(&self, i: u32) -> bool {
        !self.powered(i) || self.died[i as usize] == SimTime::MAX
    }

    fn samples(&self, i: u32) -> bool {
        i < self.sensors && self.sample_aj > 0 && self.sample_period_ns > 0
    }

    /// The drain of node `i` from 0 through `t`: idle and every sample due by then.
    fn drain(&self, i: u32, t: SimTime) -> Attojoules {
        let samples = if self.samples(i) {
            u128::from(t / self.sample_period_ns + 1).saturating_mul(self.sample_aj)
        } else {
            0
        };
        (self.idle_nw * u128::from(t)).saturating_add(samples)
    }

    /// What node `i` has left for packets and drain together.
    fn budget(&self, i: u32) -> Attojoules {
        self.battery[i as usize] - self.spent[i as usize]
    }

    /// The first instant after which node `i`'s drain exceeds what it has, if within the
    /// clock: when it dies unless it dies of something else first.
    pub fn empty_at(&self, i: u32) -> Option<SimTime> {
        if !self.drains || (self.idle_nw == 0 && !self.samples(i)) {
            return None;
        }
        let b = self.budget(i);
        let over = |t: SimTime| self.drain(i, t) > b;
        if self.idle_nw == 0 {
            // The sample k·P is the first it cannot pay once (k + 1)·s > b.
            let k = b / self.sample_aj;
            let t = u64::try_from(k).ok()?.checked_mul(self.sample_period_ns)?;
            return (t <= LAST).then_some(t);
        }
        if !over(LAST) {
            return None;
        }
        // The drain only grows: the first instant it is over, by bisection.
        let (mut lo, mut hi) = (0u64, LAST);
        if over(0) {
            return Some(0);
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if over(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }

    /// Node `i` pays `cost` at `t` for `what`: true if it could; false if it could not, and
    /// then it is dead (the caller reports the death). `reschedule` gets the new instant its
    /// drain will empty it, when a payment brought that forward.
    pub fn charge(
        &mut self,
        i: u32,
        t: SimTime,
        cost: Attojoules,
        what: Spend,
        mut reschedule: impl FnMut(SimTime),
    ) -> bool {
        if !self.powered(i) {
            return true;
        }
        // Without a drain a payment is one comparison and one addition: kept apart from the
        // general case below, which costs the energy flood bench 2% more instructions merged.
        if !self.drains {
            let k = i as usize;
            if self.battery[k] - self.spent[k] < cost {
                self.kill(i, t);
                return false;
            }
            self.spent[k] += cost;
            match what {
                Spend::Transmit => self.transmit += cost,
                Spend::Receive => self.receive += cost,
            }
            return true;
        }
        let left = self.budget(i).saturating_sub(self.drain(i, t));
        if left < cost || self.drain(i, t) > self.budget(i) {
            self.kill(i, t);
            return false;
        }
        self.spent[i as usize] += cost;
        match what {
            Spend::Transmit => self.transmit += cost,
            Spend::Receive => self.receive += cost,
        }
        if cost > 0 {
            if let Some(at) = self.empty_at(i) {
                if at < self.due[i as usize] {
                    self.due[i as usize] = at;
                    reschedule(at);
                }
            }
        }
        true
    }

    /// The instant node `i`'s drain empties it, to schedule at the start of the run.
    pub fn first_due(&mut self, i: u32) -> Option<SimTime> {
        if !self.drains {
            return None;
        }
        let at = self.empty_at(i)?;
        self.due[i as usize] = at;
        Some(at)
    }

    /// A scheduled check of node `i`'s drain at `t`: true if it dies now (a check that a
    /// later payment moved earlier, or that finds the node dead already, changes nothing).
    pub fn drained(&mut self, i: u32, t: SimTime) -> bool {
        if !self.lives(i) || self.due[i as usize] != t {
            return false;
        }
        self.kill(i, t);
        true
    }

    /// Node `i` died at `t`, of whatever cause: its battery stops draining.
    pub fn kill(&mut self, i: u32, t: SimTime) {
        if self.powered(i) && self.lives(i) {
            self.died[i as usize] = t;
        }
    }

    /// What node `i`'s drain took by `t` (or by its death, if earlier): (samples, idle). A
    /// node that died because it could not pay a sample did not take it; idle drain never
    /// takes more than was left.
    fn drained_by(&self, i: u32, t: SimTime) -> (Attojoules, Attojoules) {
        if !self.drains {
            return (0, 0);
        }
        let t = t.min(self.died[i as usize]);
        let b = self.budget(i);
        let sample = if self.samples(i) {
            let due = u128::from(t / self.sample_period_ns + 1);
            // Only the samples it could pay, idle aside (it dies at the first it cannot).
            let idle_before = self.idle_nw * u128::from(t.saturating_sub(1));
            let afford = b.saturating_sub(idle_before) / self.sample_aj;
            due.min(afford).saturating_mul(self.sample_aj)
        } else {
            0
        };
        let idle = (self.idle_nw * u128::from(t)).min(b - sample.min(b));
        (sample.min(b), idle)
    }

    /// What node `i` holds at `t` (or held when it died).
    pub fn remaining(&self, i: u32, t: SimTime) -> Attojoules {
        let (s, idle) = self.drained_by(i, t);
        self.budget(i) - s - idle
    }

    /// Node `i`'s battery at the start.
    pub fn capacity(&self, i: u32) -> Attojoules {
        self.battery[i as usize]
    }

    /// The totals by kind at `t`, over every battery-powered node.
    pub fn totals(&self, t: SimTime) -> Totals {
        let mut tot = Totals {
            transmit: self.transmit,
            receive: self.receive,
            ..Totals::default()
        };
        if !self.drains {
            return tot;
        }
        for i in 0..self.nodes {
            let (s, idle) = self.drained_by(i, t);
            tot.sample += s;
            tot.idle += idle;
        }
        tot
    }

    /// Whether any node drains between packets (idle power, or samples that cost).
    pub fn drains(&self) -> bool {
        self.drains
    }

    /// Number of sensors (the first nodes).
    pub fn sensors(&self) -> u32 {
        self.sensors
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wsan_model::{EnergyModel, Scenario};

    fn cfg(extra: &str) -> EnergyConfig {
        let text =
            format!("[grid]\nrows = 2\ncols = 2\n[energy]\nmodel = \"first-order\"\n{extra}");
        Scenario::from_toml_str(&text, "t.toml")
            .expect("valid")
            .energy
    }

    #[test]
    fn a_packet_the_battery_cannot_pay_is_not_paid_and_the_node_dies() {
        let c = cfg("battery_j = 1e-12\n");
        assert!(matches!(c.model, EnergyModel::FirstOrder { .. }));
        let mut b = Batteries::new(&c, 4, 0);
        assert!(b.charge(0, 5, 400_000, Spend::Transmit, |_| {}));
        assert!(
            b.charge(0, 6, 600_000, Spend::Receive, |_| {}),
            "exactly what is left"
        );
        assert_eq!(b.remaining(0, 6), 0);
        assert!(!b.charge(0, 7, 1, Spend::Receive, |_| {}));
        assert!(!b.lives(0));
        assert!(b.lives(1));
        let t = b.totals(10);
        assert_eq!((t.transmit, t.receive), (400_000, 600_000));
    }

    #[test]
    fn idle_drain_empties_a_battery_at_the_closed_form_instant() {
        // 1 mW for 1 s is 1 mJ: a 2 mJ battery lasts 2 s.
        let c = cfg("battery_j = 2e-3\nidle_mw = 1\n");
        let mut b = Batteries::new(&c, 4, 0);
        assert_eq!(b.first_due(0), Some(2_000_000_001));
        assert!(!b.drained(0, 5), "not due then");
        assert!(b.drained(0, 2_000_000_001));
        assert_eq!(b.remaining(0, u64::MAX >> 2), 0);
        // By 1 s each drained 1 mJ; by 5 s the dead one its 2 mJ and no more.
        assert_eq!(b.totals(1_000_000_000).idle, 4 * 1_000_000_000_000_000);
        assert_eq!(b.remaining(0, 5_000_000_000), 0);
        assert_eq!(b.remaining(1, 1_500_000_000), 500_000_000_000_000);
        // A packet brings the death forward.
        let mut at = None;
        assert!(
            b.charge(1, 0, 1_000_000_000_000_000, Spend::Transmit, |t| at =
                Some(t))
        );
        assert_eq!(at, Some(1_000_000_001));
    }

    #[test]
    fn samples_are_paid_one_per_period_from_zero() {
        let c = cfg("battery_j = 1e-15\nsample_j = 3e-16\n");
        let mut b = Batteries::new(&c, 4, 10);
        // Samples at 0, 10, 20 cost 900 aJ; the one at 30 cannot be paid.
        assert_eq!(b.first_due(2), Some(30));
        assert!(b.drained(2, 30));
        assert_eq!(b.remaining(2, 1_000), 100);
        assert_eq!(b.totals(25).sample, 4 * 900);
    }

    #[test]
    fn spent_and_remaining_always_add_up_to_the_battery() {
        let c = cfg("battery_j = 1e-9\nsample_j = 1e-11\nidle_mw = 1e-3\n");
        let mut b = Batteries::new(&c, 4, 1_000);
        let mut t = 0;
        for k in 0..400u64 {
            t += 37 + k % 11;
            let i = (k % 4) as u32;
            for due in 0..4 {
                if b.due[due] <= t {
                    let at = b.due[due];
                    b.drained(due as u32, at);
                }
            }
            b.charge(i, t, 1_000_000 + u128::from(k) * 7, Spend::Receive, |_| {});
            let tot = b.totals(t);
            let rem: u128 = (0..4).map(|i| b.remaining(i, t)).sum();
            assert_eq!(
                tot.transmit + tot.receive + tot.sample + tot.idle + rem,
                4 * b.capacity(0),
                "at {t}"
            );
        }
    }
}

//! The energy account of a run: what a packet costs (found once per run), every packet a
//! node sends or hears paid from its battery (`wsan_world::Batteries` keeps them, exact to
//! the attojoule), the energy frames observers ask for, and the account at the end.

use wsan_event::event::{Event, Layout, Observer};
use wsan_event::mail::MailKind;
use wsan_event::{DeadBy, EnergySummary, MinMeanMax, Reports, SpentJ};
use wsan_model::{to_j, Attojoules, Scenario, SimTime};
use wsan_world::{Spend, World};

use crate::inbox::{Inboxes, Round};
use crate::life::Life;
use crate::tally::{Fx, Stamped};

/// What a packet costs, found once per run.
pub(crate) struct Costs {
    /// A sensor's broadcast (over the radio range).
    pub broadcast: Attojoules,
    /// Receiving any packet.
    pub receive: Attojoules,
    /// Corner `k`'s long link to actor `a`, at `k · actors + a` (over the distance to the
    /// actor's start).
    pub link: Vec<Attojoules>,
}

impl Costs {
    /// The costs of `scn`'s packets, when an energy model is on.
    pub fn of(scn: &Scenario, layout: &Layout) -> Option<Costs> {
        scn.energy.on().then(|| {
            let e = &scn.energy;
            let l = scn.cell_size_m;
            let mut link = Vec::new();
            for &(cx, cy) in &crate::radio::corner_points(layout.rows, layout.cols) {
                for a in &scn.actors {
                    let home = (f64::from(a.start.col) - 0.5, f64::from(a.start.row) - 0.5);
                    link.push(e.tx_aj(crate::radio::dist2((cx, cy), home).sqrt() * l));
                }
            }
            Costs {
                broadcast: e.tx_aj(scn.radio.range_m),
                receive: e.rx_aj(),
                link,
            }
        })
    }
}

/// Whether the energy account goes in `scn`'s summary.
pub(crate) fn accounts(scn: &Scenario) -> bool {
    scn.energy.on() || scn.sensors.report_period_ns.is_some()
}

/// Every sensor's remaining battery at `t` in 255ths of its own, for a view frame.
pub(crate) fn energy_frame(world: &World, t: SimTime, obs: &mut Stamped<'_>) {
    let Some(b) = world.batteries() else {
        return;
    };
    let levels: Vec<u8> = (0..b.sensors())
        .map(|i| {
            let cap = b.capacity(i);
            (b.remaining(i, t) * 255 / cap.max(1)).min(255) as u8
        })
        .collect();
    obs.event(t, &Event::EnergyFrame { levels: &levels });
}

/// The energy account at the run's end.
pub(crate) fn energy_summary(
    scn: &Scenario,
    layout: &Layout,
    world: Option<&World>,
    life: &Life,
    r: Reports,
    end: SimTime,
) -> EnergySummary {
    let (spent_j, remaining_j) = match world.and_then(|w| w.batteries()) {
        Some(b) => {
            let tot = b.totals(end);
            let spent = SpentJ {
                transmit: to_j(tot.transmit),
                receive: to_j(tot.receive),
                sample: to_j(tot.sample),
                idle: to_j(tot.idle),
                total: to_j(tot.transmit + tot.receive + tot.sample + tot.idle),
            };
            let n = b.sensors();
            let (mut lo, mut hi, mut sum) = (Attojoules::MAX, 0, 0);
            for i in 0..n {
                let r = b.remaining(i, end);
                lo = lo.min(r);
                hi = hi.max(r);
                sum += r;
            }
            let remaining = MinMeanMax {
                min: to_j(lo),
                mean: to_j(sum / Attojoules::from(n.max(1))),
                max: to_j(hi),
            };
            (spent, Some(remaining))
        }
        None => (SpentJ::default(), None),
    };
    let (deaths, battery, corners_dead) = world.map_or((0, 0, 0), |w| {
        (
            w.deaths(),
            w.battery_deaths(),
            (0..4u8).filter(|&k| !w.corner_alive(k)).count() as u64,
        )
    });
    EnergySummary {
        model: scn.energy.model.name().to_string(),
        spent_j,
        remaining_j,
        first_death_ns: life.first_death,
        first_dead: world.map_or(Vec::new(), |w| {
            w.dead()[..life.first_dead.min(w.dead().len())]
                .iter()
                .map(|&i| layout.cell(w.sensor_cell(i)))
                .collect()
        }),
        half_dead_ns: life.half_dead,
        partitioned_ns: life.partitioned,
        dead: DeadBy {
            fire: deaths - battery,
            battery,
        },
        corners_dead,
        reports: Reports {
            in_flight: r.sent - r.delivered - r.lost - r.unreachable,
            ..r
        },
    }
}

/// Every packet of a grouped round heard is paid for, in delivery order: a node's
/// packets this round in one go when it can pay them all (the same as one by one, its
/// drain being the same at this instant), else one by one up to the one it cannot pay;
/// it then dies and hears nothing more. Every receiver lives here (mail to the dead was
/// left out). False when the round has nothing left to deliver.
pub(crate) fn charge_receptions(
    receive: Attojoules,
    t: SimTime,
    round: &mut Round,
    world: &mut World,
    fx: &mut Fx<'_, '_>,
    reports: &mut Reports,
    inboxes: &Inboxes,
) -> bool {
    let n = fx.layout.sensors();
    let mut unheard: Vec<(usize, usize)> = Vec::new();
    for &(dst, s, e, packets) in &round.runs {
        if packets == 0 || dst >= n + 4 {
            continue;
        }
        let all = receive * Attojoules::from(packets);
        if world.charge(t, dst, all, Spend::Receive, fx) {
            continue;
        }
        let (mut k, e) = (s as usize, e as usize);
        while k < e
            && (round.mail[k].from == dst || world.charge(t, dst, receive, Spend::Receive, fx))
        {
            k += 1;
        }
        unheard.push((k, e));
    }
    if unheard.is_empty() {
        return true;
    }
    // Rare: drop what the dead did not hear, and group again.
    let mut keep = vec![true; round.mail.len()];
    for (k, e) in unheard {
        for (j, m) in round.mail[k..e].iter().enumerate() {
            keep[k + j] = false;
            if matches!(m.kind, MailKind::Report { .. }) {
                reports.lost += 1;
            }
        }
    }
    let mut j = 0;
    round.mail.retain(|_| {
        j += 1;
        keep[j - 1]
    });
    if round.mail.is_empty() {
        return false;
    }
    round.group(inboxes);
    true
}

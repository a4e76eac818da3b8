//! Messages round-trip, hand-written JSON equals serde's, every event has its topic.

use super::*;
use crate::{EnergySummary, Goal};
use proptest::prelude::*;
use wsan_plan::{Failure, Plan};

fn cell() -> impl Strategy<Value = Cell> {
    (1u32..=u32::MAX, 1u32..=u32::MAX).prop_map(|(r, c)| Cell::new(r, c))
}

/// Every event kind, with arbitrary values (plans built from arbitrary paths).
fn event() -> impl Strategy<Value = (u8, u32, u32, Cell, Cell, bool, Vec<Cell>, u8)> {
    (
        0u8..25,
        any::<u32>(),
        any::<u32>(),
        cell(),
        cell(),
        any::<bool>(),
        proptest::collection::vec(cell(), 0..6),
        0u8..4,
    )
}

fn with_event<R>(
    (kind, a, b, c, d, flag, path, k): (u8, u32, u32, Cell, Cell, bool, Vec<Cell>, u8),
    f: impl FnOnce(&Event<'_>) -> R,
) -> R {
    let levels: Vec<u8> = path.iter().map(|c| c.row as u8).collect();
    let failure = match k {
        0 => None,
        1 => Some(Failure::Livelock { cycle: vec![c, d] }),
        2 => Some(Failure::NoFreeNeighbour { at: d }),
        _ => Some(Failure::Unreachable),
    };
    let plan = Plan {
        planner: if flag { "paper" } else { "astar" },
        from: c,
        to: d,
        path,
        reached: failure.is_none(),
        failure,
        expanded: u64::from(b),
    };
    let sensed: Vec<crate::SensedCell> = plan
        .path
        .iter()
        .map(|&cell| crate::SensedCell {
            cell,
            blocked: cell.row % 2 == 0,
            burning: flag,
        })
        .collect();
    let corners: Vec<u8> = (0..k).collect();
    let energy = (k % 2 == 1).then(|| {
        Box::new(EnergySummary {
            model: "first-order".into(),
            spent_j: crate::summary::SpentJ {
                transmit: f64::from(a) * 1e-9,
                receive: 0.1,
                sample: 0.0,
                idle: 1.0 / 3.0,
                total: 1.5,
            },
            remaining_j: flag.then_some(crate::summary::MinMeanMax {
                min: 0.0,
                mean: 1.25,
                max: 2.0,
            }),
            first_death_ns: Some(u64::from(b)),
            first_dead: vec![c],
            half_dead_ns: None,
            partitioned_ns: Some(7),
            dead: crate::summary::DeadBy {
                fire: 1,
                battery: u64::from(a),
            },
            corners_dead: u64::from(k),
            reports: crate::summary::Reports {
                sent: 9,
                delivered: 5,
                lost: 1,
                unreachable: 2,
                in_flight: 1,
            },
        })
    });
    let ev = match kind {
        0 => Event::Ignition { cell: c },
        1 => Event::BurnOut { cell: c },
        2 => Event::SensorDied {
            cell: c,
            sensor: (a % 2 == 0).then_some(a),
            cause: if flag {
                crate::Cause::Battery
            } else {
                crate::Cause::Fire
            },
        },
        3 => Event::Detection {
            cell: c,
            sensor: (a % 3 == 0).then_some(b),
            raised: flag,
        },
        4 => Event::Transmit {
            from: a,
            to: flag.then_some(b),
            alarm: c,
        },
        5 => Event::Delivery {
            from: a,
            to: b,
            alarm: c,
            duplicate: flag,
        },
        6 => Event::Loss {
            from: a,
            to: b,
            alarm: c,
        },
        7 => Event::CornerForward {
            corner: k,
            alarm: c,
        },
        8 => Event::ActorAlarm {
            actor: a,
            alarm: c,
            accepted: flag,
        },
        9 => Event::Plan {
            actor: a,
            goal: if flag { Goal::Fire } else { Goal::Home },
            plan: &plan,
            reason: [
                crate::Reason::Task,
                crate::Reason::Blocked,
                crate::Reason::Shorter,
            ][usize::from(k % 3)],
        },
        10 => Event::Move {
            actor: a,
            from: c,
            to: d,
        },
        11 => Event::ExtinguishStart { actor: a, cell: c },
        12 => Event::Extinguished { actor: a, cell: c },
        13 => Event::Returned { actor: a, cell: c },
        14 => Event::CornerDied { corner: k },
        15 => Event::EnergyFrame { levels: &levels },
        16 => Event::Assign {
            actor: a,
            cell: c,
            cost: u64::from(b) * 1_000_000_007,
            policy: wsan_model::DispatchPolicy::ALL[usize::from(k)],
            reassigned: flag,
        },
        17 => Event::Bid {
            from: a,
            to: b,
            cell: c,
            cost: u64::from(a) * 1_414_213_562,
            busy: flag,
            lost: !flag,
        },
        18 => Event::Refill {
            actor: a,
            cell: c,
            done: flag,
        },
        19 => Event::BrokeDown { actor: a, cell: d },
        20 => Event::WorldChange {
            cell: c,
            blocked: flag,
        },
        21 => Event::Sensed {
            actor: a,
            at: d,
            cells: Box::new(sensed),
        },
        _ => Event::Finished {
            isolated_corners: Box::new(corners),
            cut_short: flag,
            stopped_by: [
                None,
                Some(wsan_model::StopWhen::FirstDeath),
                Some(wsan_model::StopWhen::HalfDead),
                Some(wsan_model::StopWhen::Partitioned),
            ][usize::from(k)],
            energy,
            fleet: Box::new(crate::FleetEnd {
                busy_ns: vec![u64::from(a); usize::from(k)],
                unserved: if flag {
                    vec![(c, crate::Unserved::Unreachable)]
                } else {
                    Vec::new()
                },
                unheard: u64::from(k),
            }),
        },
    };
    f(&ev)
}

proptest! {
    /// Every event kind becomes a message of its topic that reads back as itself, in
    /// the bytes `serde_json` writes for its type (the hand-written ones included).
    #[test]
    fn every_event_round_trips_through_its_message(e in event()) {
        with_event(e, |ev| {
            let msg = Msg::of(ev);
            let mut buf = Vec::new();
            msg.write(&mut buf);
            let m = TraceMessage { topic: msg.topic(), time_ns: 5, data: buf.clone() };
            let back = Msg::parse(&m).expect("parses").expect("a run message");
            prop_assert_eq!(&back, &msg);
            let mut again = Vec::new();
            back.write(&mut again);
            prop_assert_eq!(&again, &buf);
            let by_serde = match &msg {
                Msg::Delivery(c) | Msg::Duplicate(c) | Msg::Loss(c) => serde_json::to_vec(c),
                Msg::Transmit(t) => serde_json::to_vec(t),
                _ => Ok(buf.clone()),
            }.expect("json");
            prop_assert_eq!(by_serde, buf);
            Ok(())
        })?;
    }
}

#[test]
fn every_event_kind_has_its_own_topic() {
    let mut seen = std::collections::BTreeSet::new();
    for kind in 0..23u8 {
        for flag in [false, true] {
            let e = (
                kind,
                1,
                2,
                Cell::new(1, 1),
                Cell::new(2, 2),
                flag,
                vec![],
                1,
            );
            seen.insert(with_event(e, |ev| Msg::of(ev).topic()));
        }
    }
    // Not start, summary, the three views and coverage (the recorder's measure, not an
    // event).
    let run_topics = Topic::ALL.len() - 6;
    assert_eq!(seen.len(), run_topics, "{seen:?}");
}

#[test]
fn a_message_that_does_not_fit_its_topic_names_it() {
    let m = TraceMessage {
        topic: Topic::Move,
        time_ns: 7,
        data: br#"{"actor":0,"from":[1,1]}"#.to_vec(),
    };
    let e = Msg::parse(&m).expect_err("missing field");
    assert!(e.to_string().contains("/actors/move at 7 ns"), "{e}");
    let view = TraceMessage {
        topic: Topic::ViewGrid,
        time_ns: 0,
        data: b"{}".to_vec(),
    };
    assert_eq!(Msg::parse(&view).expect("view"), None);
}

#[test]
fn topic_names_round_trip_and_are_unique() {
    let mut names: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
    for t in Topic::ALL {
        assert_eq!(Topic::from_name(t.name()), Some(t));
        assert!(!t.schema().is_empty());
    }
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), Topic::ALL.len());
}

//! A sensor: detects fire in the cells within its sensing range, raises an alarm naming the
//! cell per the alarm policy, and relays the first copy of every alarm it hears
//! (first-message deduplication).

use wsan_model::AlarmPolicy;

use super::{Out, Output, RunCtx};
use crate::inbox::{Batch, Seen};
use wsan_event::event::Event;
use wsan_event::mail::{MailKind, NodeId};

/// What a sensor keeps of its own: how many status reports it has made (the alarms it has
/// seen are its inbox's).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SensorState {
    reports: u16,
}

impl SensorState {
    /// A sensor at the start of a run.
    pub fn new() -> Self {
        SensorState { reports: 0 }
    }
}

/// One round's mail to sensor `me`, in sender order.
#[inline]
pub(crate) fn handle(
    state: &mut SensorState,
    me: NodeId,
    batch: &mut Batch<'_>,
    seen: &mut Seen<'_>,
    out: &mut Out<'_>,
    ctx: &RunCtx,
) {
    for k in 0..batch.passed.len() {
        let i = batch.passed[k] as usize;
        match batch.mail[i].kind {
            MailKind::Alarm(a) => {
                if seen.insert(a) {
                    batch.first_copy(i);
                    out.push(Output::Broadcast { alarm: a });
                }
            }
            MailKind::Detected(cell) => {
                let cols = ctx.layout.cols;
                let raise = match ctx.policy {
                    AlarmPolicy::EveryCell => true,
                    AlarmPolicy::FirstOnly => seen.is_empty(),
                    AlarmPolicy::NewArea { radius_cells } => !seen.any(|a| {
                        let (ar, ac) = (a / cols, a % cols);
                        let (cr, cc) = (cell / cols, cell % cols);
                        ar.abs_diff(cr).max(ac.abs_diff(cc)) <= radius_cells
                    }),
                } && seen.insert(cell);
                out.push(Output::Event(Event::Detection {
                    cell: ctx.layout.cell(cell),
                    // The cell's own sensor goes without saying; one that stands anywhere
                    // is named.
                    sensor: (me != cell || ctx.layout.placed.is_some()).then_some(me),
                    raised: raise,
                }));
                if raise {
                    out.push(Output::Broadcast { alarm: cell });
                }
            }
            // The sensor's report timer: its next status report is due.
            MailKind::Timer => {
                out.push(Output::Report {
                    origin: me,
                    seq: state.reports,
                });
                state.reports = state.reports.wrapping_add(1);
            }
            MailKind::Report { origin, seq } => out.push(Output::Report { origin, seq }),
            // Actors' mail.
            MailKind::Actor { .. } => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inbox::{Inboxes, Slot};
    use wsan_event::event::Layout;
    use wsan_event::mail::Mail;

    fn ctx(policy: AlarmPolicy) -> RunCtx {
        RunCtx {
            layout: Layout {
                rows: 5,
                cols: 5,
                actors: 0,
                placed: None,
            },
            policy,
            grid: wsan_model::Grid::new(5, 5),
            cell_size_m: 10.0,
            dynamic: false,
            actors: Vec::new(),
            dispatch: wsan_model::DispatchConfig::default(),
        }
    }

    /// Runs sensor `me`'s handler on `mail`; returns its outputs and the first-copy flags.
    fn round(
        me: NodeId,
        inboxes: &mut Inboxes,
        mail: &[Mail],
        c: &RunCtx,
    ) -> (Vec<Output>, Vec<bool>) {
        let passed: Vec<u32> = (0..mail.len() as u32).collect();
        let mut first = vec![false; mail.len()];
        let mut list = Vec::new();
        let mut batch = Batch {
            mail,
            passed: &passed,
            first: &mut first,
        };
        let mut out = Out {
            me,
            list: &mut list,
        };
        handle(
            &mut SensorState::new(),
            me,
            &mut batch,
            &mut inboxes.seen(me),
            &mut out,
            c,
        );
        (list.into_iter().map(|(_, o)| o).collect(), first)
    }

    #[test]
    fn relays_the_first_copy_only_and_raises_per_the_policy() {
        let mut inboxes = Inboxes {
            slots: (0..25).map(|_| Slot::new()).collect(),
            more: Default::default(),
        };
        let alarm = |from, a| Mail {
            dst: 12,
            from,
            kind: MailKind::Alarm(a),
        };
        let c = ctx(AlarmPolicy::NewArea { radius_cells: 1 });
        let (out, first) = round(12, &mut inboxes, &[alarm(6, 6), alarm(7, 6)], &c);
        assert_eq!(first, vec![true, false], "the first of two copies");
        assert!(matches!(out.as_slice(), [Output::Broadcast { alarm: 6 }]));
        // Detecting next to an alarm it heard: no new alarm under new-area with radius 1.
        let detected = Mail {
            dst: 12,
            from: 12,
            kind: MailKind::Detected(12),
        };
        let (out, _) = round(12, &mut inboxes, &[detected], &c);
        assert!(matches!(
            out.as_slice(),
            [Output::Event(Event::Detection { raised: false, .. })]
        ));
        // Every cell raises its own.
        let c = ctx(AlarmPolicy::EveryCell);
        let (out, _) = round(12, &mut inboxes, &[detected], &c);
        assert!(matches!(
            out.as_slice(),
            [
                Output::Event(Event::Detection { raised: true, .. }),
                Output::Broadcast { alarm: 12 }
            ]
        ));
    }

    #[test]
    fn a_report_timer_makes_a_new_report_and_a_report_heard_goes_on() {
        let mut inboxes = Inboxes {
            slots: (0..25).map(|_| Slot::new()).collect(),
            more: Default::default(),
        };
        let c = ctx(AlarmPolicy::EveryCell);
        let mail = [
            Mail {
                dst: 12,
                from: 13,
                kind: MailKind::Report { origin: 14, seq: 3 },
            },
            Mail {
                dst: 12,
                from: 12,
                kind: MailKind::Timer,
            },
        ];
        let (out, _) = round(12, &mut inboxes, &mail, &c);
        assert!(matches!(
            out.as_slice(),
            [
                Output::Report { origin: 14, seq: 3 },
                Output::Report { origin: 12, seq: 0 }
            ]
        ));
    }
}

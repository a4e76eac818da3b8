//! A corner node: hears only sensors, and forwards the first copy of each alarm to the
//! actors over its long links.

use super::{Out, Output};
use crate::inbox::{Batch, Seen};
use wsan_event::mail::MailKind;

/// What a corner node keeps of its own (nothing yet; the alarms it has seen are its inbox's).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CornerState;

impl CornerState {
    /// A corner node at the start of a run.
    pub fn new() -> Self {
        CornerState
    }
}

/// One round's mail to a corner node, in sender order.
pub(crate) fn handle(
    _state: &mut CornerState,
    batch: &mut Batch<'_>,
    seen: &mut Seen<'_>,
    out: &mut Out<'_>,
) {
    for k in 0..batch.passed.len() {
        let i = batch.passed[k] as usize;
        match batch.mail[i].kind {
            MailKind::Alarm(a) => {
                if seen.insert(a) {
                    batch.first_copy(i);
                    out.push(Output::Forward { alarm: a });
                }
            }
            MailKind::Report { .. } => out.push(Output::ReportArrived),
            MailKind::Detected(_) | MailKind::Timer => {}
            // Actors' mail.
            MailKind::Actor { .. } => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inbox::{Inboxes, Slot};
    use wsan_event::mail::Mail;

    #[test]
    fn forwards_each_alarm_once() {
        let mut inboxes = Inboxes {
            slots: vec![Slot::new()],
            more: Default::default(),
        };
        let m = |from, a| Mail {
            dst: 0,
            from,
            kind: MailKind::Alarm(a),
        };
        let mail = [m(1, 4), m(2, 4), m(3, 9)];
        let passed = [0, 1, 2];
        let mut first = [false; 3];
        let mut list = Vec::new();
        handle(
            &mut CornerState,
            &mut Batch {
                mail: &mail,
                passed: &passed,
                first: &mut first,
            },
            &mut inboxes.seen(0),
            &mut Out {
                me: 0,
                list: &mut list,
            },
        );
        assert_eq!(first, [true, false, true]);
        assert!(matches!(
            list.as_slice(),
            [
                (0, Output::Forward { alarm: 4 }),
                (0, Output::Forward { alarm: 9 })
            ]
        ));
    }
}

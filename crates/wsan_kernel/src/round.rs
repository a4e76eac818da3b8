//! One round of mail: the instant's mail to live nodes, sorted and grouped by receiver,
//! handed to the node tasks; then, node by node in id order, the deliveries to each node
//! reported and what it did carried out.

use std::rc::Rc;

use wsan_event::event::{Deliveries, Event, Kind, Observer, RoundDeliveries};
use wsan_event::mail::{ActorMail, Mail, MailKind, NodeId};
use wsan_model::time::after;
use wsan_model::SimTime;
use wsan_world::rng::{Purpose, Streams};

use crate::inbox::run_ends;
use crate::kernel::Kernel;
use crate::kernel::WakeOrder;
use crate::ledger;
use crate::nodes::Output;
use crate::sort::sort_mail;
use crate::state::State;
use crate::tally::{Fx, Stamped};

impl Kernel<'_> {
    /// Delivers one round of mail: to each receiver in id order (each node's mail sorted by
    /// sender), runs the tasks until all are idle, then carries out what they did, node by
    /// node.
    pub async fn round(&mut self, t: SimTime, obs: &mut Stamped<'_>) {
        self.rounds += 1;
        tracing::trace!(target: "wsan_kernel", t_ns = t, mail = self.round_mail.len(), "round");
        let Some(count) = self.gather(t, obs) else {
            return;
        };
        self.wakes += count as u64;
        self.tasks.expect(count as u32);
        self.wake(count);
        self.tasks.all_idle().await;
        self.carry_out(t, obs);
    }

    /// The round's mail to live nodes, sorted and grouped by receiver, what they hear paid
    /// for; the number of nodes to wake (`None`: nothing to deliver).
    fn gather(&mut self, t: SimTime, obs: &mut Stamped<'_>) -> Option<usize> {
        let layout = self.layout;
        let shared = Rc::clone(&self.tasks.shared);
        let mut st = shared.state.borrow_mut();
        let Some(st) = st.as_mut() else {
            unreachable!("the state is installed by Kernel::new")
        };
        let mail = &mut st.round.mail;
        mail.clear();
        if !st.world.any_dead() && !st.world.any_corner_dead() {
            std::mem::swap(mail, &mut self.round_mail);
        } else {
            let world = &st.world;
            let lost = &mut self.reports.lost;
            mail.extend(self.round_mail.drain(..).filter(|m| {
                let live = match layout.kind(m.dst) {
                    Some(Kind::Sensor(i)) => world.alive(i),
                    Some(Kind::Corner(k)) => world.corner_alive(k),
                    _ => true,
                };
                if !live && matches!(m.kind, MailKind::Report { .. }) {
                    *lost += 1;
                }
                live
            }));
        }
        if mail.is_empty() {
            return None;
        }
        // Each receiver's mail in sender order. The sort is stable, so copies from one
        // sender keep the order it sent them in.
        sort_mail(mail, &mut self.sort_room);
        if self.costs.is_none() {
            st.round.group(&self.tasks.shared.inboxes.borrow());
        } else {
            st.round
                .group_with::<true>(&self.tasks.shared.inboxes.borrow());
            let State { round, world, .. } = st;
            let receive = self.costs.as_ref().map_or(0, |c| c.receive);
            let mut fx = Fx {
                queue: &mut self.queue,
                obs,
                layout,
                now: t,
            };
            let inboxes = self.tasks.shared.inboxes.borrow();
            if !ledger::charge_receptions(
                receive,
                t,
                round,
                world,
                &mut fx,
                &mut self.reports,
                &inboxes,
            ) {
                return None;
            }
        }
        // Nodes whose alarms go to the actor whose start is nearest learn it before they
        // run: the kernel finds each alarm's actor once, between rounds.
        self.dispatch.before_round(st);
        Some(st.round.groups().len())
    }

    /// Wakes the round's nodes in the order the options say (results never depend on it).
    fn wake(&mut self, count: usize) {
        // Waking a task only schedules it (nothing is polled until the kernel awaits), so
        // the state can stay borrowed to read the groups.
        let shared = Rc::clone(&self.tasks.shared);
        let guard = shared.state.borrow();
        let Some(st) = guard.as_ref() else {
            unreachable!("the state is installed by Kernel::new")
        };
        let groups = st.round.groups();
        match self.opts.wake_order {
            WakeOrder::Ascending => {
                for (g, (node, ..)) in groups.iter().enumerate() {
                    self.tasks.wake(*node, g as u32);
                }
            }
            WakeOrder::Descending => {
                for (g, (node, ..)) in groups.iter().enumerate().rev() {
                    self.tasks.wake(*node, g as u32);
                }
            }
            WakeOrder::Shuffled(s) => {
                let mut v: Vec<usize> = (0..count).collect();
                let mut d = Streams::new(s).stream(Purpose::WAKE_ORDER, self.rounds, 0);
                for i in (1..v.len()).rev() {
                    v.swap(i, d.up_to(i as u64) as usize);
                }
                for g in v {
                    self.tasks.wake(groups[g].0, g as u32);
                }
            }
        }
    }

    /// Carries out a round, node by node in id order: the deliveries to it (if the observer
    /// wants them receiver by receiver), then its outputs.
    pub fn carry_out(&mut self, t: SimTime, obs: &mut Stamped<'_>) {
        let (mail, first, mut ends, mut out) = {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(st) = st.as_mut() else {
                unreachable!("the state is installed by Kernel::new")
            };
            (
                std::mem::take(&mut st.round.mail),
                std::mem::take(&mut st.round.first),
                std::mem::take(&mut st.round.ends),
                std::mem::take(&mut st.out),
            )
        };
        if !out.is_sorted_by_key(|(id, _)| *id) {
            out.sort_by_key(|(id, _)| *id);
        }
        let mut outs = out.drain(..).peekable();
        obs.round_deliveries(t, &RoundDeliveries::new(&mail, &first));
        // The receivers the observer wants one at a time; below them, only their outputs,
        // in id order, with no walk over their runs of mail (on a random graph whether a
        // receiver has any is anyone's guess).
        let from = obs.receivers_from();
        while let Some((node, o)) = outs.next_if(|(id, _)| *id < from) {
            self.output(t, node, o, obs);
        }
        let mut i = mail.partition_point(|m| m.dst < from);
        let runs = run_ends(&mail[i..], &mut ends);
        let base = i;
        for &end in &ends[..runs] {
            let (node, end) = (mail[i].dst, base + end as usize);
            obs.deliveries(
                t,
                &Deliveries::new(&self.layout, node, &mail[i..end], &first[i..end]),
            );
            i = end;
            while let Some((_, o)) = outs.next_if(|(id, _)| *id == node) {
                self.output(t, node, o, obs);
            }
        }
        // Outputs of nodes that had no mail cannot happen (a node only runs on mail), but
        // never lose one.
        for (node, o) in outs {
            self.output(t, node, o, obs);
        }
        {
            let mut st = self.tasks.shared.state.borrow_mut();
            if let Some(st) = st.as_mut() {
                st.round.mail = mail;
                st.round.first = first;
                st.round.ends = ends;
                st.out = out;
            }
        }
        if self.dispatch.due() {
            self.dispatch_round(t, obs);
        }
    }

    pub fn output(&mut self, t: SimTime, node: NodeId, o: Output, obs: &mut Stamped<'_>) {
        match o {
            Output::Broadcast { alarm } => self.broadcast(t, node, alarm, obs),
            Output::Report { origin, seq } => self.report(t, node, origin, seq, obs),
            Output::ReportArrived => self.reports.delivered += 1,
            Output::Forward { alarm } => self.forward(t, node, alarm, obs),
            Output::Tick { at, n } => {
                // A timer past the end of the clock never fires.
                let Some(at) = at else { return };
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: node,
                        from: node,
                        kind: ActorMail::Tick.with(n),
                    },
                );
            }
            Output::Claim { actor, cell } => self.claim(t, node, actor, cell, obs),
            Output::Heard { cell } => self.dispatch.heard(cell),
            Output::Free => {
                if let Some(Kind::Actor(a)) = self.layout.kind(node) {
                    self.dispatch.freed(a);
                }
            }
            Output::HandBack { cell } => self.hand_back(node, cell),
            Output::Bid(bid) => self.bid(t, node, bid, obs),
            Output::Deadline { cell } => {
                if let Some(at) = after(t, self.scn.dispatch.link_latency_ns) {
                    self.queue.push_mail(
                        at,
                        Mail {
                            dst: node,
                            from: node,
                            kind: ActorMail::Deadline.with(cell),
                        },
                    );
                }
            }
            Output::Extinguish { actor, cell } => {
                let put_out = {
                    let mut st = self.tasks.shared.state.borrow_mut();
                    st.as_mut().is_some_and(|s| {
                        s.nodes.fleet.claimed.remove(&cell);
                        s.world.put_out(cell)
                    })
                };
                if put_out {
                    obs.event(
                        t,
                        &Event::Extinguished {
                            actor,
                            cell: self.layout.cell(cell),
                        },
                    );
                }
            }
            Output::Event(ev) => {
                if let Event::BrokeDown { actor, .. } = ev {
                    let mut st = self.tasks.shared.state.borrow_mut();
                    if let Some(s) = st.as_mut() {
                        s.nodes.fleet.broken[actor as usize] = true;
                    }
                }
                obs.event(t, &ev);
            }
            Output::Plan {
                actor,
                goal,
                plan,
                reason,
            } => obs.event(
                t,
                &Event::Plan {
                    actor,
                    goal,
                    plan: &plan,
                    reason,
                },
            ),
        }
    }

    /// Actor `actor` begins to put out `cell`, unless another actor began first: then it is
    /// told so at once, and nothing is recorded.
    pub fn claim(
        &mut self,
        t: SimTime,
        node: NodeId,
        actor: u32,
        cell: u32,
        obs: &mut Stamped<'_>,
    ) {
        let taken = {
            let mut st = self.tasks.shared.state.borrow_mut();
            st.as_mut().is_some_and(|s| {
                let claimed = &mut s.nodes.fleet.claimed;
                match claimed.get(&cell) {
                    Some(&b) => b != actor,
                    None => {
                        claimed.insert(cell, actor);
                        false
                    }
                }
            })
        };
        if taken {
            self.mail_actor(t, node, actor, ActorMail::Taken.with(cell));
        } else {
            obs.event(
                t,
                &Event::ExtinguishStart {
                    actor,
                    cell: self.layout.cell(cell),
                },
            );
        }
    }

    /// Actor node `node` gives its fire in `cell` back; a cell it was putting out is free.
    pub fn hand_back(&mut self, node: NodeId, cell: u32) {
        let Some(Kind::Actor(actor)) = self.layout.kind(node) else {
            return;
        };
        let mut st = self.tasks.shared.state.borrow_mut();
        if let Some(s) = st.as_mut() {
            if s.nodes.fleet.claimed.get(&cell) == Some(&actor) {
                s.nodes.fleet.claimed.remove(&cell);
            }
        }
        self.dispatch.handed(actor, cell);
    }
}

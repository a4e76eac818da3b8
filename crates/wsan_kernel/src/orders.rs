//! The kernel's side of dispatch: it hands the dispatcher a round's news and carries out
//! its orders (the fires given, recorded as [`Event::Assign`]; mail to actors), gives the
//! external dispatcher's caller its view, and at the end finds the fires nobody served.

use std::rc::Rc;

use wsan_event::event::{Event, Observer, Unserved};
use wsan_event::mail::NodeId;
use wsan_model::{Cell, SimTime};

use crate::dispatch::{context, Cx, Orders, Policy};
use crate::kernel::Kernel;
use crate::state::State;
use crate::tally::{Stamped, Tally};

impl Kernel<'_> {
    /// The id the dispatcher's mail comes from: one past the last actor.
    pub fn dispatcher_id(&self) -> NodeId {
        self.layout.sensors() + 4 + self.layout.actors
    }

    /// The dispatcher acts on what the round brought; the kernel carries out its orders.
    pub fn dispatch_round(&mut self, t: SimTime, obs: &mut Stamped<'_>) {
        let news = self.dispatch.take();
        let orders = {
            let shared = Rc::clone(&self.tasks.shared);
            let mut st = shared.state.borrow_mut();
            let Some(s) = st.as_mut() else { return };
            let mut cx = context(
                s,
                &self.dispatch.known,
                obs.tally,
                &self.streams,
                t,
                &self.scn.dispatch,
            );
            self.dispatch.policy.decide(&mut cx, news)
        };
        self.carry_out_orders(t, orders, obs);
    }

    /// Records the fires given and sends the mail of `orders`, at `t`.
    pub fn carry_out_orders(&mut self, t: SimTime, orders: Orders, obs: &mut Stamped<'_>) {
        let policy = self.scn.dispatch.policy;
        for (actor, cell, cost, reassigned) in orders.given {
            obs.event(
                t,
                &Event::Assign {
                    actor,
                    cell: self.layout.cell(cell),
                    cost,
                    policy,
                    reassigned,
                },
            );
        }
        let dispatcher = self.dispatcher_id();
        for (actor, kind) in orders.mail {
            self.mail_actor(t, dispatcher, actor, kind);
        }
        for (at, from, to, kind) in orders.link {
            let from = self.layout.actor_id(from);
            self.mail_actor(at, from, to, kind);
        }
    }

    /// The dispatcher's view of the run now: for the external dispatcher's caller.
    pub fn with_cx<R>(
        &mut self,
        tally: &Tally,
        f: impl FnOnce(&mut Cx<'_>, &mut dyn Policy) -> R,
    ) -> Option<R> {
        let shared = Rc::clone(&self.tasks.shared);
        let mut st = shared.state.borrow_mut();
        let s = st.as_mut()?;
        let now = s.now;
        let mut cx = context(
            s,
            &self.dispatch.known,
            tally,
            &self.streams,
            now,
            &self.scn.dispatch,
        );
        Some(f(&mut cx, self.dispatch.policy.as_mut()))
    }
}

impl Kernel<'_> {
    /// The fires an actor heard of that no actor was ever given (nor put out), in cell order,
    /// each with why: every actor broken down, none that works can reach it from where it
    /// stands on the map it knows, it burned out by itself, or it still waited at the end.
    pub fn unserved(&self, tally: &Tally) -> Vec<(Cell, Unserved)> {
        let st = self.tasks.shared.state.borrow();
        let Some(s) = st.as_ref() else {
            return Vec::new();
        };
        let State {
            nodes, world, ctx, ..
        } = s;
        let mut out = Vec::new();
        for i in 0..(self.layout.rows * self.layout.cols) as usize {
            if !tally.heard.has(i) || tally.given.has(i) {
                continue;
            }
            let state = world.cells()[i];
            if state.phase() == wsan_world::Phase::Extinguished {
                continue;
            }
            let cell = self.layout.cell(i as u32);
            let working: Vec<usize> = (0..nodes.actors.len())
                .filter(|&j| !nodes.fleet.broken[j])
                .collect();
            let reason = if working.is_empty() {
                Unserved::NoWorkingActor
            } else if !state.is_burning() {
                Unserved::BurnedOut
            } else if working.iter().any(|&j| {
                let a = &nodes.actors[j];
                let from = a.standing().at;
                let grid = a.plan_grid(&ctx.grid, from, cell);
                nodes
                    .fleet
                    .cost(a.cfg(), a.planner(), &grid, from, cell)
                    .is_some()
            }) {
                Unserved::Pending
            } else {
                Unserved::Unreachable
            };
            out.push((cell, reason));
        }
        out
    }
}

//! The time loop: [`Kernel::begin`] before the first instant, then [`Kernel::instant`] (its
//! world events, then every round of its mail, `round.rs`) until [`Kernel::over`], then
//! [`Kernel::finish`]. [`crate::Sim`] drives it.

use wsan_event::event::{Corner, Event, Observer};
use wsan_event::mail::{ActorMail, Mail, MailKind};
use wsan_model::{SimTime, StopWhen};

use crate::kernel::{Kernel, RunStats};
use crate::ledger;
use crate::tally::{Fx, Stamped};

impl Kernel<'_> {
    /// The run before its first instant: the observer learns the layout, the world
    /// schedules its ignitions, the actors their breakdowns, the sensors their reports.
    pub fn begin(&mut self, obs: &mut Stamped<'_>) {
        tracing::debug!(
            target: "wsan_kernel",
            rows = self.layout.rows,
            cols = self.layout.cols,
            actors = self.layout.actors,
            "run starts"
        );
        {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(st) = st.as_mut() else {
                unreachable!("the state is installed by Kernel::new")
            };
            let fuel: Vec<bool> = st.world.cells().iter().map(|c| c.has_fuel()).collect();
            obs.start(&self.layout, &fuel);
            let mut fx = Fx {
                queue: &mut self.queue,
                obs,
                layout: self.layout,
                now: 0,
            };
            st.world.start(&self.scn, &mut fx);
        }
        for (a, cfg) in self.scn.actors.iter().enumerate() {
            if let Some(at) = cfg.breaks_down_at_ns {
                let id = self.layout.actor_id(a as u32);
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: id,
                        from: id,
                        kind: ActorMail::BreakDown.with(0),
                    },
                );
            }
        }
        if let Some(p) = self.scn.sensors.report_period_ns {
            for i in 0..self.layout.sensors() {
                self.queue.push_mail(
                    p,
                    Mail {
                        dst: i,
                        from: i,
                        kind: MailKind::Timer,
                    },
                );
            }
        }
        self.clock.frames = self
            .costs
            .as_ref()
            .and(obs.energy_frames())
            .filter(|f| *f > 0);
        if self.milestones(0) {
            self.clock.stopped = self.scn.run.stop_when;
        }
    }

    /// Whether the run is over: `run.stop_when` stopped it, nothing is left to happen, or
    /// the next instant lies past `run.until_s` (which then cut it short).
    pub fn over(&mut self) -> bool {
        if self.clock.stopped.is_some() {
            return true;
        }
        match self.queue.next_time() {
            None => true,
            Some(t) => match self.scn.run.until_ns.filter(|u| t > *u) {
                Some(u) => {
                    self.clock.cut_short = Some(u);
                    true
                }
                None => false,
            },
        }
    }

    /// The time of the next instant, if any.
    pub fn next_time(&self) -> Option<SimTime> {
        self.queue.next_time()
    }

    /// Carries out the next instant: its world events and every round of its mail, in
    /// turn, until it is done, `run.stop_when` stops the run, or a round leaves a decision
    /// for the external dispatcher (the rest of the instant then waits for the answer).
    pub async fn instant(&mut self, obs: &mut Stamped<'_>) {
        let Some(t0) = self.queue.next_time() else {
            return;
        };
        while self.queue.next_time() == Some(t0) && self.clock.stopped.is_none() {
            if let Some(f) = self.clock.frames {
                // The frame instant this one falls in, if not drawn yet: nothing happened
                // between the last instant and it but the drain, which is closed form.
                let at = t0 / f * f;
                if self.clock.last_frame.is_none_or(|l| at > l) {
                    self.energy_frame(at, obs);
                    self.clock.last_frame = Some(at);
                }
            }
            let Some((t, mut bucket)) = self.queue.pop() else {
                break;
            };
            self.clock.now = t;
            {
                let mut st = self.tasks.shared.state.borrow_mut();
                let Some(st) = st.as_mut() else {
                    unreachable!("the state is installed by Kernel::new")
                };
                st.now = t;
                let mut fx = Fx {
                    queue: &mut self.queue,
                    obs,
                    layout: self.layout,
                    now: t,
                };
                for w in bucket.world.drain(..) {
                    st.world.apply(t, w, &mut fx);
                }
            }
            if !bucket.mail.is_empty() {
                std::mem::swap(&mut self.round_mail, &mut bucket.mail);
                self.round(t, obs).await;
                std::mem::swap(&mut self.round_mail, &mut bucket.mail);
            }
            self.queue.recycle(bucket);
            if self.milestones(t) {
                self.clock.stopped = self.scn.run.stop_when;
                obs.tally.last = t;
            }
            if self.dispatch.is_waiting() {
                return;
            }
        }
    }

    /// The end of the run: what the observer learns last. Returns how the run went.
    pub fn finish(&mut self, obs: &mut Stamped<'_>) -> RunStats {
        let isolated: Vec<Corner> = {
            let st = self.tasks.shared.state.borrow();
            (0..4u8)
                .filter(|&k| {
                    self.topo
                        .corner_cells(k)
                        .iter()
                        .all(|&i| st.as_ref().is_some_and(|s| !s.world.alive(i)))
                })
                .collect()
        };
        // The run ends at its last event, or where `until_s` cut it short: not at the last
        // scheduled instant that turned out to change nothing (a death the fire's end
        // cancelled, a burn-out of a cell already put out).
        let end = self.clock.cut_short.unwrap_or(obs.tally.last);
        if self.clock.frames.is_some() && self.clock.last_frame.is_none_or(|l| end > l) {
            self.energy_frame(end, obs);
        }
        let energy = ledger::accounts(&self.scn).then(|| {
            let st = self.tasks.shared.state.borrow();
            Box::new(ledger::energy_summary(
                &self.scn,
                &self.layout,
                st.as_ref().map(|s| &s.world),
                &self.life,
                self.reports,
                end,
            ))
        });
        let busy_ns: Vec<SimTime> = {
            let st = self.tasks.shared.state.borrow();
            st.as_ref()
                .map(|s| s.nodes.actors.iter().map(|a| a.busy_ns(end)).collect())
                .unwrap_or_default()
        };
        let unserved = self.unserved(obs.tally);
        let unheard = obs.tally.ignited.count_without(&obs.tally.heard);
        obs.event(
            end,
            &Event::Finished {
                isolated_corners: Box::new(isolated),
                cut_short: self.clock.cut_short.is_some(),
                stopped_by: self.clock.stopped,
                energy,
                fleet: Box::new(wsan_event::event::FleetEnd {
                    busy_ns,
                    unserved,
                    unheard,
                }),
            },
        );
        RunStats {
            end_ns: end,
            rounds: self.rounds,
            tasks: 0,
            wakes: self.wakes,
        }
    }

    /// After an instant: the milestones it passed; true if `run.stop_when` ends the run.
    fn milestones(&mut self, t: SimTime) -> bool {
        let st = self.tasks.shared.state.borrow();
        let Some(world) = st.as_ref().map(|s| &s.world) else {
            return false;
        };
        self.life.look(t, world, &self.topo, self.layout.sensors());
        match self.scn.run.stop_when {
            None => false,
            Some(StopWhen::FirstDeath) => self.life.first_death.is_some(),
            Some(StopWhen::HalfDead) => self.life.half_dead.is_some(),
            Some(StopWhen::Partitioned) => self.life.partitioned.is_some(),
        }
    }

    /// Every sensor's remaining battery at `t`, for a view frame.
    fn energy_frame(&self, t: SimTime, obs: &mut Stamped<'_>) {
        let st = self.tasks.shared.state.borrow();
        if let Some(s) = st.as_ref() {
            ledger::energy_frame(&s.world, t, obs);
        }
    }
}

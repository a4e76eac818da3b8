//! What the kernel sends for the nodes: a sensor's broadcast over the radio, a corner's
//! forwards over its long links, a status report's hop toward a corner, an actor's auction
//! bids. Every point-to-point hop goes over a [`Link`] (latency, seeded loss and jitter, its
//! own draw purposes).

use wsan_event::event::{Event, Kind, Observer};
use wsan_event::mail::{ActorMail, Mail, MailKind, NodeId};
use wsan_model::time::after;
use wsan_model::{Attojoules, SimTime};
use wsan_world::rng::Purpose;
use wsan_world::Spend;

use crate::dispatch::auction::actors_link;
use crate::fleet::Bid;
use crate::kernel::Kernel;
use crate::link::{Link, Verdict};
use crate::radio::{corner_points, dist2};
use crate::tally::{Fx, Stamped};

impl Kernel<'_> {
    /// Node `node` pays `cost` to send at `t`: false if its battery could not (it died).
    fn pay_to_send(
        &mut self,
        t: SimTime,
        node: NodeId,
        cost: Attojoules,
        obs: &mut Stamped<'_>,
    ) -> bool {
        let mut st = self.tasks.shared.state.borrow_mut();
        let Some(st) = st.as_mut() else {
            return true;
        };
        let mut fx = Fx {
            queue: &mut self.queue,
            obs,
            layout: self.layout,
            now: t,
        };
        st.world.charge(t, node, cost, Spend::Transmit, &mut fx)
    }

    /// A sensor's alarm, broadcast to every live node in range (each copy's loss and
    /// jitter drawn by sender, alarm and receiver, so one receiver's fate never depends
    /// on another's).
    pub fn broadcast(&mut self, t: SimTime, from: NodeId, alarm: u32, obs: &mut Stamped<'_>) {
        let radio = self.scn.radio;
        if !radio.enabled {
            return;
        }
        if let Some(c) = self.costs.as_ref().map(|c| c.broadcast) {
            if !self.pay_to_send(t, from, c, obs) {
                return;
            }
        }
        let cell = self.layout.cell(alarm);
        obs.event(
            t,
            &Event::Transmit {
                from,
                to: None,
                alarm: cell,
            },
        );
        let mut loss = (radio.loss > 0.0).then(|| {
            self.streams
                .stream(Purpose::RADIO_LOSS, u64::from(from), alarm)
        });
        let mut jitter = (radio.jitter_ns > 0).then(|| {
            self.streams
                .stream(Purpose::RADIO_JITTER, u64::from(from), alarm)
        });
        // Copies that would arrive past the end of the clock are never delivered.
        let Some(at) = after(t, radio.hop_latency_ns) else {
            return;
        };
        let n = self.layout.sensors();
        let st = self.tasks.shared.state.borrow();
        let Some(world) = st.as_ref().map(|s| &s.world) else {
            return;
        };
        // The common case, every draw and check a no-op: no loss, no jitter, no sensor dead,
        // and the whole range inside the grid.
        if loss.is_none() && jitter.is_none() && !world.any_dead() && from < n {
            if let Some(sensors) = self.topo.inner_neighbours(from, &mut self.room) {
                let kind = MailKind::Alarm(alarm);
                let layout = self.layout;
                let corners = self.topo.corners_of(from).map(|k| layout.corner_id(k));
                let mail = |dst| Mail { dst, from, kind };
                self.queue.with_mail(at, |out| {
                    sensors.extend(out, mail);
                    out.extend(corners.map(mail));
                });
                return;
            }
        }
        let mut batch = std::mem::take(&mut self.scratch);
        batch.clear();
        let sensors = self.topo.neighbours(from, &mut self.room);
        let corners = self
            .topo
            .corners_of(from)
            .map(|k| Some(self.layout.corner_id(k)));
        for dst in sensors.chain(corners) {
            // Draw for every potential receiver, so a death elsewhere does not shift the streams.
            let lost = loss.as_mut().is_some_and(|d| d.chance(radio.loss));
            let extra = jitter.as_mut().map_or(0, |d| d.up_to(radio.jitter_ns));
            let Some(dst) = dst else { continue };
            if dst < n && !world.alive(dst) {
                continue;
            }
            if lost {
                obs.event(
                    t,
                    &Event::Loss {
                        from,
                        to: dst,
                        alarm: cell,
                    },
                );
            } else if extra == 0 {
                batch.push(Mail {
                    dst,
                    from,
                    kind: MailKind::Alarm(alarm),
                });
            } else if let Some(late) = after(at, extra) {
                self.queue.push_mail(
                    late,
                    Mail {
                        dst,
                        from,
                        kind: MailKind::Alarm(alarm),
                    },
                );
            }
        }
        self.queue.extend_mail(at, &batch);
        self.scratch = batch;
    }

    /// A corner node forwards an alarm over its long link to every actor in turn.
    pub fn forward(&mut self, t: SimTime, from: NodeId, alarm: u32, obs: &mut Stamped<'_>) {
        let c = self.scn.corners;
        let cell = self.layout.cell(alarm);
        let Some(Kind::Corner(corner)) = self.layout.kind(from) else {
            return;
        };
        obs.event(
            t,
            &Event::CornerForward {
                corner,
                alarm: cell,
            },
        );
        let link = Link {
            latency_ns: c.link_latency_ns,
            loss: c.link_loss,
            jitter_ns: 0,
            loss_purpose: Purpose::LINK_LOSS,
            jitter_purpose: Purpose::LINK_LOSS,
        };
        // The copies to each actor in turn draw from one stream.
        let mut copies = link.copies(&self.streams, u64::from(from), alarm);
        for a in 0..self.layout.actors {
            let dst = self.layout.actor_id(a);
            if let Some(c) = self
                .costs
                .as_ref()
                .map(|c| c.link[usize::from(corner) * self.layout.actors as usize + a as usize])
            {
                if !self.pay_to_send(t, from, c, obs) {
                    return;
                }
            }
            obs.event(
                t,
                &Event::Transmit {
                    from,
                    to: Some(dst),
                    alarm: cell,
                },
            );
            match copies.next(t) {
                Verdict::Lost => obs.event(
                    t,
                    &Event::Loss {
                        from,
                        to: dst,
                        alarm: cell,
                    },
                ),
                Verdict::Arrives(None) => {}
                Verdict::Arrives(Some(at)) => self.queue.push_mail(
                    at,
                    Mail {
                        dst,
                        from,
                        kind: MailKind::Alarm(alarm),
                    },
                ),
            }
        }
    }
    /// An auction bid, sent to every other working actor over the actors' link.
    pub fn bid(&mut self, t: SimTime, node: NodeId, bid: Bid, obs: &mut Stamped<'_>) {
        let (k, broken) = {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(s) = st.as_mut() else { return };
            let fleet = &mut s.nodes.fleet;
            fleet.bids.push(bid);
            ((fleet.bids.len() - 1) as u32, fleet.broken.clone())
        };
        let link = actors_link(self.scn.dispatch);
        let cell = self.layout.cell(bid.cell);
        for j in 0..self.layout.actors {
            if j == bid.actor || broken[j as usize] {
                continue;
            }
            let verdict = link.copies(&self.streams, u64::from(k), j).next(t);
            obs.event(
                t,
                &Event::Bid {
                    from: bid.actor,
                    to: j,
                    cell,
                    cost: bid.cost,
                    busy: bid.busy,
                    lost: verdict == Verdict::Lost,
                },
            );
            if let Verdict::Arrives(Some(at)) = verdict {
                self.mail_actor(at, node, j, ActorMail::Bid.with(k));
            }
        }
    }
    /// Sends status report `(origin, seq)` one hop on from `holder` toward the live corner
    /// nearest the origin: to that corner if in range, else to the live neighbour nearest
    /// it (ties by id), which must be nearer than the holder.
    pub fn report(
        &mut self,
        t: SimTime,
        holder: NodeId,
        origin: u32,
        seq: u16,
        obs: &mut Stamped<'_>,
    ) {
        let radio = self.scn.radio;
        if holder == origin {
            self.reports.sent += 1;
            if let Some(at) = self.scn.sensors.report_period_ns.and_then(|p| after(t, p)) {
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: holder,
                        from: holder,
                        kind: MailKind::Timer,
                    },
                );
            }
        }
        let points = corner_points(self.layout.rows, self.layout.cols);
        let next = {
            let st = self.tasks.shared.state.borrow();
            let Some(world) = st.as_ref().map(|s| &s.world) else {
                return;
            };
            let from = self.topo.point(origin);
            let target = (0..4u8)
                .filter(|&k| world.corner_alive(k))
                .min_by(|&a, &b| {
                    dist2(from, points[a as usize])
                        .total_cmp(&dist2(from, points[b as usize]))
                        .then(a.cmp(&b))
                });
            target.and_then(|k| {
                let goal = points[k as usize];
                let here = self.topo.point(holder);
                let d_here = dist2(here, goal);
                if self.topo.corners_of(holder).any(|c| c == k) {
                    return Some((self.layout.corner_id(k), d_here));
                }
                let mut best: Option<(f64, u32)> = None;
                for j in self.topo.neighbours(holder, &mut self.room).flatten() {
                    if !world.alive(j) {
                        continue;
                    }
                    let d = dist2(self.topo.point(j), goal);
                    if d < d_here && best.is_none_or(|(bd, bj)| d < bd || (d == bd && j < bj)) {
                        best = Some((d, j));
                    }
                }
                best.map(|(_, j)| (j, dist2(here, self.topo.point(j))))
            })
        };
        let Some((dst, hop2)) = next else {
            self.reports.unreachable += 1;
            return;
        };
        if let Some(c) = self
            .scn
            .energy
            .on()
            .then(|| self.scn.energy.tx_aj(hop2.sqrt() * self.scn.cell_size_m))
        {
            if !self.pay_to_send(t, holder, c, obs) {
                self.reports.lost += 1;
                return;
            }
        }
        let key = (u64::from(holder) << 32) | u64::from(origin);
        let hop = Link {
            latency_ns: radio.hop_latency_ns,
            loss: radio.loss,
            jitter_ns: radio.jitter_ns,
            loss_purpose: Purpose::REPORT_LOSS,
            jitter_purpose: Purpose::REPORT_JITTER,
        };
        match hop.copies(&self.streams, key, u32::from(seq)).next(t) {
            Verdict::Lost => self.reports.lost += 1,
            // A hop that would arrive past the end of the clock never does (still in flight).
            Verdict::Arrives(None) => {}
            Verdict::Arrives(Some(at)) => self.queue.push_mail(
                at,
                Mail {
                    dst,
                    from: holder,
                    kind: MailKind::Report { origin, seq },
                },
            ),
        }
    }
}

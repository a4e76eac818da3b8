//! What one run's node tasks share with the kernel: the round's mail and outputs, every
//! node's state, the world, and the scenario's settings. The kernel changes it between
//! rounds; during a round each woken task hands its node's mail to its kind's handler.

use wsan_model::SimTime;
use wsan_world::World;

use crate::inbox::{Batch, Inboxes, Round};
use crate::nodes::actor::ActorIo;
use crate::nodes::{actor, corner, sensor, Nodes, Out, Output, RunCtx};
use wsan_event::event::Kind;
use wsan_event::mail::NodeId;

/// One run's shared state.
pub(crate) struct State {
    /// The instant being processed.
    pub now: SimTime,
    /// This round's mail.
    pub round: Round,
    /// What the woken nodes did, tagged with their ids, in the order they did it.
    pub out: Vec<(NodeId, Output)>,
    /// Every node's own state.
    pub nodes: Nodes,
    /// The cells' fire and the sensors' lives.
    pub world: World,
    /// The run's settings.
    pub ctx: RunCtx,
}

impl State {
    /// Hands node `me` its group `g` of this round's mail: calls its kind's handler.
    pub fn handle(&mut self, inboxes: &mut Inboxes, me: NodeId, g: u32) {
        let range = self.round.range(g);
        let State {
            now,
            round,
            out,
            nodes,
            world,
            ctx,
        } = self;
        let Round {
            mail,
            first,
            passed,
            ..
        } = round;
        let mut batch = Batch {
            mail,
            passed: &passed[range],
            first,
        };
        let mut seen = inboxes.seen(me);
        let mut o = Out { me, list: out };
        match ctx.layout.kind(me) {
            Some(Kind::Sensor(i)) => sensor::handle(
                &mut nodes.sensors[i as usize],
                me,
                &mut batch,
                &mut seen,
                &mut o,
                ctx,
            ),
            Some(Kind::Corner(k)) => corner::handle(
                &mut nodes.corners[usize::from(k)],
                &mut batch,
                &mut seen,
                &mut o,
            ),
            Some(Kind::Actor(j)) => actor::handle(
                &mut nodes.actors[j as usize],
                &mut ActorIo {
                    now: *now,
                    batch,
                    seen,
                    out: o,
                    world,
                    ctx,
                    assigned: &nodes.assigned,
                    fleet: &nodes.fleet,
                },
            ),
            None => {}
        }
    }
}

//! `auction`: the actors bid to each other over their own link and the dispatcher only
//! passes on a fire handed back (its actor broke down), to every other working actor, to be
//! auctioned anew.

use wsan_event::mail::ActorMail;
use wsan_world::rng::Purpose;

use super::{Cx, News, Orders, Policy};
use crate::link::{Link, Verdict};

pub(crate) struct Auction;

impl Policy for Auction {
    fn decide(&mut self, cx: &mut Cx<'_>, news: News) -> Orders {
        let mut orders = Orders::default();
        let link = actors_link(cx.config);
        for (from, cell) in news.handed {
            let key = (1u64 << 63) | (u64::from(from) << 32) | u64::from(cell);
            for j in 0..cx.layout.actors {
                if j == from || cx.fleet.broken[j as usize] {
                    continue;
                }
                if let Verdict::Arrives(Some(at)) = link.copies(cx.streams, key, j).next(cx.t) {
                    orders
                        .link
                        .push((at, from, j, ActorMail::Handed.with(cell)));
                }
            }
        }
        orders
    }
}

/// The actors' own link (bids, fires handed on): `[dispatch] link_latency_s`, `link_loss`.
pub(crate) fn actors_link(d: wsan_model::DispatchConfig) -> Link {
    Link {
        latency_ns: d.link_latency_ns,
        loss: d.link_loss,
        jitter_ns: 0,
        loss_purpose: Purpose::ACTOR_LINK_LOSS,
        jitter_purpose: Purpose::ACTOR_LINK_LOSS,
    }
}

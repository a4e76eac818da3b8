//! The executor: a tokio task per node on one current-thread runtime (`LocalSet`), and
//! everything that outlives a run on its thread — the runtime, the node tasks parked between
//! runs of one layout, the buffers a run grows.
//!
//! A node's task is a thin loop ([`NodeTask`]): when the kernel puts mail in its inbox and
//! wakes it, it hands the mail to its kind's handler, goes idle and tells the kernel; it
//! holds a handle on its thread's [`Shared`] and nothing else, so its future is 16 bytes and
//! tokio keeps each task in one 128-byte cell. Tasks are spawned lazily at their node's first
//! mail. When a run ends the tasks stay parked, and the next run of the same layout (rows,
//! columns, actors) on the thread wakes them instead of spawning a task per node again; a run
//! of another layout, or the thread's end, tears them down. Nothing here decides an outcome:
//! results never depend on the order tokio polls tasks in.

use std::any::Any;
use std::cell::{Cell as StdCell, OnceCell, RefCell};
use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;
use std::task::{Context, Poll, Waker};

use crate::inbox::{Inboxes, Slot, IDLE, NO_ALARM};
use crate::state::State;
use wsan_event::event::Layout;
use wsan_event::mail::NodeId;

/// What a thread's node tasks and its kernel share.
pub(crate) struct Shared {
    /// The run in progress (`None` between runs).
    pub state: RefCell<Option<State>>,
    /// Every node's inbox; kept from run to run with the parked tasks whose wakers it holds.
    pub inboxes: RefCell<Inboxes>,
    /// Woken nodes that have not yet handled their mail.
    pending: StdCell<u32>,
    /// The kernel, waiting for them.
    kernel: StdCell<Option<Waker>>,
}

impl Shared {
    fn new(nodes: usize) -> Self {
        Shared {
            state: RefCell::new(None),
            inboxes: RefCell::new(Inboxes {
                slots: (0..nodes).map(|_| Slot::new()).collect(),
                more: Default::default(),
            }),
            pending: StdCell::new(0),
            kernel: StdCell::new(None),
        }
    }

    /// A woken node has handled its mail.
    fn went_idle(&self) {
        let p = self.pending.get() - 1;
        self.pending.set(p);
        if p == 0 {
            if let Some(w) = self.kernel.take() {
                w.wake();
            }
        }
    }
}

/// A node's task: waits for its inbox, hands the mail to its handler.
struct NodeTask {
    shared: Rc<Shared>,
    id: NodeId,
}

impl Future for NodeTask {
    type Output = ();

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        let id = self.id;
        let shared = &*self.shared;
        let mut inboxes = shared.inboxes.borrow_mut();
        let slot = &mut inboxes.slots[id as usize];
        slot.store_waker(cx);
        let g = std::mem::replace(&mut slot.state, IDLE);
        if g != IDLE {
            if let Some(state) = shared.state.borrow_mut().as_mut() {
                state.handle(&mut inboxes, id, g);
            }
            drop(inboxes);
            shared.went_idle();
        }
        Poll::Pending
    }
}

/// A thread's tasks and inboxes, parked between runs of one layout.
struct Pool {
    layout: Layout,
    local: tokio::task::LocalSet,
    shared: Rc<Shared>,
    spawned: Vec<bool>,
}

thread_local! {
    /// One current-thread runtime per thread, reused by every run on it: building one costs
    /// more than a whole small run.
    static RUNTIME: OnceCell<tokio::runtime::Runtime> = const { OnceCell::new() };
    static POOL: RefCell<Option<Pool>> = const { RefCell::new(None) };
    /// What the kernel keeps from one run on this thread to the next (its grown buffers).
    static KEPT: RefCell<Option<Box<dyn Any>>> = const { RefCell::new(None) };
}

/// What the last run on this thread kept with [`keep`], if it was a `T`; else a fresh one.
pub(crate) fn take_kept<T: Default + 'static>() -> T {
    KEPT.with_borrow_mut(Option::take)
        .and_then(|b| b.downcast::<T>().ok())
        .map_or_else(T::default, |b| *b)
}

/// Keeps `v` for the next run on this thread.
pub(crate) fn keep<T: 'static>(v: T) {
    KEPT.with_borrow_mut(|k| *k = Some(Box::new(v)));
}

/// The node tasks of one run, as the kernel drives them.
pub(crate) struct Tasks {
    pub shared: Rc<Shared>,
    spawned: Vec<bool>,
    /// Tasks spawned by this run (parked ones woken again are not counted).
    pub spawned_now: u64,
}

impl Tasks {
    /// No tasks: what a run leaves in its place once its own are parked.
    pub fn empty() -> Self {
        Tasks {
            shared: Rc::new(Shared::new(0)),
            spawned: Vec::new(),
            spawned_now: 0,
        }
    }

    /// Hands node `node` group `g` of the round's mail and wakes its task (spawning it at
    /// its first mail). The kernel then waits for [`Tasks::all_idle`].
    pub fn wake(&mut self, node: NodeId, g: u32) {
        let woken = {
            let mut inboxes = self.shared.inboxes.borrow_mut();
            let slot = &mut inboxes.slots[node as usize];
            slot.state = g;
            // Wake by reference: the slot keeps its waker, so an idle node does not clone a
            // fresh one every round (a reference-count round trip per wake-up).
            slot.waker.as_ref().map(Waker::wake_by_ref).is_some()
        };
        if !woken && !self.spawned[node as usize] {
            self.spawned[node as usize] = true;
            self.spawned_now += 1;
            tokio::task::spawn_local(NodeTask {
                shared: Rc::clone(&self.shared),
                id: node,
            });
        }
    }

    /// Sets how many woken nodes the kernel waits for.
    pub fn expect(&self, n: u32) {
        self.shared.pending.set(n);
    }

    /// Resolves when every woken node has handled its mail.
    pub async fn all_idle(&self) {
        std::future::poll_fn(|cx| {
            if self.shared.pending.get() == 0 {
                Poll::Ready(())
            } else {
                self.shared.kernel.set(Some(cx.waker().clone()));
                Poll::Pending
            }
        })
        .await
    }
}

/// The task pool for a run of `layout` on this thread: the one the last run of that layout
/// parked, else a new one (its tasks are spawned as their nodes first get mail). Every
/// inbox starts empty.
pub(crate) fn take_pool(layout: Layout) -> (tokio::task::LocalSet, Tasks) {
    let pool = match POOL.with(|p| p.borrow_mut().take()) {
        Some(pool) if pool.layout == layout => pool,
        _ => {
            let nodes = layout.sensors() as usize + 4 + layout.actors as usize;
            Pool {
                layout,
                local: tokio::task::LocalSet::new(),
                shared: Rc::new(Shared::new(nodes)),
                spawned: vec![false; nodes],
            }
        }
    };
    {
        let mut inboxes = pool.shared.inboxes.borrow_mut();
        for slot in inboxes.slots.iter_mut() {
            slot.state = IDLE;
            slot.seen = NO_ALARM;
        }
        inboxes.more.clear();
    }
    let tasks = Tasks {
        shared: pool.shared,
        spawned: pool.spawned,
        spawned_now: 0,
    };
    (pool.local, tasks)
}

/// Parks a run's tasks on the thread for the next run of the same layout (the run's state
/// must be gone from them: [`Tasks::shared`]'s state is `None`).
pub(crate) fn park(layout: Layout, local: tokio::task::LocalSet, tasks: Tasks) {
    POOL.with(|p| {
        *p.borrow_mut() = Some(Pool {
            layout,
            local,
            shared: tasks.shared,
            spawned: tasks.spawned,
        })
    });
}

/// Makes sure this thread has its runtime (a current-thread tokio runtime, built once).
pub(crate) fn runtime() -> Result<(), std::io::Error> {
    RUNTIME.with(|cell| {
        if cell.get().is_none() {
            let built = tokio::runtime::Builder::new_current_thread().build()?;
            let _ = cell.set(built);
        }
        Ok(())
    })
}

/// Runs `fut` to completion on this thread's runtime, inside `local` (where node tasks are
/// spawned). The thread-locals are borrowed for the call only: two runs on one thread each
/// keep their own task set and take turns.
pub(crate) fn block_on<F: Future>(local: &tokio::task::LocalSet, fut: F) -> F::Output {
    RUNTIME.with(|cell| match cell.get() {
        Some(rt) => local.block_on(rt, fut),
        None => unreachable!("runtime() is called before any run starts"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_node_task_fits_one_128_byte_tokio_cell() {
        // tokio aligns each task to 128 bytes; its header, core and trailer take 96, leaving
        // 32 for the future's stage.
        let shared = Rc::new(Shared::new(1));
        let task = NodeTask { shared, id: 0 };
        assert!(
            std::mem::size_of_val(&task) <= 24,
            "a node task is {} bytes",
            std::mem::size_of_val(&task)
        );
    }
}

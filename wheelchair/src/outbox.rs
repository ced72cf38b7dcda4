//! The agent's outgoing messages, sent in the order the core produced them
//! and never under the agent's lock.
//!
//! The core runs under one lock, on a Zenoh callback thread or on the tick
//! timer's worker. What it produces is pushed here while that lock is held,
//! so the queue's order is the core's order. After the lock is released the
//! same thread calls [`Outbox::drain`]: if no other thread is sending, it
//! sends everything queued, its own messages and any pushed meanwhile;
//! otherwise it returns at once and the thread already sending sends them
//! too, in order. So no thread waits for another's send (a Zenoh put into a
//! full queue waits up to 1 ms, and a Zenoh thread waiting for the lock
//! meanwhile holds up every input it reads), and a WAIT never overtakes
//! the CROSS it revises.

use std::cell::Cell;
use std::collections::VecDeque;
use std::sync::{Mutex, MutexGuard};

/// Messages waiting to be sent, and whether a thread is sending them.
#[derive(Debug)]
pub struct Outbox<M> {
    state: Mutex<State<M>>,
}

#[derive(Debug)]
struct State<M> {
    queue: VecDeque<M>,
    sending: bool,
}

impl<M> Default for Outbox<M> {
    fn default() -> Self {
        Outbox {
            state: Mutex::new(State {
                queue: VecDeque::with_capacity(16),
                sending: false,
            }),
        }
    }
}

impl<M> Outbox<M> {
    /// Queues `m` behind every message pushed before it.
    pub fn push(&self, m: M) {
        self.lock().queue.push_back(m);
    }

    /// Sends every queued message, oldest first, unless another thread is
    /// already sending (that thread then sends them). Returns how many this
    /// call sent.
    pub fn drain(&self, mut send: impl FnMut(M)) -> usize {
        {
            let mut s = self.lock();
            if s.sending || s.queue.is_empty() {
                return 0;
            }
            s.sending = true;
        }
        let sender = Sender {
            outbox: self,
            done: Cell::new(false),
        };
        let mut sent = 0;
        while let Some(m) = sender.next() {
            send(m);
            sent += 1;
        }
        sent
    }

    fn lock(&self) -> MutexGuard<'_, State<M>> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The thread that is sending: takes the next message, or gives up the
/// sending role when the queue is empty (or when `send` panics).
struct Sender<'a, M> {
    outbox: &'a Outbox<M>,
    /// The role is given up: another thread may hold it now.
    done: Cell<bool>,
}

impl<M> Sender<'_, M> {
    fn next(&self) -> Option<M> {
        let mut s = self.outbox.lock();
        let m = s.queue.pop_front();
        if m.is_none() {
            s.sending = false;
            self.done.set(true);
        }
        m
    }
}

impl<M> Drop for Sender<'_, M> {
    fn drop(&mut self) {
        if !self.done.get() {
            self.outbox.lock().sending = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn a_drain_sends_everything_queued_in_order() {
        let o = Outbox::default();
        (0..5).for_each(|i| o.push(i));
        let mut got = Vec::new();
        assert_eq!(o.drain(|m| got.push(m)), 5);
        assert_eq!(got, [0, 1, 2, 3, 4]);
        assert_eq!(o.drain(|_| panic!("nothing is left")), 0);
    }

    #[test]
    fn a_message_pushed_while_another_thread_sends_is_sent_by_that_thread_after_the_others() {
        let o = Outbox::default();
        o.push(1);
        let mut got = Vec::new();
        o.drain(|m| {
            got.push(m);
            if m == 1 {
                o.push(2);
                // This thread is sending: the second drain leaves 2 to it.
                assert_eq!(o.drain(|_| panic!("only one thread sends")), 0);
            }
        });
        assert_eq!(got, [1, 2]);
    }

    #[test]
    fn a_send_that_panics_gives_up_the_sending_role() {
        let o = Outbox::default();
        o.push(1);
        o.push(2);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            o.drain(|_| panic!("the link is gone"))
        }));
        assert!(r.is_err());
        let mut got = Vec::new();
        assert_eq!(o.drain(|m| got.push(m)), 1);
        assert_eq!(got, [2]);
    }

    /// Pushers that each push under a shared lock (as the agent's core does)
    /// and then drain: every message is sent exactly once, in push order.
    #[test]
    fn concurrent_pushers_lose_nothing_and_keep_the_order() {
        const THREADS: u64 = 4;
        const EACH: u64 = 2_000;
        let core = Arc::new(Mutex::new(0u64));
        let o = Arc::new(Outbox::default());
        let sent = Arc::new(Mutex::new(Vec::new()));
        let workers: Vec<_> = (0..THREADS)
            .map(|_| {
                let (core, o, sent) = (core.clone(), o.clone(), sent.clone());
                std::thread::spawn(move || {
                    for _ in 0..EACH {
                        {
                            let mut n = core.lock().unwrap();
                            o.push(*n);
                            *n += 1;
                        }
                        o.drain(|m| sent.lock().unwrap().push(m));
                    }
                })
            })
            .collect();
        workers.into_iter().for_each(|w| w.join().unwrap());
        assert_eq!(o.drain(|_| ()), 0, "a message was left in the queue");
        let sent = sent.lock().unwrap();
        assert_eq!(*sent, (0..THREADS * EACH).collect::<Vec<_>>());
    }
}

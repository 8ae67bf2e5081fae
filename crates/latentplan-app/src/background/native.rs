//! The background natively: one thread, jobs in order over channels.

use std::collections::VecDeque;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender, TryRecvError};
use std::time::Duration;

use super::{Finished, Job, JobKind, Waker, run};

/// The thread's ends: jobs in (with their tickets), what they send out.
type Channels = (Sender<(u64, Job)>, Receiver<Finished>);

/// A thread doing the jobs in order, started with the first.
pub(super) struct Worker {
    channels: Option<Channels>,
    /// Tickets sent to the thread and not yet back, with their kinds.
    pending: VecDeque<(u64, JobKind)>,
    /// Results of tickets up to this one are dropped ([`Worker::cancel`]).
    dropped_through: u64,
    /// What finished where no thread could start (the jobs ran here).
    inline: Vec<Finished>,
    /// No thread could be started: jobs run at submission.
    no_thread: bool,
    /// Told whenever the thread sends something.
    waker: Option<Waker>,
}

impl Worker {
    pub(super) fn new() -> Self {
        Worker {
            channels: None,
            pending: VecDeque::new(),
            dropped_through: 0,
            inline: Vec::new(),
            no_thread: false,
            waker: None,
        }
    }

    pub(super) fn set_waker(&mut self, waker: Waker) {
        self.waker = Some(waker);
    }

    fn start(waker: Option<Waker>) -> Option<Channels> {
        let (job_tx, job_rx) = mpsc::channel::<(u64, Job)>();
        let (done_tx, done_rx) = mpsc::channel();
        std::thread::Builder::new()
            .name("latentplan-background".into())
            .spawn(move || {
                let wake = || {
                    if let Some(w) = &waker {
                        w();
                    }
                };
                for (ticket, job) in job_rx {
                    let mut progress = |f: Finished| {
                        let _ = done_tx.send(f);
                        wake();
                    };
                    let end = run(ticket, job, true, &mut progress);
                    if done_tx.send(end).is_err() {
                        break;
                    }
                    wake();
                }
            })
            .map_err(|e| log::warn!("no background thread ({e}): jobs run on the UI thread"))
            .ok()?;
        Some((job_tx, done_rx))
    }

    pub(super) fn warm_up(&mut self) {
        if self.channels.is_none() && !self.no_thread {
            self.channels = Self::start(self.waker.clone());
            self.no_thread = self.channels.is_none();
        }
    }

    pub(super) fn submit(&mut self, ticket: u64, job: Job) {
        self.warm_up();
        let kind = job.kind();
        match &self.channels {
            Some((tx, _)) => match tx.send((ticket, job)) {
                Ok(()) => self.pending.push_back((ticket, kind)),
                // The thread is gone (a job panicked): the next job starts a new one.
                Err(_) => {
                    self.channels = None;
                    let why = "the background thread had stopped".to_owned();
                    self.inline.push(Finished {
                        ticket,
                        outcome: kind.failed(why),
                        ms: 0.0,
                        off_thread: true,
                        last: true,
                    });
                }
            },
            None => {
                let inline = &mut self.inline;
                let end = run(ticket, job, false, &mut |f| inline.push(f));
                self.inline.push(end);
            }
        }
    }

    pub(super) fn take(&mut self) -> Vec<Finished> {
        let mut done = std::mem::take(&mut self.inline);
        while let Some((_, rx)) = &self.channels {
            match rx.try_recv() {
                Ok(f) => self.arrived(f, &mut done),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    self.stopped(&mut done);
                    break;
                }
            }
        }
        done.retain(|f| f.ticket > self.dropped_through);
        done
    }

    fn arrived(&mut self, f: Finished, done: &mut Vec<Finished>) {
        if f.last {
            self.pending.retain(|(t, _)| *t != f.ticket);
        }
        done.push(f);
    }

    /// The thread died mid-job (a panic): what it held fails, said so.
    fn stopped(&mut self, done: &mut Vec<Finished>) {
        self.channels = None;
        for (ticket, kind) in self.pending.drain(..) {
            done.push(Finished {
                ticket,
                outcome: kind.failed("the background thread stopped (a bug; see the log)".into()),
                ms: 0.0,
                off_thread: true,
                last: true,
            });
        }
    }

    pub(super) fn cancel(&mut self) {
        if let Some(&(last, _)) = self.pending.back() {
            self.dropped_through = self.dropped_through.max(last);
        }
        if let Some(f) = self.inline.last() {
            self.dropped_through = self.dropped_through.max(f.ticket);
        }
    }

    pub(super) fn wait(&mut self, timeout_ms: f64) {
        let Some((_, rx)) = &self.channels else {
            return;
        };
        if self.pending.is_empty() {
            return;
        }
        match rx.recv_timeout(Duration::from_secs_f64(timeout_ms.max(0.0) / 1e3)) {
            Ok(f) => {
                // Kept for the next take.
                let mut done = Vec::new();
                self.arrived(f, &mut done);
                self.inline.extend(done);
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => {
                let mut done = Vec::new();
                self.stopped(&mut done);
                self.inline.extend(done);
            }
        }
    }

    pub(super) fn off_thread(&self) -> bool {
        !self.no_thread
    }
}

//! The fair queue behind [`super::RunSlots`]: who gets a run slot, and when a run must give its
//! slot up. Plain bookkeeping, no waiting and no clock of its own (every call is given `now`),
//! so its rules are unit-tested without timing.
//!
//! **The rule.** Each client has a *recent slot time*: the seconds its runs have held slots,
//! decaying with a half-life of [`HALF_LIFE`]. When a slot frees it goes to the waiting run whose
//! client has the least recent slot time (a client's own runs in arrival order), among the
//! clients under their share of the slots and runs whose memory is reserved. A run that has held
//! its slot for more than the quantum gives it up at its next chunk boundary if a run of a client
//! with less recent slot time waits ([`FairQueue::yield_turn`]), and waits its turn again.
//!
//! **Why.** First come, first served lets a few clients that keep the slots busy with costly runs
//! (≈ 5 s each) make every other client wait behind all of them: with abusers on 6 addresses, 50
//! dragging clients saw p99 20 s. Least recent slot time (a decay-usage scheduler, as classic
//! Unix time sharing) serves a light client before a heavy one, and the quantum bounds how long
//! a light client waits for a heavy one's slot to a quantum and a chunk; the half-life makes a
//! client that stops computing light again within seconds, without letting one that merely
//! paused between two costly runs start fresh.

use std::cmp::Ordering;
use std::collections::{BTreeMap, HashMap};
use std::time::{Duration, Instant};

use super::RunRefused;
use crate::limits::client_key::ClientKey;

/// Who a run is counted for: a client, or none (tools and tests: no per-client share, but one
/// party for fairness).
pub type Who = Option<ClientKey>;

/// Half-life of a client's recent slot time: what it used more than a few seconds ago hardly
/// counts. Long enough that a client looping costly runs stays heavy across the gap between two
/// of them; short enough that a client's burst is forgiven within about ten seconds.
pub const HALF_LIFE: Duration = Duration::from_secs(1);

/// Recent slot time (s) under which an idle client is forgotten.
const FORGOTTEN_S: f64 = 1e-4;

/// The queue's limits.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Slots: runs computing at once.
    pub size: usize,
    /// Runs that may wait for a slot (a run that gives its slot up waits too, past this bound).
    pub max_queue: usize,
    /// Runs one client may have computing or waiting.
    pub max_client_runs: usize,
    /// Runs one client may have computing.
    pub max_client_slots: usize,
    /// How long a run keeps its slot while others wait; `None`: until it ends.
    pub quantum: Option<Duration>,
}

#[derive(Debug)]
struct Waiter {
    who: Who,
    /// Its memory is reserved: it may take a slot.
    ready: bool,
}

#[derive(Debug)]
struct Running {
    who: Who,
    /// When it got its slot this turn.
    since: Instant,
    /// Up to when its slot time is charged to its client.
    charged: Instant,
}

#[derive(Debug)]
struct Client {
    /// Runs counted in the client's share of runs (computing or waiting, not withdrawn).
    counted: usize,
    waiting: usize,
    computing: usize,
    /// Recent slot time (s) as of `at`.
    usage_s: f64,
    at: Instant,
}

impl Client {
    fn usage_at(&self, now: Instant) -> f64 {
        let age = now.saturating_duration_since(self.at).as_secs_f64();
        self.usage_s * 0.5f64.powf(age / HALF_LIFE.as_secs_f64())
    }

    fn charge(&mut self, now: Instant, seconds: f64) {
        self.usage_s = self.usage_at(now) + seconds;
        self.at = now;
    }

    fn idle(&self) -> bool {
        self.counted == 0 && self.waiting == 0 && self.computing == 0
    }
}

/// The runs waiting and computing, and the clients' recent slot time.
#[derive(Debug)]
pub struct FairQueue {
    limits: Limits,
    free: usize,
    next_ticket: u64,
    waiting: BTreeMap<u64, Waiter>,
    running: HashMap<u64, Running>,
    clients: HashMap<Who, Client>,
}

/// Where a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Waiting,
    Computing,
    /// Released (or never admitted).
    Gone,
}

impl FairQueue {
    pub fn new(limits: Limits) -> Self {
        let limits = Limits {
            size: limits.size.max(1),
            max_client_runs: limits.max_client_runs.max(1),
            max_client_slots: limits.max_client_slots.clamp(1, limits.size.max(1)),
            ..limits
        };
        Self {
            free: limits.size,
            limits,
            next_ticket: 0,
            waiting: BTreeMap::new(),
            running: HashMap::new(),
            clients: HashMap::new(),
        }
    }

    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    pub fn waiting(&self) -> usize {
        self.waiting.len()
    }

    pub fn running(&self) -> usize {
        self.limits.size - self.free
    }

    pub fn state(&self, ticket: u64) -> State {
        if self.running.contains_key(&ticket) {
            State::Computing
        } else if self.waiting.contains_key(&ticket) {
            State::Waiting
        } else {
            State::Gone
        }
    }

    /// Admits a run of `who` (`ready`: its memory is reserved) at the back of its client's
    /// runs. Returns its ticket and the runs that got a slot (this one, if a slot was free and
    /// no one is ahead of it), or why it is refused.
    pub fn admit(&mut self, who: Who, ready: bool, now: Instant) -> Result<(u64, Vec<u64>), RunRefused> {
        self.forget_idle(now);
        if who.is_some() && self.clients.get(&who).is_some_and(|c| c.counted >= self.limits.max_client_runs) {
            return Err(RunRefused::ClientLimit { limit: self.limits.max_client_runs });
        }
        let ticket = self.next_ticket;
        self.next_ticket += 1;
        let client =
            self.clients.entry(who).or_insert(Client { counted: 0, waiting: 0, computing: 0, usage_s: 0.0, at: now });
        client.counted += 1;
        client.waiting += 1;
        self.waiting.insert(ticket, Waiter { who, ready });
        let granted = self.dispatch(now);
        if self.waiting.contains_key(&ticket) && self.waiting.len() > self.limits.max_queue {
            self.release(ticket, now);
            self.uncount(who);
            return Err(RunRefused::QueueFull { slots: self.limits.size, queue: self.waiting.len() });
        }
        Ok((ticket, granted))
    }

    /// The waiting run's memory is now reserved; returns the runs that got a slot.
    pub fn set_ready(&mut self, ticket: u64, now: Instant) -> Vec<u64> {
        if let Some(w) = self.waiting.get_mut(&ticket) {
            w.ready = true;
        }
        self.dispatch(now)
    }

    /// Takes one run out of its client's share of runs (once per admitted run).
    pub fn uncount(&mut self, who: Who) {
        if let Some(c) = self.clients.get_mut(&who) {
            c.counted = c.counted.saturating_sub(1);
        }
    }

    /// The run leaves the queue or gives back its slot; returns the runs that got a slot.
    pub fn release(&mut self, ticket: u64, now: Instant) -> Vec<u64> {
        if self.running.contains_key(&ticket) {
            self.charge(ticket, now);
            let r = self.running.remove(&ticket).expect("checked");
            if let Some(c) = self.clients.get_mut(&r.who) {
                c.computing -= 1;
            }
            self.free += 1;
        } else if let Some(w) = self.waiting.remove(&ticket)
            && let Some(c) = self.clients.get_mut(&w.who)
        {
            c.waiting -= 1;
        }
        self.dispatch(now)
    }

    /// At a chunk boundary of a computing run: charges its slot time and, if it has held its
    /// slot for more than the quantum while a run of a client with less recent slot time can
    /// take it, moves it back to the queue (keeping its ticket, so it stays first among its
    /// client's runs). Returns the runs that got a slot, or `None` if it keeps its own.
    pub fn yield_turn(&mut self, ticket: u64, now: Instant) -> Option<Vec<u64>> {
        let quantum = self.limits.quantum?;
        self.charge(ticket, now);
        let r = self.running.get(&ticket)?;
        if now.saturating_duration_since(r.since) < quantum {
            return None;
        }
        let who = r.who;
        let mine = self.usage(who, now);
        let lighter_waits =
            self.waiting.values().any(|w| w.who != who && self.eligible(w) && self.usage(w.who, now) < mine);
        if !lighter_waits {
            return None;
        }
        self.running.remove(&ticket);
        let c = self.clients.get_mut(&who).expect("a computing run's client is known");
        c.computing -= 1;
        c.waiting += 1;
        self.free += 1;
        self.waiting.insert(ticket, Waiter { who, ready: true });
        Some(self.dispatch(now))
    }

    /// A computing run that waits for its reader, not for the CPU, lends its slot: it goes back
    /// to the queue, not eligible for a slot until [`FairQueue::set_ready`] says it can compute
    /// again (it keeps its ticket, its count and its client's memory). Returns the runs that got
    /// a slot, or `None` if it was not computing.
    pub fn park(&mut self, ticket: u64, now: Instant) -> Option<Vec<u64>> {
        self.charge(ticket, now);
        let r = self.running.remove(&ticket)?;
        let c = self.clients.get_mut(&r.who).expect("a computing run's client is known");
        c.computing -= 1;
        c.waiting += 1;
        self.free += 1;
        self.waiting.insert(ticket, Waiter { who: r.who, ready: false });
        Some(self.dispatch(now))
    }

    /// The run's place among the waiting runs in the order they would get a slot now (1 = next);
    /// `None` if it does not wait.
    pub fn place(&self, ticket: u64, now: Instant) -> Option<usize> {
        let me = self.waiting.get(&ticket)?;
        let key = (self.usage(me.who, now), ticket);
        let ahead = self.waiting.iter().filter(|(t, w)| before((self.usage(w.who, now), **t), key)).count();
        Some(ahead + 1)
    }

    /// A client's recent slot time now (s), its runs' time in their slots not yet charged included.
    pub fn usage(&self, who: Who, now: Instant) -> f64 {
        let uncharged: f64 = self
            .running
            .values()
            .filter(|r| r.who == who)
            .map(|r| now.saturating_duration_since(r.charged).as_secs_f64())
            .sum();
        self.clients.get(&who).map_or(0.0, |c| c.usage_at(now)) + uncharged
    }

    fn eligible(&self, w: &Waiter) -> bool {
        w.ready
            && (w.who.is_none() || self.clients.get(&w.who).is_none_or(|c| c.computing < self.limits.max_client_slots))
    }

    fn charge(&mut self, ticket: u64, now: Instant) {
        let Some(r) = self.running.get_mut(&ticket) else { return };
        let seconds = now.saturating_duration_since(r.charged).as_secs_f64();
        r.charged = now;
        if let Some(c) = self.clients.get_mut(&r.who) {
            c.charge(now, seconds);
        }
    }

    /// Gives free slots to the lightest eligible waiters.
    fn dispatch(&mut self, now: Instant) -> Vec<u64> {
        let mut granted = Vec::new();
        while self.free > 0 {
            let best = self
                .waiting
                .iter()
                .filter(|(_, w)| self.eligible(w))
                .map(|(t, w)| (self.usage(w.who, now), *t))
                .min_by(|a, b| if before(*a, *b) { Ordering::Less } else { Ordering::Greater });
            let Some((_, ticket)) = best else { break };
            let w = self.waiting.remove(&ticket).expect("found");
            let c = self.clients.get_mut(&w.who).expect("a waiting run's client is known");
            c.waiting -= 1;
            c.computing += 1;
            self.free -= 1;
            self.running.insert(ticket, Running { who: w.who, since: now, charged: now });
            granted.push(ticket);
        }
        granted
    }

    /// Forgets clients with nothing admitted whose recent slot time has decayed away, so the
    /// book holds only the clients of the last several seconds.
    fn forget_idle(&mut self, now: Instant) {
        self.clients.retain(|_, c| !(c.idle() && c.usage_at(now) < FORGOTTEN_S));
    }
}

/// Whether key `a` (recent slot time, ticket) is served before `b`.
fn before(a: (f64, u64), b: (f64, u64)) -> bool {
    a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)) == Ordering::Less
}

#[cfg(test)]
mod tests {
    use std::net::{IpAddr, Ipv4Addr};

    use super::*;

    fn who(n: u8) -> Who {
        Some(ClientKey::exact(IpAddr::V4(Ipv4Addr::new(127, 0, 0, n))))
    }

    fn queue(size: usize, quantum_ms: Option<u64>) -> FairQueue {
        FairQueue::new(Limits {
            size,
            max_queue: 100,
            max_client_runs: 100,
            max_client_slots: size,
            quantum: quantum_ms.map(Duration::from_millis),
        })
    }

    fn ms(t0: Instant, n: u64) -> Instant {
        t0 + Duration::from_millis(n)
    }

    #[test]
    fn a_freed_slot_goes_to_the_client_with_the_least_recent_slot_time() {
        let t0 = Instant::now();
        let mut q = queue(1, None);
        // Client 1 computes for 2 s, then queues another run; client 2 then arrives.
        let (a, granted) = q.admit(who(1), true, t0).unwrap();
        assert_eq!(granted, vec![a]);
        let (a2, _) = q.admit(who(1), true, ms(t0, 10)).unwrap();
        let (b, _) = q.admit(who(2), true, ms(t0, 20)).unwrap();
        assert_eq!(q.place(b, ms(t0, 30)), Some(1), "the light newcomer is next, ahead of an earlier run");
        assert_eq!(q.place(a2, ms(t0, 30)), Some(2), "client 1's slot time counts while it computes");
        assert_eq!(q.release(a, ms(t0, 2000)), vec![b]);
        assert_eq!(q.place(a2, ms(t0, 2000)), Some(1));
        // Client 2 used 1 s, client 1 2 s (decayed): client 1 waits on.
        let (b2, _) = q.admit(who(2), true, ms(t0, 2500)).unwrap();
        assert_eq!(q.release(b, ms(t0, 2800)), vec![b2], "still lighter: client 2 goes again");
        assert!(q.usage(who(2), ms(t0, 2800)) < q.usage(who(1), ms(t0, 2800)));
    }

    #[test]
    fn a_run_past_its_quantum_gives_its_slot_to_a_lighter_client_and_gets_it_back() {
        let t0 = Instant::now();
        let mut q = queue(1, Some(30));
        let (heavy, _) = q.admit(who(1), true, t0).unwrap();
        assert_eq!(q.yield_turn(heavy, ms(t0, 100)), None, "no one waits: it keeps its slot");
        let (light, granted) = q.admit(who(2), true, ms(t0, 101)).unwrap();
        assert!(granted.is_empty());
        assert_eq!(q.place(light, ms(t0, 101)), Some(1));
        assert_eq!(q.yield_turn(heavy, ms(t0, 105)), Some(vec![light]), "past its quantum, it yields");
        assert_eq!((q.state(heavy), q.state(light)), (State::Waiting, State::Computing));
        assert_eq!(q.place(heavy, ms(t0, 105)), Some(1));
        // The light run is within its quantum, and heavier than nobody waiting: it keeps its slot.
        assert_eq!(q.yield_turn(light, ms(t0, 120)), None);
        assert_eq!(q.release(light, ms(t0, 125)), vec![heavy], "the heavy run resumes when the light one ends");
        assert_eq!(q.running(), 1);
    }

    #[test]
    fn a_run_yields_only_to_a_lighter_other_client_after_its_quantum() {
        let t0 = Instant::now();
        let mut q = queue(1, Some(30));
        let (a, _) = q.admit(who(1), true, t0).unwrap();
        let (a2, _) = q.admit(who(1), true, t0).unwrap();
        assert_eq!(q.yield_turn(a, ms(t0, 500)), None, "its own client's run does not take its slot");
        let (b, _) = q.admit(who(2), true, ms(t0, 500)).unwrap();
        assert_eq!(q.yield_turn(a, ms(t0, 510)), Some(vec![b]));
        // b within its quantum keeps the slot even though client 1's runs wait.
        assert_eq!(q.yield_turn(b, ms(t0, 520)), None);
        // Long after, b has used more recent slot time than client 1: it yields, to a (older ticket).
        assert_eq!(q.yield_turn(b, ms(t0, 2500)), Some(vec![a]));
        // Client 1 is lighter again: its next run is first once its share allows it.
        assert_eq!(q.place(a2, ms(t0, 2500)), Some(1));
    }

    #[test]
    fn without_a_quantum_a_run_keeps_its_slot() {
        let t0 = Instant::now();
        let mut q = queue(1, None);
        let (a, _) = q.admit(who(1), true, t0).unwrap();
        q.admit(who(2), true, t0).unwrap();
        assert_eq!(q.yield_turn(a, ms(t0, 5000)), None);
    }

    #[test]
    fn a_run_waiting_for_memory_is_passed_until_it_is_ready() {
        let t0 = Instant::now();
        let mut q = queue(1, None);
        let (a, _) = q.admit(who(1), true, t0).unwrap();
        let (big, _) = q.admit(who(2), false, t0).unwrap();
        let (small, _) = q.admit(who(3), true, t0).unwrap();
        assert_eq!(q.release(a, ms(t0, 10)), vec![small], "the run without memory is passed");
        assert_eq!(q.set_ready(big, ms(t0, 11)), Vec::<u64>::new(), "no slot free");
        assert_eq!(q.release(small, ms(t0, 20)), vec![big]);
    }

    #[test]
    fn the_share_of_slots_and_runs_holds_and_idle_clients_are_forgotten() {
        let t0 = Instant::now();
        let mut q = FairQueue::new(Limits {
            size: 2,
            max_queue: 1,
            max_client_runs: 2,
            max_client_slots: 1,
            quantum: Some(Duration::from_millis(30)),
        });
        let (a, _) = q.admit(who(1), true, t0).unwrap();
        let (a2, granted) = q.admit(who(1), true, t0).unwrap();
        assert!(granted.is_empty(), "a client computing its share waits although a slot is free");
        assert_eq!(q.admit(who(1), true, t0), Err(RunRefused::ClientLimit { limit: 2 }));
        let (b, granted) = q.admit(who(2), true, t0).unwrap();
        assert_eq!(granted, vec![b]);
        assert_eq!(q.admit(who(3), true, t0), Err(RunRefused::QueueFull { slots: 2, queue: 1 }));
        q.release(a, ms(t0, 100));
        q.uncount(who(1));
        assert_eq!(q.state(a2), State::Computing);
        q.release(a2, ms(t0, 200));
        q.uncount(who(1));
        q.release(b, ms(t0, 200));
        q.uncount(who(2));
        assert_eq!((q.waiting(), q.running()), (0, 0));
        q.admit(None, true, ms(t0, 60_000)).unwrap();
        assert_eq!(q.clients.len(), 1, "idle clients are forgotten once their slot time has decayed");
    }
}

//! Admission by capacity (#16 item 3), after the overload managers of Envoy and Triton: a
//! stream is admitted only while the frame rates the admitted streams ask for fit the pool's
//! measured capacity, so that admitted sessions keep their latency when more are offered than
//! the pool can serve.
//!
//! - A session's **cost** is the worker time its frames take: each batch's wall time divided
//!   among its frames (the pool measures it, `Done::service_s`), as an exponentially weighted
//!   mean per *kind* of session: tier, colour model, knobs, views × pixels, hands. Sessions of
//!   one kind share their measurements, so a new session is costed by those before it.
//! - A session's **load** is its requested frame rate (`OpenSession.fps`) times its cost.
//! - The pool's **capacity** is its worker count (each worker runs one batch at a time):
//!   load is admitted up to `max_load` × capacity (`--max-load`, default 0.85).
//! - A kind never measured is costed at the dearest kind measured at its tier (else any
//!   tier), scaled up by its pixels where it has more. Where that estimate does not fit but
//!   the pool has room, the session is admitted on trial, one at a time, as in the slow start
//!   below: a cheap kind is not kept out by a dear kind's cost (the abuse soak found a `fast`
//!   session refused for good beside one default-knob session). With nothing measured yet, one such
//!   session at a time is admitted (slow start: a burst of opens on a cold server gets one
//!   in and refuses the rest until its frames have taught the cost; clients retry). A pool
//!   carrying no load ([`IDLE_LOAD`]) always admits one session, however dear, so that the
//!   service stays usable: sessions that send nothing cannot keep it out.
//! - A session holds the slow start only while it is being measured: from its admission
//!   for [`FIRST_FRAME_GRACE`], then only while it has a frame submitted and not yet timed.
//!   A session that sends no frame cannot keep others out.
//! - A session's rate is the larger of what it asked and what it sends: the rate of its
//!   rendered frames (an exponentially weighted mean of their intervals, from its third
//!   frame), so that asking 0.001 fps and sending 72 does not hide its load; the measured
//!   interval is at least the time since its last frame, so a session that stops sending
//!   (or whose client stops reading) sheds the load it measured.
//!
//! Refusals are RESOURCE_EXHAUSTED naming the numbers and the limit.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How long a newly admitted session of an unmeasured kind keeps others of unmeasured kinds
/// waiting before its first frame arrives.
pub const FIRST_FRAME_GRACE: Duration = Duration::from_secs(1);

/// One admitted session.
struct Admitted {
    kind: Kind,
    /// Frames per second it asked for.
    fps: f64,
    admitted_at: Instant,
    /// A frame submitted and not yet timed.
    in_flight: bool,
    /// Rendered frames: count, when the last was timed, and the mean interval (EWMA).
    frames: u64,
    last_at: Option<Instant>,
    mean_interval_s: f64,
}

impl Admitted {
    /// The rate its load is counted at: the larger of the one asked and the one measured,
    /// where the measured interval is at least the time since its last frame (a session
    /// that stops sending, or whose client stops reading, sheds its measured load).
    fn rate(&self, now: Instant) -> f64 {
        match self.last_at {
            Some(last) if self.frames >= 3 && self.mean_interval_s > 0.0 => {
                let interval = self.mean_interval_s.max(now.duration_since(last).as_secs_f64());
                self.fps.max(1.0 / interval)
            }
            _ => self.fps,
        }
    }

    /// Still being measured, so that it holds the slow start.
    fn measuring(&self, s: &State, now: Instant) -> bool {
        !s.measured.contains_key(&self.kind)
            && (self.in_flight || now.duration_since(self.admitted_at) < FIRST_FRAME_GRACE)
    }
}

/// What makes two sessions cost the same per frame.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Kind {
    pub tier: &'static str,
    pub model: String,
    /// The knobs (their Debug form: every field that changes the work).
    pub knobs: String,
    pub views: usize,
    pub pixels: u64,
    pub hands: usize,
}

#[derive(Default)]
struct State {
    /// Admitted sessions by id.
    sessions: HashMap<u64, Admitted>,
    /// Seconds of worker time per frame, per kind (EWMA): measured, or the estimate an
    /// admitted session of an unmeasured kind was costed at.
    cost: HashMap<Kind, f64>,
    /// Kinds with measured frames (their count).
    measured: HashMap<Kind, u64>,
    next: u64,
}

pub struct Admission {
    state: Mutex<State>,
    capacity: f64,
    max_load: f64,
}

/// An admitted session; dropping it releases its load.
pub struct Ticket {
    id: u64,
    kind: Kind,
    admission: Arc<Admission>,
}

impl Drop for Ticket {
    fn drop(&mut self) {
        let mut s = self.admission.state.lock().expect("lock");
        s.sessions.remove(&self.id);
        metrics::gauge!("relit_admitted_load").set(load(&s) / self.admission.capacity);
    }
}

impl Ticket {
    /// A frame of this session was handed to the pool (until [`Ticket::observe`] times it,
    /// an unmeasured session holds the slow start).
    pub fn submitted(&self) {
        if let Some(a) = self.admission.state.lock().expect("lock").sessions.get_mut(&self.id) {
            a.in_flight = true;
        }
    }

    /// Record a frame's measured worker time for this session's kind, and the frame's
    /// arrival for the session's measured rate.
    pub fn observe(&self, seconds: f64) {
        let mut s = self.admission.state.lock().expect("lock");
        if let Some(a) = s.sessions.get_mut(&self.id) {
            a.in_flight = false;
            let now = Instant::now();
            if let Some(last) = a.last_at {
                let dt = now.duration_since(last).as_secs_f64();
                a.mean_interval_s = if a.frames <= 1 { dt } else { a.mean_interval_s + 0.2 * (dt - a.mean_interval_s) };
            }
            a.frames += 1;
            a.last_at = Some(now);
        }
        if !(seconds.is_finite() && seconds > 0.0) {
            return;
        }
        let first = !s.measured.contains_key(&self.kind);
        *s.measured.entry(self.kind.clone()).or_default() += 1;
        let c = s.cost.entry(self.kind.clone()).or_insert(seconds);
        // The first measurement replaces the estimate; then weight 0.1: the mean over the
        // last ~10 frames, quick to learn, slow to swing.
        if first {
            *c = seconds;
        } else {
            *c += 0.1 * (seconds - *c);
        }
    }
}

fn load(s: &State) -> f64 {
    let now = Instant::now();
    s.sessions.values().map(|a| a.rate(now) * s.cost.get(&a.kind).copied().unwrap_or(0.0)).sum()
}

/// Admitted load below this share of the pool counts as an idle pool, which admits one
/// session however dear: sessions that ask near-zero rates and send nothing cannot keep a
/// dear session out for good.
pub const IDLE_LOAD: f64 = 0.02;

/// Why a session was refused, for the status message and the metric.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    pub asked: f64,
    pub admitted: f64,
    pub capacity: f64,
    pub max_load: f64,
    pub cost_s: f64,
    pub fps: f64,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.cost_s.is_nan() {
            return write!(
                f,
                "the pool is still measuring what a session like this costs (one is admitted at a time until its \
                 first frame has been timed); retry in a moment"
            );
        }
        write!(
            f,
            "the pool is at capacity: this session asks {:.0} fps × {:.1} ms per frame = {:.2} workers, \
             admitted sessions use {:.2} of the pool's {} worker(s), and the limit (`--max-load`) is {:.2} of \
             them; retry later or ask a lower `fps`",
            self.fps,
            self.cost_s * 1e3,
            self.asked,
            self.admitted,
            self.capacity,
            self.max_load * self.capacity
        )
    }
}

impl Admission {
    pub fn new(capacity: usize, max_load: f64) -> Arc<Admission> {
        Arc::new(Admission { state: Mutex::default(), capacity: capacity.max(1) as f64, max_load })
    }

    /// The estimated worker seconds per frame of `kind` (None: nothing measured yet).
    fn estimate(s: &State, kind: &Kind) -> Option<f64> {
        if let Some(c) = s.measured.get(kind).and(s.cost.get(kind)) {
            return Some(*c);
        }
        let dearest = |same_tier: bool| {
            s.cost
                .iter()
                .filter(|(k, _)| s.measured.contains_key(*k) && (!same_tier || k.tier == kind.tier))
                .map(|(k, c)| c * (kind.pixels as f64 / k.pixels.max(1) as f64).max(1.0))
                .fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.max(c))))
        };
        dearest(true).or_else(|| dearest(false))
    }

    /// Admit a session of `kind` asking `fps` frames per second.
    pub fn admit(self: &Arc<Self>, kind: Kind, fps: f64) -> Result<Ticket, Refusal> {
        let mut s = self.state.lock().expect("lock");
        let admitted = load(&s);
        let now = Instant::now();
        let trial_held = s.sessions.values().any(|a| a.measuring(&s, now));
        if let Some(cost) = Self::estimate(&s, &kind) {
            let asked = fps * cost;
            let fits = admitted <= IDLE_LOAD * self.capacity || admitted + asked <= self.max_load * self.capacity;
            // An unmeasured kind whose estimate (a dearer kind's cost) does not fit is tried:
            // one at a time, while the pool has room, until its first frame is timed.
            let trial = !s.measured.contains_key(&kind) && !trial_held && admitted < self.max_load * self.capacity;
            if !fits && !trial {
                return Err(Refusal {
                    asked,
                    admitted,
                    capacity: self.capacity,
                    max_load: self.max_load,
                    cost_s: cost,
                    fps,
                });
            }
            // Until its kind is measured, the session's load is costed at the estimate.
            s.cost.entry(kind.clone()).or_insert(cost);
        } else if trial_held {
            return Err(Refusal {
                asked: f64::NAN,
                admitted,
                capacity: self.capacity,
                max_load: self.max_load,
                cost_s: f64::NAN,
                fps,
            });
        }
        s.next += 1;
        let id = s.next;
        s.sessions.insert(
            id,
            Admitted {
                kind: kind.clone(),
                fps,
                admitted_at: Instant::now(),
                in_flight: false,
                frames: 0,
                last_at: None,
                mean_interval_s: 0.0,
            },
        );
        metrics::gauge!("relit_admitted_load").set(load(&s) / self.capacity);
        Ok(Ticket { id, kind, admission: self.clone() })
    }

    /// Admitted load in workers (for tests and the metric).
    pub fn load(&self) -> f64 {
        load(&self.state.lock().expect("lock"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind(tier: &'static str, pixels: u64) -> Kind {
        Kind { tier, model: "student".into(), knobs: "default".into(), views: 1, pixels, hands: 1 }
    }

    #[test]
    fn sessions_are_admitted_while_their_rates_fit_the_measured_capacity() {
        let a = Admission::new(2, 0.8);
        // Nothing measured: one session is admitted, a second waits until its frames have
        // taught the cost (10 ms per frame).
        let first = a.admit(kind("lite", 1000), 30.0).unwrap();
        let wait = a.admit(kind("lite", 1000), 30.0).err().expect("slow start");
        assert!(wait.to_string().contains("still measuring"), "{wait}");
        first.submitted();
        for _ in 0..100 {
            first.observe(0.010);
        }
        // 100 frames timed back to back: measured far above the 30 fps asked; counted at
        // what it asked again once it slows (frames 40 ms apart here).
        assert!(a.load() > 0.3, "{}", a.load());
        for _ in 0..40 {
            std::thread::sleep(Duration::from_millis(40));
            first.observe(0.010);
        }
        assert!((a.load() - 0.3).abs() < 1e-6, "{}", a.load());
        // 30 fps × 10 ms = 0.3 workers each: four more fit in 1.6, the fifth does not.
        let more: Vec<Ticket> = (0..4).map(|_| a.admit(kind("lite", 1000), 30.0).unwrap()).collect();
        assert!((a.load() - 1.5).abs() < 1e-6);
        let r = a.admit(kind("lite", 1000), 30.0).err().expect("over capacity");
        assert!((r.asked - 0.3).abs() < 1e-6 && (r.admitted - 1.5).abs() < 1e-6, "{r:?}");
        let msg = r.to_string();
        assert!(msg.contains("--max-load") && msg.contains("1.60") && msg.contains("30 fps"), "{msg}");
        // An unmeasured kind at the tier is costed at the dearest there, scaled by its pixels
        // (4× the pixels: 40 ms): 2 × 40 ms fits in the 0.1 left.
        let slow = a.admit(kind("lite", 4000), 2.0).unwrap();
        assert!((a.load() - 1.58).abs() < 1e-6, "{}", a.load());
        // While it is unmeasured, another of its kind is costed at the estimate.
        assert!(a.admit(kind("lite", 4000), 3.0).is_err(), "3 × 40 ms = 0.12 does not fit in 0.02");
        drop(slow);
        // Closing sessions frees their load.
        drop(more);
        assert!((a.load() - 0.3).abs() < 1e-6);
        drop(first);
        assert_eq!(a.load(), 0.0);
        // An idle pool always admits one session, however dear.
        let lone = a.admit(kind("paper", 1 << 20), 240.0).unwrap();
        lone.observe(1.0);
        assert!(a.admit(kind("paper", 1 << 20), 1.0).is_err());
        drop(lone);
        assert!(a.admit(kind("paper", 1 << 20), 240.0).is_ok());
    }

    /// A session that sends no frame holds the slow start only for the grace; one with a
    /// frame in flight holds it until that frame is timed.
    #[test]
    fn a_session_without_frames_does_not_hold_the_slow_start() {
        let a = Admission::new(1, 0.85);
        let silent = a.admit(kind("lite", 1000), 0.001).unwrap();
        assert!(a.admit(kind("lite", 1000), 30.0).is_err(), "within the grace");
        std::thread::sleep(FIRST_FRAME_GRACE + Duration::from_millis(50));
        let honest = a.admit(kind("lite", 1000), 30.0).expect("the silent session no longer holds the door");
        honest.submitted();
        std::thread::sleep(FIRST_FRAME_GRACE + Duration::from_millis(50));
        assert!(a.admit(kind("lite", 1000), 30.0).is_err(), "a frame in flight is being measured");
        honest.observe(0.01);
        assert!(a.admit(kind("lite", 1000), 10.0).is_ok(), "measured: admitted by cost");
        drop(silent);
    }

    /// Sessions that ask near-zero rates and send nothing do not keep out a session dearer
    /// than the pool: an idle pool admits one however dear (the abuse soak found the door
    /// locked for good by four such sessions, once a dear kind was measured).
    #[test]
    fn sessions_that_send_nothing_do_not_keep_a_dear_session_out() {
        let a = Admission::new(1, 0.85);
        let measured = a.admit(kind("lite", 1000), 1.0).unwrap();
        measured.observe(0.05);
        drop(measured);
        let silent: Vec<Ticket> = (0..4).map(|_| a.admit(kind("lite", 1000), 0.001).unwrap()).collect();
        assert!(a.load() < IDLE_LOAD);
        // 30 fps × 50 ms = 1.5 workers: more than the pool, admitted because it is idle.
        let dear = a.admit(kind("lite", 1000), 30.0).expect("an idle pool admits one session");
        assert!(a.admit(kind("lite", 1000), 30.0).is_err(), "the pool now carries the dear one");
        drop((dear, silent));
    }

    /// An unmeasured kind whose estimate (the dearest kind's cost) does not fit is tried,
    /// one at a time while the pool has room, and then admitted by what it really costs.
    #[test]
    fn an_unmeasured_kind_that_looks_too_dear_is_tried() {
        let a = Admission::new(1, 0.85);
        let dear = a.admit(kind("lite", 1000), 10.0).unwrap();
        dear.observe(0.05);
        assert!((a.load() - 0.5).abs() < 1e-6);
        let mut cheap = kind("lite", 1000);
        cheap.knobs = "fast".into();
        // Estimated at 50 ms: 30 fps is 1.5 workers, but the pool has room: on trial.
        let first = a.admit(cheap.clone(), 30.0).expect("tried");
        assert!(a.admit(cheap.clone(), 30.0).is_err(), "one trial at a time");
        first.submitted();
        first.observe(0.005);
        // Measured at 5 ms: 30 × 5 ms = 0.15 each; 0.5 + 0.15 + 0.15 = 0.8 fits in 0.85.
        let second = a.admit(cheap.clone(), 30.0).expect("admitted by its measured cost");
        assert!(a.admit(cheap, 30.0).is_err(), "0.95 does not fit");
        drop((dear, first, second));
        // No trial without room: a dear session alone fills the pool (20 × 50 ms).
        let full = a.admit(kind("lite", 1000), 20.0).unwrap();
        assert!(a.load() > 0.85);
        let mut other = kind("lite", 1000);
        other.knobs = "other".into();
        assert!(a.admit(other, 1.0).is_err(), "a full pool tries nothing");
        drop(full);
    }

    /// A session that stops sending frames (or whose client stops reading, so that nothing
    /// more renders) sheds the rate it measured, down to what it asked.
    #[test]
    fn a_session_that_stops_sending_sheds_its_measured_load() {
        let a = Admission::new(1, 0.85);
        let t = a.admit(kind("lite", 1000), 1.0).unwrap();
        for _ in 0..6 {
            std::thread::sleep(Duration::from_millis(20));
            t.observe(0.01);
        }
        let busy = a.load();
        assert!(busy > 0.2, "about 50 frames/s × 10 ms: {busy}");
        std::thread::sleep(Duration::from_millis(400));
        let later = a.load();
        assert!((0.01 - 1e-9..0.03).contains(&later), "at most 1 / 0.4 s, at least the 1 fps asked: {later}");
    }

    /// A session is counted at the rate it sends when that is more than it asked.
    #[test]
    fn load_counts_the_rate_sent_not_only_the_rate_asked() {
        let a = Admission::new(1, 0.85);
        let t = a.admit(kind("lite", 1000), 0.001).unwrap();
        for _ in 0..8 {
            std::thread::sleep(Duration::from_millis(20));
            t.observe(0.01);
        }
        // About 50 frames/s × 10 ms = 0.5 workers, not 0.001 × 10 ms.
        let l = a.load();
        assert!(l > 0.2 && l < 0.6, "{l}");
    }
}

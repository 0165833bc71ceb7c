//! The watches that end a run whose switching cannot be integrated: Zeno behaviour (firings
//! that come ever faster towards an accumulation point) and chattering (many switches of one
//! event or condition within a short time, such as a sliding mode of an `if`).

use std::collections::VecDeque;

/// Detects Zeno behaviour: an event whose firings come ever faster towards an accumulation
/// point (a ball bouncing with restitution below 1 bounces infinitely often before a finite
/// time). Past that point the integrator cannot resolve the events and the model leaves its
/// domain silently (the ball falls through the floor), so the run stops with an error instead.
/// The rule: [`ZENO_FIRINGS`] consecutive firings of one event, each less than
/// [`ZENO_RATIO`] times the previous interval, the last interval below
/// [`ZENO_SPAN`] of the simulated span. A periodic event (constant intervals) never trips it.
pub(super) struct ZenoWatch {
    /// Per user event: time of the last firing, last interval, consecutive shrinking firings.
    last: Vec<(Option<f64>, Option<f64>, usize)>,
    span: f64,
}

/// Consecutive geometrically shrinking firings that make an accumulation.
const ZENO_FIRINGS: usize = 8;
/// Interval ratio below which a firing counts as shrinking.
const ZENO_RATIO: f64 = 0.9;
/// Interval, as a fraction of the simulated span, below which shrinking firings are Zeno.
const ZENO_SPAN: f64 = 1e-6;

impl ZenoWatch {
    pub(super) fn new(n_events: usize, span: f64) -> Self {
        Self {
            last: vec![(None, None, 0); n_events],
            span,
        }
    }

    /// Records a firing of event `k` at `t`; returns the interval and count when it is Zeno.
    pub(super) fn fired(&mut self, k: usize, t: f64) -> Option<(f64, usize)> {
        let (last_t, last_dt, count) = &mut self.last[k];
        if let Some(lt) = *last_t {
            let dt = t - lt;
            let shrinking = last_dt.is_some_and(|p| dt < ZENO_RATIO * p);
            *count = if shrinking { *count + 1 } else { 0 };
            *last_dt = Some(dt);
            if *count >= ZENO_FIRINGS && dt < ZENO_SPAN * self.span {
                *last_t = Some(t);
                return Some((dt, *count));
            }
        }
        *last_t = Some(t);
        None
    }
}

/// Detects chattering: one event firing, or one condition switching, [`CHATTER_SWITCHES`] times
/// within [`CHATTER_SPAN`] of the simulated span. A condition that switches back and forth that
/// fast is a sliding mode (`der(x) = if(x < 0, c, -c)` holds `x` at 0 by switching infinitely
/// often) or a switch that round-off keeps re-arming; the integrator cannot resolve either, and
/// silently stepping over it gives a wrong answer, so the run stops with an error naming it.
/// A periodic event must be faster than `CHATTER_SWITCHES / (CHATTER_SPAN * span)` to trip it
/// (200,000 per simulated span at the defaults); Zeno accumulation is caught first by
/// [`ZenoWatch`], whose intervals shrink.
pub(super) struct ChatterWatch {
    /// Per watched item: the times of its last switches (at most `CHATTER_SWITCHES`).
    recent: Vec<VecDeque<f64>>,
    window: f64,
}

/// Switches of one event or condition that make chattering, if they fall within the window.
pub(super) const CHATTER_SWITCHES: usize = 20;
/// The window, as a fraction of the simulated span.
pub(super) const CHATTER_SPAN: f64 = 1e-4;

impl ChatterWatch {
    pub(super) fn new(n: usize, span: f64) -> Self {
        Self {
            recent: vec![VecDeque::new(); n],
            window: CHATTER_SPAN * span,
        }
    }

    /// Records a switch of item `k` at `t`; returns the number of switches and the time they
    /// took when they are chattering.
    pub(super) fn switched(&mut self, k: usize, t: f64) -> Option<(usize, f64)> {
        let q = &mut self.recent[k];
        if q.len() == CHATTER_SWITCHES {
            q.pop_front();
        }
        q.push_back(t);
        let first = *q.front()?;
        (q.len() == CHATTER_SWITCHES && t - first <= self.window)
            .then_some((CHATTER_SWITCHES, t - first))
    }
}

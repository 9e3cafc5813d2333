//! [`schedule`]: when `vsr bag play` publishes what — the recorded messages at their log-time
//! offsets divided by `--rate`, optionally `/clock` (`rosgraph_msgs/Clock` with the bag time,
//! as `ros2 bag play --clock` does, default 40 Hz) and the recorded service requests
//! (`--publish-service-requests`). The DDS side (publishers with [`ChannelInfo::qos`]) is the
//! caller's; this part is pure so it can be tested without a network. Clock ticks are not
//! planned ahead but generated as playback reaches them ([`Plan::iter`]), so a tiny `--rate`
//! (millions of ticks per recorded second) costs nothing up front.

use crate::error::{BagError, Result};
use crate::reader::{BagMessage, ChannelInfo};
use std::collections::BTreeSet;
use std::time::Duration;
use vsr_msgs::builtin_interfaces::Time;
use vsr_msgs::service_msgs::ServiceEventInfo;

/// Options of a replay.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayOptions {
    /// Playback speed factor (1 = recorded timing); must be finite and > 0.
    pub rate: f64,
    /// Play only these topics (all if `None`).
    pub topics: Option<Vec<String>>,
    /// Publish `/clock` at this rate in Hz of wall time, with the bag's time (`None` = off).
    pub clock_hz: Option<f64>,
    /// Also replay service requests, one per recorded call (from REQUEST_SENT events, or
    /// REQUEST_RECEIVED where the client side was not recorded).
    pub service_requests: bool,
}

impl Default for PlayOptions {
    fn default() -> Self {
        PlayOptions {
            rate: 1.0,
            topics: None,
            clock_hz: None,
            service_requests: false,
        }
    }
}

/// One thing to publish, `at` after the start of playback.
#[derive(Clone, Debug, PartialEq)]
pub enum PlayItem<'a> {
    /// A recorded message, for a publisher on `msg.channel` (topic, type, QoS).
    Message {
        /// Offset from the start of playback.
        at: Duration,
        /// The message.
        msg: &'a BagMessage,
    },
    /// A service request to send: a `_service_event` message whose event carries the request
    /// (decode it as `vsr_msgs::ServiceEvent<Req, Resp>` and call `msg.channel.service`).
    ServiceRequest {
        /// Offset from the start of playback.
        at: Duration,
        /// The service event.
        msg: &'a BagMessage,
    },
    /// A `/clock` tick carrying this bag time.
    Clock {
        /// Offset from the start of playback.
        at: Duration,
        /// The bag time to publish.
        time: Time,
    },
}

impl PlayItem<'_> {
    /// Offset from the start of playback.
    pub fn at(&self) -> Duration {
        match self {
            PlayItem::Message { at, .. }
            | PlayItem::ServiceRequest { at, .. }
            | PlayItem::Clock { at, .. } => *at,
        }
    }
}

fn wall(offset_ns: u64, rate: f64) -> Duration {
    // `as u64` saturates: a tiny rate puts late messages ~584 years ahead, never a panic.
    Duration::from_nanos((offset_ns as f64 / rate).round() as u64)
}

/// The highest `/clock` rate, in Hz of wall time (the player sleeps with millisecond timers).
pub const MAX_CLOCK_HZ: f64 = 1000.0;

/// The `/clock` ticks of a replay, computed when asked for ([`ClockTicks::tick`]), never all
/// at once: tick k is published k / hz s of wall time after the start and carries the bag time
/// start + k · rate / hz s, from the first message to the last. Their number is about
/// hz · span / rate, unbounded for a tiny `--rate`, so a plan never holds them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClockTicks {
    /// Log time of the first message, ns.
    pub start_ns: u64,
    /// Log time of the last message minus the first, ns.
    pub span_ns: u64,
    /// Ticks per second of wall time.
    pub hz: f64,
    /// Playback speed factor.
    pub rate: f64,
}

impl ClockTicks {
    /// Tick `k`: (offset from the start of playback, bag time), or `None` past the bag's end.
    pub fn tick(&self, k: u64) -> Option<(Duration, Time)> {
        let wall_ns = (k as f64 * 1e9 / self.hz).round();
        let bag_ns = (k as f64 * (self.rate / self.hz * 1e9)).floor();
        // Past the end (or NaN), or so late that no Duration holds it.
        let in_bag = bag_ns <= self.span_ns as f64;
        let representable = wall_ns < u64::MAX as f64;
        if !in_bag || !representable {
            return None;
        }
        let t = self.start_ns.saturating_add(bag_ns as u64);
        Some((
            Duration::from_nanos(wall_ns as u64),
            Time::from_nanos(i64::try_from(t).unwrap_or(i64::MAX)),
        ))
    }
}

/// A replay plan: the recorded messages and service requests to send, sorted by time, and the
/// `/clock` ticks, merged in time order by [`Plan::iter`] as playback goes.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan<'a> {
    items: Vec<PlayItem<'a>>,
    clock: Option<ClockTicks>,
}

impl<'a> Plan<'a> {
    /// The messages and service requests (no clock ticks), sorted by `at`.
    pub fn items(&self) -> &[PlayItem<'a>] {
        &self.items
    }

    /// The `/clock` ticks, if asked for.
    pub fn clock(&self) -> Option<&ClockTicks> {
        self.clock.as_ref()
    }

    /// Nothing to play (an empty bag, or no wanted topic and no clock).
    pub fn is_empty(&self) -> bool {
        self.items.is_empty() && self.clock.and_then(|c| c.tick(0)).is_none()
    }

    /// Everything to publish in time order, clock ticks generated on the way; at equal times a
    /// clock tick follows the messages.
    pub fn iter(&self) -> PlanIter<'_, 'a> {
        PlanIter {
            plan: self,
            next_item: 0,
            next_tick: 0,
        }
    }
}

/// The iterator of [`Plan::iter`].
#[derive(Clone, Debug)]
pub struct PlanIter<'p, 'a> {
    plan: &'p Plan<'a>,
    next_item: usize,
    next_tick: u64,
}

impl<'a> Iterator for PlanIter<'_, 'a> {
    type Item = PlayItem<'a>;

    fn next(&mut self) -> Option<PlayItem<'a>> {
        let item = self.plan.items.get(self.next_item);
        let tick = self.plan.clock.and_then(|c| c.tick(self.next_tick));
        match (item, tick) {
            (Some(i), Some((at, _))) if i.at() <= at => {
                self.next_item += 1;
                Some(i.clone())
            }
            (_, Some((at, time))) => {
                self.next_tick += 1;
                Some(PlayItem::Clock { at, time })
            }
            (Some(i), None) => {
                self.next_item += 1;
                Some(i.clone())
            }
            (None, None) => None,
        }
    }
}

/// The replay plan of `messages` (in log-time order, as [`crate::BagReader::messages`] gives
/// them). Service-event messages are only replayed as requests. Bad options (a rate that is not
/// a positive number, a clock rate outside (0, [`MAX_CLOCK_HZ`]]) are
/// [`BagError::InvalidOption`].
pub fn schedule<'a>(messages: &'a [BagMessage], opts: &PlayOptions) -> Result<Plan<'a>> {
    if !(opts.rate.is_finite() && opts.rate > 0.0) {
        return Err(BagError::InvalidOption(format!(
            "rate must be a positive number, got {}",
            opts.rate
        )));
    }
    if let Some(hz) = opts.clock_hz {
        if !(hz.is_finite() && hz > 0.0 && hz <= MAX_CLOCK_HZ) {
            return Err(BagError::InvalidOption(format!(
                "clock rate must be in (0, {MAX_CLOCK_HZ}] Hz, got {hz}"
            )));
        }
    }
    let wanted = |c: &ChannelInfo| {
        opts.topics.as_ref().is_none_or(|t| {
            t.iter()
                .any(|x| *x == c.topic || c.service.as_deref() == Some(x.as_str()))
        })
    };
    let Some(start) = messages.iter().map(|m| m.log_time).min() else {
        return Ok(Plan {
            items: Vec::new(),
            clock: None,
        });
    };
    let end = messages.iter().map(|m| m.log_time).max().unwrap_or(start);
    let mut items = Vec::new();
    // Calls whose client side was recorded: replay the REQUEST_SENT, not the server's copy.
    let client_side: BTreeSet<(String, [u8; 16], i64)> = messages
        .iter()
        .filter_map(|m| {
            let i = m.service_event_info()?;
            (i.event_type == ServiceEventInfo::REQUEST_SENT)
                .then(|| (m.channel.topic.clone(), i.client_gid, i.sequence_number))
        })
        .collect();
    for m in messages.iter().filter(|m| wanted(&m.channel)) {
        let at = wall(m.log_time - start, opts.rate);
        match m.service_event_info() {
            None if m.channel.is_service_event() => {}
            None => items.push(PlayItem::Message { at, msg: m }),
            Some(i) if opts.service_requests => {
                let key = (m.channel.topic.clone(), i.client_gid, i.sequence_number);
                let pick = i.event_type == ServiceEventInfo::REQUEST_SENT
                    || (i.event_type == ServiceEventInfo::REQUEST_RECEIVED
                        && !client_side.contains(&key));
                if pick {
                    items.push(PlayItem::ServiceRequest { at, msg: m });
                }
            }
            Some(_) => {}
        }
    }
    items.sort_by_key(PlayItem::at);
    let clock = opts.clock_hz.map(|hz| ClockTicks {
        start_ns: start,
        span_ns: end - start,
        hz,
        rate: opts.rate,
    });
    Ok(Plan { items, clock })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    fn ticks(rate: f64, hz: f64, span_s: f64) -> ClockTicks {
        ClockTicks {
            start_ns: 1_000_000_000,
            span_ns: (span_s * 1e9) as u64,
            hz,
            rate,
        }
    }

    #[test]
    fn clock_ticks_follow_wall_time_and_bag_time() {
        let c = ticks(2.0, 40.0, 2.0);
        assert_eq!(
            c.tick(0),
            Some((Duration::ZERO, Time::from_nanos(1_000_000_000)))
        );
        assert_eq!(
            c.tick(3),
            Some((Duration::from_millis(75), Time::from_nanos(1_150_000_000)))
        );
        // 2 s of bag at rate 2 = 1 s of wall time: ticks 0..=40
        assert!(c.tick(40).is_some() && c.tick(41).is_none());
    }

    /// A tiny rate makes the number of ticks astronomical (1e-12: ~4e14 over 10 s of bag): the
    /// plan is made at once and holds none of them; they come one at a time, 1/hz apart.
    #[test]
    fn a_tiny_rate_plans_no_tick_in_advance() {
        for rate in [1e-6, 1e-12, 1e-300, f64::MIN_POSITIVE] {
            let t = Instant::now();
            let opts = PlayOptions {
                rate,
                clock_hz: Some(MAX_CLOCK_HZ),
                ..PlayOptions::default()
            };
            let plan = schedule(&[], &opts).expect("empty");
            assert!(plan.is_empty());
            let c = ticks(rate, MAX_CLOCK_HZ, 10.0);
            let first: Vec<_> = (0..1000).map_while(|k| c.tick(k)).collect();
            assert_eq!(first.len(), 1000, "rate {rate}");
            for (k, (at, time)) in first.iter().enumerate() {
                assert_eq!(*at, Duration::from_millis(k as u64), "rate {rate}");
                assert!(time.to_nanos() >= 1_000_000_000);
            }
            // very late ticks are still computed, not enumerated
            assert!(c
                .tick(u64::MAX / 2)
                .is_none_or(|(at, _)| at > Duration::from_secs(1)));
            assert!(t.elapsed() < Duration::from_secs(1), "rate {rate}");
        }
    }

    #[test]
    fn clock_rate_is_bounded() {
        for hz in [0.0, -1.0, f64::NAN, f64::INFINITY, MAX_CLOCK_HZ * 1.01] {
            let opts = PlayOptions {
                clock_hz: Some(hz),
                ..PlayOptions::default()
            };
            assert!(
                matches!(schedule(&[], &opts), Err(BagError::InvalidOption(_))),
                "{hz}"
            );
        }
    }
}

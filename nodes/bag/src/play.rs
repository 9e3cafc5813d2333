//! [`schedule`]: when `vsr bag play` publishes what — the recorded messages at their log-time
//! offsets divided by `--rate`, optionally `/clock` (`rosgraph_msgs/Clock` with the bag time,
//! as `ros2 bag play --clock` does, default 40 Hz) and the recorded service requests
//! (`--publish-service-requests`). The DDS side (publishers with [`ChannelInfo::qos`]) is the
//! caller's; this part is pure so it can be tested without a network.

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
    Duration::from_nanos((offset_ns as f64 / rate).round() as u64)
}

/// The replay plan of `messages` (in log-time order, as [`crate::BagReader::messages`] gives
/// them), sorted by `at`. Service-event messages are only replayed as requests.
pub fn schedule<'a>(messages: &'a [BagMessage], opts: &PlayOptions) -> Result<Vec<PlayItem<'a>>> {
    if !(opts.rate.is_finite() && opts.rate > 0.0) {
        return Err(BagError::InvalidOption(format!(
            "rate must be a positive number, got {}",
            opts.rate
        )));
    }
    if let Some(hz) = opts.clock_hz {
        if !(hz.is_finite() && hz > 0.0 && hz <= 10_000.0) {
            return Err(BagError::InvalidOption(format!(
                "clock rate must be in (0, 10000] Hz, got {hz}"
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
        return Ok(Vec::new());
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
    if let Some(hz) = opts.clock_hz {
        // Ticks every 1/hz s of wall time = rate/hz s of bag time, from the first to the last.
        let step_ns = (opts.rate / hz * 1e9).max(1.0);
        let mut k = 0u64;
        loop {
            let offset = (k as f64 * step_ns) as u64;
            if offset > end - start {
                break;
            }
            let t = i64::try_from(start + offset).unwrap_or(i64::MAX);
            items.push(PlayItem::Clock {
                at: wall(offset, opts.rate),
                time: Time::from_nanos(t),
            });
            k += 1;
        }
    }
    // Stable: at equal times the clock tick (pushed last) follows the messages.
    items.sort_by_key(PlayItem::at);
    Ok(items)
}

//! Service calls with timeouts (ros2-client has none).

use std::time::Duration;

use ros2_client::{Client, Context, Message, Node};

use crate::graph;

/// Why a call failed.
#[derive(Debug, thiserror::Error)]
pub enum CallError {
    /// No server matched in time.
    #[error("service {service} not available after {waited:?} (is the node running, on this ROS_DOMAIN_ID, with the same RMW_IMPLEMENTATION?)")]
    NoService {
        /// Service name.
        service: String,
        /// How long we waited.
        waited: Duration,
    },
    /// The reply did not come in time.
    #[error("service {service}: no reply within {waited:?}")]
    Timeout {
        /// Service name.
        service: String,
        /// How long we waited.
        waited: Duration,
    },
    /// Sending or receiving failed.
    #[error("service {service}: {reason}")]
    Failed {
        /// Service name.
        service: String,
        /// What failed.
        reason: String,
    },
}

/// Waits until the service's server is there: ros2-client's match tracking (needs a running
/// Spinner, and misses matches that happened before the Spinner listened), or else the DDS graph
/// showing the server's request reader and reply writer, plus a 2-s grace period for both sides
/// to finish matching (otherwise the first request or reply can go to nobody).
pub async fn wait_for_service<Req, Resp>(
    client: &Client<Req, Resp>,
    node: &Node,
    context: &Context,
    service: &str,
    timeout: Duration,
) -> Result<(), CallError>
where
    Req: Message + 'static,
    Resp: Message + 'static,
{
    // Registers this service's client-side event writer for `call` (service introspection).
    let _ = crate::introspection::for_service(
        &context.domain_participant(),
        service,
        crate::introspection::Role::Client,
    );
    let by_graph = async {
        while !graph::service_server_present(context, service) {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        // The server's side of discovery can lag ours: a request sent before the server's reader
        // has matched our writer is lost (volatile QoS). 0.5 s was seen to be too short on a busy
        // 2-core machine (a `vsr call evaluate` got no reply); 2 s has not been.
        tokio::time::sleep(Duration::from_millis(2000)).await;
    };
    let waited = async {
        tokio::select! {
            _ = client.wait_for_service(node) => {},
            _ = by_graph => {},
        }
    };
    tokio::time::timeout(timeout, waited)
        .await
        .map_err(|_| CallError::NoService {
            service: service.to_string(),
            waited: timeout,
        })
}

/// Time [`wait_for_event_readers`] gives a recorder's reader, once matched on our side, to
/// match our event writer on its side.
pub const EVENT_READER_GRACE: Duration = Duration::from_millis(500);

/// How long [`wait_for_event_readers`] looks for a recorder on a graph that shows none.
pub const RECORDER_DISCOVERY: Duration = Duration::from_millis(500);

/// For a client that lives for one call (`vsr call`): waits at most `max` until a recorder reads
/// this client's service events. A recorder (a participant reading some `…/_service_event`
/// topic) subscribes to the client's new event topic only once it has discovered the client's
/// event writer, and its reader takes our samples only once it has matched our writer in turn;
/// a call made before that has its REQUEST_SENT and RESPONSE_RECEIVED go to nobody. A recorder
/// that discovery has not shown yet is waited for [`RECORDER_DISCOVERY`] (a client sees the
/// server's endpoints before it has learnt the rest of the graph); then, with no recorder on the
/// graph, it returns.
pub async fn wait_for_event_readers(context: &Context, service: &str, max: Duration) {
    let Some(ev) = crate::introspection::get(service, crate::introspection::Role::Client) else {
        return;
    };
    let dp = context.domain_participant();
    let ours = format!("rt{}", crate::introspection::event_topic(service));
    let start = tokio::time::Instant::now();
    let deadline = start + max;
    while tokio::time::Instant::now() < deadline {
        let readers = dp.discovered_readers();
        let recorder = readers.iter().any(|r| {
            r.subscription_topic_data
                .topic_name
                .ends_with(crate::introspection::EVENT_TOPIC_SUFFIX)
        });
        if !recorder {
            if start.elapsed() >= RECORDER_DISCOVERY {
                return;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
            continue;
        }
        let wanted = readers
            .iter()
            .filter(|r| r.subscription_topic_data.topic_name == ours)
            .count();
        if wanted > 0 && usize::try_from(ev.matched_readers()).unwrap_or(0) >= wanted {
            // we have matched the recorder's reader; it must still learn of our new writer
            // (discovery's other direction), or it drops what we write first
            tokio::time::sleep(EVENT_READER_GRACE).await;
            return;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Sends one request and waits at most `timeout` for its reply.
pub async fn call<Req, Resp>(
    client: &Client<Req, Resp>,
    service: &str,
    request: Req,
    timeout: Duration,
) -> Result<Resp, CallError>
where
    Req: Message + Clone + 'static,
    Resp: Message + 'static,
{
    let intro = crate::introspection::get(service, crate::introspection::Role::Client);
    let exchange = async {
        let Some(i) = &intro else {
            return client
                .async_call_service(request)
                .await
                .map_err(|e| format!("{e:?}"));
        };
        let id = client
            .async_send_request(request.clone())
            .await
            .map_err(|e| format!("{e:?}"))?;
        i.request_sent(&id, &request);
        let resp = client
            .async_receive_response(id)
            .await
            .map_err(|e| format!("{e:?}"))?;
        i.response_received(&id, &resp);
        Ok(resp)
    };
    match tokio::time::timeout(timeout, exchange).await {
        Err(_) => Err(CallError::Timeout {
            service: service.to_string(),
            waited: timeout,
        }),
        Ok(Err(reason)) => Err(CallError::Failed {
            service: service.to_string(),
            reason,
        }),
        Ok(Ok(r)) => Ok(r),
    }
}

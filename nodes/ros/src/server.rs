//! A service loop that never dies on a bad request.
//!
//! Each request is handled in its own task (so a slow one does not block the others) and answered
//! when its handler finishes; a handler that panics is answered with a failure. Requests that do not
//! deserialise are logged once per peer participant, with a hint about the service mapping.

use std::collections::HashSet;
use std::future::Future;
use std::sync::Arc;

use futures::StreamExt;
use ros2_client::{dds::rustdds::DomainParticipant, Message, ReadError, Server, ServiceMapping};

use crate::log::RosLogger;
use crate::shutdown::Shutdown;

/// Counts and reports undecodable requests: once per peer participant.
pub struct BadRequestLog {
    service: String,
    request_topic: String,
    mapping: ServiceMapping,
    participant: DomainParticipant,
    warned: HashSet<String>,
    count: u64,
}

/// The hint logged with an undecodable request.
pub fn mapping_hint(mapping: ServiceMapping) -> String {
    match mapping {
        ServiceMapping::Enhanced => "mapping mismatch? this server uses the Enhanced mapping \
             (rmw_fastrtps_cpp, the ROS default); the client may use the Cyclone mapping \
             (RMW_IMPLEMENTATION=rmw_cyclonedds_cpp): start this node with the client's \
             RMW_IMPLEMENTATION"
            .to_string(),
        ServiceMapping::Cyclone => "mapping mismatch? this server uses the Cyclone mapping \
             (rmw_cyclonedds_cpp); the client may use the Enhanced mapping (rmw_fastrtps_cpp, \
             the ROS default): start this node with the client's RMW_IMPLEMENTATION"
            .to_string(),
        ServiceMapping::Basic => "mapping mismatch? this server uses the Basic mapping \
             (Connext basic); the client may use the Enhanced or Cyclone mapping"
            .to_string(),
    }
}

impl BadRequestLog {
    /// A log for service `service` (ROS name) whose request topic is `request_topic` (DDS name).
    pub fn new(
        service: &str,
        mapping: ServiceMapping,
        participant: DomainParticipant,
    ) -> BadRequestLog {
        BadRequestLog {
            service: service.to_string(),
            request_topic: format!("rq{service}Request"),
            mapping,
            participant,
            warned: HashSet::new(),
            count: 0,
        }
    }

    /// Undecodable requests so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Records one undecodable request; returns the message if this one should be logged loudly.
    pub fn record(&mut self, err: &ReadError) -> Option<String> {
        self.count += 1;
        let writers: Vec<String> = self
            .participant
            .discovered_writers()
            .iter()
            .filter(|w| w.publication_topic_data.topic_name == self.request_topic)
            .map(|w| format!("{:?}", w.publication_topic_data.key.prefix))
            .collect();
        let new: Vec<String> = writers
            .into_iter()
            .filter(|p| self.warned.insert(p.clone()))
            .collect();
        if new.is_empty() && self.count > 1 {
            return None;
        }
        let peers = if new.is_empty() {
            "an unknown peer".to_string()
        } else {
            new.join(", ")
        };
        Some(format!(
            "{}: cannot decode a request from {peers} ({err}); {}. Ignored; further errors from \
             this peer are logged at debug level",
            self.service,
            mapping_hint(self.mapping)
        ))
    }
}

/// Serves `server` until `shutdown`, answering each request with `handler`; a handler that
/// panics is answered with `failure(reason)`.
pub async fn serve<Req, Resp, H, Fut>(
    server: Arc<Server<Req, Resp>>,
    mut bad: BadRequestLog,
    logger: Arc<RosLogger>,
    shutdown: Shutdown,
    failure: fn(String) -> Resp,
    handler: H,
) where
    Req: Message + Send + Sync + 'static,
    Resp: Message + Send + Sync + 'static,
    H: Fn(Req) -> Fut + Send + Sync + 'static,
    Fut: Future<Output = Resp> + Send + 'static,
{
    let service = bad.service.clone();
    let intro = crate::introspection::for_service(
        &bad.participant,
        &service,
        crate::introspection::Role::Server,
    );
    let stream = server.receive_request_stream();
    futures::pin_mut!(stream);
    loop {
        let item = tokio::select! {
            _ = shutdown.wait() => break,
            item = stream.next() => item,
        };
        match item {
            None => break,
            Some(Ok((id, req))) => {
                if let Some(i) = &intro {
                    i.request_received(&id, &req);
                }
                let fut = handler(req);
                let intro = intro.clone();
                let srv = Arc::clone(&server);
                let lg = Arc::clone(&logger);
                let name = service.clone();
                tokio::spawn(async move {
                    let resp = match tokio::spawn(fut).await {
                        Ok(r) => r,
                        Err(e) => {
                            lg.error(format!("{name}: handler failed: {e}"));
                            failure(format!("internal error while serving {name}: {e}"))
                        }
                    };
                    if let Some(i) = &intro {
                        i.response_sent(&id, &resp);
                    }
                    if let Err(e) = srv.async_send_response(id, resp).await {
                        lg.warn(format!("{name}: cannot send response: {e:?}"));
                    }
                });
            }
            Some(Err(e)) => match bad.record(&e) {
                Some(msg) => logger.warn(msg),
                None => tracing::debug!("{service}: undecodable request #{} ({e})", bad.count()),
            },
        }
    }
}

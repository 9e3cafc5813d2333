//! What the recorder knows about the suite: its topics with the QoS their publishers use, the
//! `vsr_msgs` types by DDS name, and the services (for event channels and request replay).

use std::marker::PhantomData;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;
use ros2_client::{Client, QosProfile};
use vsr_bag::{BagMessage, BagWriter, ChannelId};
use vsr_msgs::{RosInterface, RosService, ServiceEvent};
use vsr_ros::{qos, RosNode};

/// A topic of the suite and the QoS its publishers offer (`nodes/src/node/*`).
#[derive(Clone, Debug)]
pub struct KnownTopic {
    /// ROS name.
    pub topic: &'static str,
    /// ROS type, `pkg/msg/Type`.
    pub ros_type: &'static str,
    /// The publishers' QoS.
    pub qos: QosProfile,
    /// A latched topic that volatile publishers use too (`vsr call report-terrain`, ROS tools):
    /// the recorder then reads it with a volatile reader beside the transient-local one.
    pub also_volatile: bool,
}

/// Every topic the suite's nodes publish.
pub fn known_topics() -> Vec<KnownTopic> {
    let t = |topic, ros_type, qos| KnownTopic {
        topic,
        ros_type,
        qos,
        also_volatile: false,
    };
    vec![
        t(
            "/vsr/robot_state",
            vsr_msgs::RobotState::TYPE,
            qos::ros_default(),
        ),
        t(
            "/vsr/markers",
            vsr_msgs::visualization_msgs::MarkerArray::TYPE,
            qos::ros_default(),
        ),
        t("/clock", vsr_msgs::rosgraph_msgs::Clock::TYPE, qos::clock()),
        // Latched by the repertoire, its only publisher.
        t("/vsr/gait", vsr_msgs::Gait::TYPE, qos::latched()),
        // Latched by the launcher (`launch::bootstrap`); `vsr call report-terrain` and ROS tools
        // may publish it volatile: the recorder reads both (see `recorder`).
        KnownTopic {
            also_volatile: true,
            ..t(
                "/vsr/terrain",
                vsr_msgs::TerrainReport::TYPE,
                qos::latched(),
            )
        },
        t(
            "/vsr/optimisation_progress",
            vsr_msgs::OptimisationProgress::TYPE,
            qos::ros_default(),
        ),
    ]
}

/// The ROS type (`pkg/msg/Type`) of a DDS type name, if `vsr_msgs` has its definition.
pub fn ros_type_of_dds(dds: &str) -> Option<String> {
    vsr_msgs::all_types()
        .into_iter()
        .find(|t| vsr_msgs::dds_type_name(t) == dds && vsr_msgs::definition_of(t).is_ok())
}

/// A service type of the suite, type-erased.
pub trait ServiceKind: Send + Sync {
    /// `pkg/srv/Srv`.
    fn ros_type(&self) -> &'static str;
    /// Adds the `<service>/_service_event` channel to a bag.
    fn add_channel(&self, writer: &BagWriter, service: &str) -> vsr_bag::Result<ChannelId>;
    /// A client that replays recorded requests of `service` to the live server.
    fn replayer(&self, node: &mut RosNode, service: &str) -> anyhow::Result<Arc<dyn Replayer>>;
}

/// Sends recorded requests of one service.
pub trait Replayer: Send + Sync {
    /// Decodes the request of a recorded request event and sends it; the response is awaited
    /// in a task (at most `timeout`); returns that task, which yields whether a reply came.
    fn send(
        &self,
        event: &BagMessage,
        timeout: Duration,
    ) -> anyhow::Result<tokio::task::JoinHandle<bool>>;
    /// Waits until the server is there (at most `timeout`).
    fn wait<'a>(
        &'a self,
        node: &'a RosNode,
        timeout: Duration,
    ) -> std::pin::Pin<Box<dyn std::future::Future<Output = bool> + Send + 'a>>;
}

struct Kind<S>(PhantomData<fn() -> S>);

type Job<Req> = (Req, Duration, tokio::sync::oneshot::Sender<bool>);

/// Replays one service's requests through one client, one call at a time and in recorded order
/// (ros2-client loses replies when calls on one client overlap): a worker task takes them from a
/// queue.
struct ServiceReplayer<S: RosService> {
    client: Arc<Client<S::Request, S::Response>>,
    service: String,
    queue: tokio::sync::mpsc::UnboundedSender<Job<S::Request>>,
}

fn split(ros_type: &str) -> (&str, &str) {
    let pkg = ros_type.split('/').next().unwrap_or_default();
    let name = ros_type.rsplit('/').next().unwrap_or_default();
    (pkg, name)
}

impl<S> ServiceKind for Kind<S>
where
    S: RosService,
    S::Request: Send + Sync,
    S::Response: Send + Sync,
{
    fn ros_type(&self) -> &'static str {
        S::TYPE
    }

    fn add_channel(&self, writer: &BagWriter, service: &str) -> vsr_bag::Result<ChannelId> {
        writer.add_service::<S>(service).map(|c| c.channel())
    }

    fn replayer(&self, node: &mut RosNode, service: &str) -> anyhow::Result<Arc<dyn Replayer>> {
        let (pkg, name) = split(S::TYPE);
        let client = node
            .client::<S::Request, S::Response>(service, pkg, name)
            .with_context(|| format!("client for {service}"))?;
        let client = Arc::new(client);
        let (queue, mut jobs) = tokio::sync::mpsc::unbounded_channel::<Job<S::Request>>();
        let worker_client = Arc::clone(&client);
        let name = service.to_string();
        tokio::spawn(async move {
            while let Some((req, timeout, done)) = jobs.recv().await {
                let ok = match vsr_ros::client::call(&worker_client, &name, req, timeout).await {
                    Ok(_) => true,
                    Err(e) => {
                        tracing::warn!("replayed request: {e}");
                        false
                    }
                };
                let _ = done.send(ok);
            }
        });
        Ok(Arc::new(ServiceReplayer::<S> {
            client,
            service: service.to_string(),
            queue,
        }))
    }
}

impl<S> Replayer for ServiceReplayer<S>
where
    S: RosService,
    S::Request: Send + Sync,
    S::Response: Send + Sync,
{
    fn send(
        &self,
        event: &BagMessage,
        timeout: Duration,
    ) -> anyhow::Result<tokio::task::JoinHandle<bool>> {
        let ev: ServiceEvent<S::Request, S::Response> = event
            .decode()
            .with_context(|| format!("{}: undecodable service event", event.channel.topic))?;
        let req =
            ev.request.into_iter().next().with_context(|| {
                format!("{}: request event without request", event.channel.topic)
            })?;
        let (done, answered) = tokio::sync::oneshot::channel();
        self.queue
            .send((req, timeout, done))
            .map_err(|_| anyhow::anyhow!("{}: replay worker stopped", self.service))?;
        Ok(tokio::spawn(async move { answered.await.unwrap_or(false) }))
    }

    fn wait<'a>(
        &'a self,
        node: &'a RosNode,
        timeout: Duration,
    ) -> std::pin::Pin<Box<dyn std::future::Future<Output = bool> + Send + 'a>> {
        Box::pin(async move {
            vsr_ros::client::wait_for_service(
                &self.client,
                &node.node,
                &node.context,
                &self.service,
                timeout,
            )
            .await
            .is_ok()
        })
    }
}

fn kind<S>() -> Box<dyn ServiceKind>
where
    S: RosService,
    S::Request: Send + Sync,
    S::Response: Send + Sync,
{
    Box::new(Kind::<S>(PhantomData))
}

/// Every service type of the suite that `vsr_msgs` defines.
pub fn service_kinds() -> Vec<Box<dyn ServiceKind>> {
    vec![
        kind::<vsr_msgs::Evaluate>(),
        kind::<vsr_msgs::Optimise>(),
        kind::<vsr_msgs::GetGait>(),
        kind::<vsr_msgs::ListArchives>(),
        kind::<vsr_msgs::GetArchive>(),
        kind::<vsr_msgs::RunGait>(),
        kind::<vsr_msgs::StoreArchive>(),
    ]
}

/// The service kind whose events have DDS type `dds` (`pkg::srv::dds_::Srv_Event_`) or ROS
/// type `ros` (`pkg/srv/Srv_Event`).
pub fn service_kind_of(name: &str) -> Option<Box<dyn ServiceKind>> {
    service_kinds().into_iter().find(|k| {
        let ev = format!("{}_Event", k.ros_type());
        name == ev || name == vsr_msgs::dds_type_name(&ev)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups() {
        assert_eq!(
            ros_type_of_dds("vsr_msgs::msg::dds_::RobotState_").as_deref(),
            Some("vsr_msgs/msg/RobotState")
        );
        assert_eq!(
            ros_type_of_dds("rosgraph_msgs::msg::dds_::Clock_").as_deref(),
            Some("rosgraph_msgs/msg/Clock")
        );
        assert!(ros_type_of_dds("rcl_interfaces::msg::dds_::Log_").is_none());
        let k = service_kind_of("vsr_msgs::srv::dds_::Evaluate_Event_").expect("evaluate");
        assert_eq!(k.ros_type(), "vsr_msgs/srv/Evaluate");
        assert!(service_kind_of("vsr_msgs/srv/GetGait_Event").is_some());
        assert!(service_kind_of("vsr_msgs::srv::dds_::Evaluate_Request_").is_none());
        for t in known_topics() {
            assert!(
                vsr_msgs::definition_of(t.ros_type).is_ok(),
                "{}",
                t.ros_type
            );
        }
    }
}

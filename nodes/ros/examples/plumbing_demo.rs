//! The vsr-ros plumbing in one small node, used by the Cyclone DDS interop test
//! (`tests/interop/run_plumbing.sh`).
//!
//! Node `/vsr_demo/demo` (rename with `--ros-args -r __node:=… -r __ns:=…`). Parameters: `greeting`
//! (string), `factor` (integer). Serves `~/add_two_ints` (`example_interfaces/srv/AddTwoInts`,
//! answering `factor * (a + b)`), publishes `~/greeting` (`std_msgs/String`) every 100 ms and
//! `/clock` (`rosgraph_msgs/Clock`, 10 s of sim time per wall second), logs to rosout. Exits on
//! SIGINT/SIGTERM or after `VSR_RUN_SECS`.

use std::sync::Arc;
use std::time::Duration;

use ros2_client::{Message, ParameterValue};
use serde::{Deserialize, Serialize};
use vsr_ros::{clock::ClockPublisher, qos, shutdown, NodeSpec, RosNode, Shutdown};

#[derive(Debug, Clone, Serialize, Deserialize)]
struct AddTwoIntsRequest {
    a: i64,
    b: i64,
}
impl Message for AddTwoIntsRequest {}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct AddTwoIntsResponse {
    sum: i64,
}
impl Message for AddTwoIntsResponse {}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct StringMsg {
    data: String,
}
impl Message for StringMsg {}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() -> anyhow::Result<()> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let spec = NodeSpec {
        namespace: "/vsr_demo".into(),
        name: "demo".into(),
        parameters: vec![
            ("greeting".into(), ParameterValue::String("hello".into())),
            ("factor".into(), ParameterValue::Integer(1)),
        ],
    };
    let (mut rn, _rest) = RosNode::start(&spec, &argv)?;
    let factor = rn.param_i64("factor").unwrap_or(1);
    let greeting = rn.param_str("greeting").unwrap_or("hello").to_string();
    let (server, bad, service) = rn.server::<AddTwoIntsRequest, AddTwoIntsResponse>(
        "~/add_two_ints",
        "example_interfaces",
        "AddTwoInts",
    )?;
    let greet_pub =
        rn.publisher::<StringMsg>("~/greeting", "std_msgs", "String", &qos::ros_default())?;
    let clock = ClockPublisher::new(&mut rn.node)?;
    let _spin = rn.spawn_spinner()?;
    let logger = Arc::clone(&rn.logger);
    logger.info(format!(
        "demo up as {}, mapping {:?}, service {service}",
        rn.identity.fully_qualified_name(),
        rn.mapping
    ));

    let stop = Shutdown::new();
    let srv_task = tokio::spawn(vsr_ros::serve(
        Arc::new(server),
        bad,
        Arc::clone(&logger),
        stop.clone(),
        |_| AddTwoIntsResponse { sum: 0 },
        move |req: AddTwoIntsRequest| async move {
            AddTwoIntsResponse {
                sum: factor.saturating_mul(req.a.saturating_add(req.b)),
            }
        },
    ));
    let s2 = stop.clone();
    let pub_task = tokio::spawn(async move {
        let mut tick = tokio::time::interval(Duration::from_millis(100));
        let mut n = 0u64;
        while !s2.is_triggered() {
            tokio::select! { _ = tick.tick() => {}, _ = s2.wait() => break }
            n += 1;
            clock.publish_secs(n as f64);
            if let Err(e) = greet_pub.publish(StringMsg {
                data: format!("{greeting} {n}"),
            }) {
                tracing::debug!("publish: {e:?}");
            }
        }
    });
    let reason = shutdown::wait_for_stop(&stop, shutdown::run_limit_from_env()).await;
    logger.info(format!("demo stopping: {reason:?}"));
    let _ = srv_task.await;
    let _ = pub_task.await;
    Ok(())
}

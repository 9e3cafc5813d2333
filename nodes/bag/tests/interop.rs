//! Bags written by BagWriter, opened by independent readers (rosbags Reader and AnyReader,
//! mcap + mcap_ros2) through tests/bag/check_bag.py, and by our own reader and info.

mod common;

use common::*;
use serde_json::json;
use std::collections::BTreeMap;
use vsr_bag::*;
use vsr_msgs::rosgraph_msgs::Clock;
use vsr_msgs::visualization_msgs::{Marker, MarkerArray};
use vsr_msgs::*;

const T0: u64 = 1_765_000_000_000_000_000;

struct Written {
    stats: WriterStats,
    first: BTreeMap<String, serde_json::Value>,
}

/// Writes a bag with several topics and three services; returns the writer's figures.
fn write_bag(dir: &std::path::Path, opts: BagWriterOptions) -> Written {
    let w = BagWriter::create(dir, opts).expect("create");
    let robot = w
        .add_topic_for::<RobotState>("/vsr/robot_state", &[QosProfile::reliable(10)])
        .expect("topic");
    let gait_t = w
        .add_topic_for::<Gait>("/vsr/gait", &[QosProfile::transient_local(1)])
        .expect("topic");
    let prog = w
        .add_topic_for::<OptimisationProgress>("/vsr/progress", &[QosProfile::default()])
        .expect("topic");
    let markers = w
        .add_topic_for::<MarkerArray>("/vsr/markers", &[QosProfile::default()])
        .expect("topic");
    let clock = w
        .add_topic_for::<Clock>("/clock", &[QosProfile::best_effort(1)])
        .expect("topic");
    let terrain = w
        .add_topic_for::<TerrainReport>("/vsr/terrain", &[QosProfile::default()])
        .expect("topic");
    let get_gait = w
        .add_service::<GetGait>("/vsr/repertoire/get_gait")
        .expect("service");
    let evaluate = w
        .add_service::<Evaluate>("/vsr/sim_0/evaluate")
        .expect("service");
    let list = w
        .add_service::<ListArchives>("/vsr/repertoire/list_archives")
        .expect("service");

    let mut first = BTreeMap::new();
    for step in 0..200u64 {
        let t = T0 + step * 10_000_000;
        let s = robot_state(step);
        if step == 0 {
            first.insert(
                "/vsr/robot_state".to_string(),
                serde_json::to_value(&s).expect("json"),
            );
        }
        w.write(robot, &s, t + 1000, t).expect("write");
        let c = Clock {
            clock: s.header.stamp,
        };
        w.write(clock, &c, t + 2000, t).expect("write");
        if step % 20 == 0 {
            let p = OptimisationProgress {
                job_id: "job-1".into(),
                algorithm: "map-elites".into(),
                terrain: "flat".into(),
                evaluations: step * 10,
                budget: 2000,
                best_fitness: step as f64 * 0.01,
                qd_score: step as f64,
                coverage: step as f64 / 400.0,
                done: step == 180,
                message: format!("{step} of 200"),
            };
            if step == 0 {
                first.insert(
                    "/vsr/progress".to_string(),
                    serde_json::to_value(&p).expect("json"),
                );
            }
            w.write(prog, &p, t + 3000, t).expect("write");
            let m = Marker {
                ns: "voxels".into(),
                id: step as i32,
                type_: Marker::LINE_STRIP,
                points: s.voxels.iter().map(|v| v.centre).collect(),
                text: "ü".into(),
                ..Marker::default()
            };
            w.write(
                markers,
                &MarkerArray {
                    markers: vec![m.clone(), m],
                },
                t + 4000,
                t,
            )
            .expect("write");
        }
        if step % 50 == 0 {
            let g = common::gait(5, step);
            if step == 0 {
                first.insert(
                    "/vsr/gait".to_string(),
                    serde_json::to_value(&g).expect("json"),
                );
            }
            w.write(gait_t, &g, t + 5000, t).expect("write");
            let r = TerrainReport {
                header: s.header.clone(),
                terrain: "spiky".into(),
            };
            w.write(terrain, &r, t + 6000, t).expect("write");
        }
    }
    // service calls: get_gait (server side), evaluate (all four events), list (server side)
    let req = GetGaitRequest {
        terrain: "spiky".into(),
    };
    let resp = GetGaitResponse {
        ok: true,
        message: String::new(),
        elite: Elite {
            gait: common::gait(5, 3),
            fitness: 1.5,
            squish: 0.3,
            wobble: 0.4,
            cell: 12,
            evaluation: 99,
        },
        source: "transfer".into(),
        archive_id: "flat-1".into(),
    };
    for seq in 1..=3 {
        let n = w
            .write_service_call(
                get_gait,
                &ServiceCall {
                    client_gid: [7; 16],
                    sequence_number: seq,
                    request: &req,
                    response: Some(&resp),
                    request_time_ns: T0 + seq as u64 * 100_000_000,
                    response_time_ns: T0 + seq as u64 * 100_000_000 + 5_000_000,
                    side: CallSide::Server,
                },
            )
            .expect("call");
        assert_eq!(n, 2);
    }
    let ereq = EvaluateRequest {
        terrain: "flat".into(),
        duration: 10.0,
        gaits: vec![common::gait(5, 1), common::gait(5, 2)],
    };
    let eresp = EvaluateResponse {
        ok: true,
        message: String::new(),
        results: vec![Evaluation::default(); 2],
    };
    let n = w
        .write_service_call(
            evaluate,
            &ServiceCall {
                client_gid: [9; 16],
                sequence_number: 1,
                request: &ereq,
                response: Some(&eresp),
                request_time_ns: T0 + 500_000_000,
                response_time_ns: T0 + 900_000_000,
                side: CallSide::Both,
            },
        )
        .expect("call");
    assert_eq!(n, 4);
    // an unanswered call: only the request is recorded
    let n = w
        .write_service_call(
            list,
            &ServiceCall {
                client_gid: [1; 16],
                sequence_number: 5,
                request: &ListArchivesRequest::default(),
                response: None,
                request_time_ns: T0 + 1_000_000_000,
                response_time_ns: 0,
                side: CallSide::Server,
            },
        )
        .expect("call");
    assert_eq!(n, 1);
    let stats = w.close().expect("close");
    Written { stats, first }
}

fn expect_json(w: &Written, version: u32, distro: &str) -> serde_json::Value {
    let counts: BTreeMap<String, u64> = w
        .stats
        .topics
        .iter()
        .map(|t| (t.topic.clone(), t.messages))
        .collect();
    json!({
        "counts": counts,
        "first": w.first,
        "event_kinds": {
            "/vsr/repertoire/get_gait/_service_event": [1, 2, 1, 2, 1, 2],
            "/vsr/sim_0/evaluate/_service_event": [0, 1, 2, 3],
            "/vsr/repertoire/list_archives/_service_event": [1],
        },
        "version": version,
        "ros_distro": distro,
        // rmw integers: reliability 1 reliable / 2 best effort; durability 1 transient local / 2 volatile
        "qos": {
            "/vsr/robot_state": {"depth": 10, "reliability": 1, "durability": 2, "history": 1},
            "/vsr/gait": {"depth": 1, "reliability": 1, "durability": 1, "history": 1},
            "/clock": {"depth": 1, "reliability": 2, "durability": 2, "history": 1},
        },
    })
}

#[test]
fn jazzy_bag_is_read_by_rosbags_and_mcap_ros2() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("jazzy_bag");
    let w = write_bag(&dir, BagWriterOptions::default());
    assert_eq!(w.stats.messages, 200 * 2 + 10 * 2 + 4 * 2 + 6 + 4 + 1);
    assert!(dir.join("metadata.yaml").exists() && dir.join("jazzy_bag_0.mcap").exists());
    check_with_python(&dir, &expect_json(&w, 9, "jazzy"));
}

#[test]
fn humble_v8_bag_is_read_by_rosbags() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("humble_bag");
    let opts = BagWriterOptions {
        metadata_version: MetadataVersion::V8,
        ..Default::default()
    };
    let w = write_bag(&dir, opts);
    let text = std::fs::read_to_string(dir.join("metadata.yaml")).expect("metadata");
    assert!(text.contains("version: 8"), "{text}");
    // QoS is a string holding integer enums, as Humble's rosbag2 parses it
    let meta = vsr_bag::metadata::BagMetadata::from_file_yaml(&text).expect("parse");
    let q = &meta.topics_with_message_count[0]
        .topic_metadata
        .offered_qos_profiles;
    let s = q.as_str().expect("v8 QoS must be a YAML string");
    assert!(
        s.contains("history: 1") && s.contains("reliability: 1") && s.contains("durability: 2"),
        "{s}"
    );
    check_with_python(&dir, &expect_json(&w, 8, "humble"));
}

#[cfg(feature = "zstd")]
#[test]
fn zstd_bag_is_read_by_rosbags_and_mcap_ros2() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("zstd_bag");
    let w = write_bag(
        &dir,
        BagWriterOptions {
            compression: Compression::Zstd,
            ..Default::default()
        },
    );
    let i = info(&dir).expect("info");
    assert_eq!(i.compression, vec!["zstd".to_string()]);
    check_with_python(&dir, &expect_json(&w, 9, "jazzy"));
}

#[test]
fn reader_and_info_agree_with_the_writer() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("bag");
    let w = write_bag(&dir, BagWriterOptions::default());
    let r = BagReader::open(&dir).expect("open");
    let all = r.messages().expect("messages");
    assert_eq!(all.len() as u64, w.stats.messages);
    assert!(
        all.windows(2).all(|p| p[0].log_time <= p[1].log_time),
        "log-time order"
    );
    let robot: Vec<_> = all
        .iter()
        .filter(|m| m.channel.topic == "/vsr/robot_state")
        .collect();
    assert_eq!(robot.len(), 200);
    for (i, m) in robot.iter().enumerate() {
        assert_eq!(
            m.decode::<RobotState>().expect("decode"),
            robot_state(i as u64)
        );
        assert_eq!(m.log_time, T0 + i as u64 * 10_000_000 + 1000);
        assert_eq!(m.publish_time, T0 + i as u64 * 10_000_000);
        assert_eq!(m.channel.qos, vec![QosProfile::reliable(10)]);
        assert_eq!(m.channel.type_name, "vsr_msgs/msg/RobotState");
    }
    let clock = r
        .channels()
        .iter()
        .find(|c| c.topic == "/clock")
        .expect("clock");
    assert_eq!(clock.qos, vec![QosProfile::best_effort(1)]);
    let no_events = r.messages_where(|c| !c.is_service_event()).expect("filter");
    assert_eq!(no_events.len(), 200 * 2 + 10 * 2 + 4 * 2);

    let i = info(&dir).expect("info");
    assert_eq!(i.message_count, w.stats.messages);
    for t in &w.stats.topics {
        assert_eq!(i.count(&t.topic), Some(t.messages), "{}", t.topic);
    }
    let gg = i
        .services
        .iter()
        .find(|s| s.name == "/vsr/repertoire/get_gait")
        .expect("service");
    assert_eq!(
        (gg.type_name.as_str(), gg.events, gg.calls),
        ("vsr_msgs/srv/GetGait", 6, 3)
    );
    assert_eq!(gg.events_by_kind, [0, 3, 3, 0]);
    let ev = i
        .services
        .iter()
        .find(|s| s.name == "/vsr/sim_0/evaluate")
        .expect("service");
    assert_eq!(
        (ev.events, ev.calls, ev.events_by_kind),
        (4, 1, [1, 1, 1, 1])
    );
    assert_eq!(
        i.duration_ns(),
        w.stats.end_ns.unwrap_or(0) - w.stats.start_ns.unwrap_or(0)
    );
    let text = i.to_string();
    assert!(text.contains("Topic: /vsr/robot_state"), "{text}");
    assert!(text.contains("Count: 200"), "{text}");
    assert!(text.contains("Service: /vsr/repertoire/get_gait | Type: vsr_msgs/srv/GetGait | Event Count: 6 | Calls: 3"), "{text}");
    assert!(text.contains("Storage id:        mcap"), "{text}");
    println!("{text}");
}

#[test]
fn writer_refuses_type_conflicts_and_bad_payloads() {
    let tmp = tempfile::tempdir().expect("tmp");
    let w = BagWriter::create(tmp.path().join("b"), BagWriterOptions::default()).expect("create");
    let a = w.add_topic_for::<Gait>("/x", &[]).expect("topic");
    assert_eq!(w.add_topic_for::<Gait>("/x", &[]).expect("same"), a);
    assert!(matches!(
        w.add_topic_for::<Elite>("/x", &[]),
        Err(BagError::TypeConflict { .. })
    ));
    assert!(matches!(
        w.write_cdr(a, &[0, 1], 1, 1),
        Err(BagError::BadPayload { .. })
    ));
    assert!(matches!(
        w.write_cdr(a, &[0, 7, 0, 0, 1], 1, 1),
        Err(BagError::BadPayload { .. })
    ));
    let raw = vsr_msgs::cdr::encode(&common::gait(3, 1)).expect("encode");
    w.write_cdr(a, &raw, 5, 4).expect("raw write");
    w.close().expect("close");
    // a bag directory must be new
    assert!(matches!(
        BagWriter::create(tmp.path().join("b"), BagWriterOptions::default()),
        Err(BagError::AlreadyExists(_))
    ));
    let r = BagReader::open(tmp.path().join("b")).expect("open");
    assert_eq!(
        r.messages().expect("m")[0]
            .decode::<Gait>()
            .expect("decode"),
        common::gait(3, 1)
    );
}

#[test]
fn replay_schedule_follows_recorded_timing() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("bag");
    write_bag(&dir, BagWriterOptions::default());
    let r = BagReader::open(&dir).expect("open");
    let all = r.messages().expect("messages");
    // everything at rate 1: one item per non-event message, at its log-time offset
    let plan: Vec<PlayItem> = schedule(&all, &PlayOptions::default())
        .expect("schedule")
        .iter()
        .collect();
    assert_eq!(plan.len(), 200 * 2 + 10 * 2 + 4 * 2);
    let start = all[0].log_time;
    for item in &plan {
        let PlayItem::Message { at, msg } = item else {
            panic!("unexpected {item:?}")
        };
        assert_eq!(at.as_nanos() as u64, msg.log_time - start);
    }
    // rate 2, two topics, service requests, /clock at 40 Hz
    let opts = PlayOptions {
        rate: 2.0,
        topics: Some(vec![
            "/vsr/robot_state".into(),
            "/vsr/sim_0/evaluate".into(),
            "/vsr/repertoire/get_gait".into(),
        ]),
        clock_hz: Some(40.0),
        service_requests: true,
    };
    let plan: Vec<PlayItem> = schedule(&all, &opts).expect("schedule").iter().collect();
    assert!(
        plan.windows(2).all(|p| p[0].at() <= p[1].at()),
        "sorted by time"
    );
    let robot = plan
        .iter()
        .filter(|i| matches!(i, PlayItem::Message { .. }))
        .count();
    assert_eq!(robot, 200);
    let requests: Vec<(String, u8)> = plan
        .iter()
        .filter_map(|i| match i {
            PlayItem::ServiceRequest { msg, .. } => Some((
                msg.channel.service.clone().unwrap_or_default(),
                msg.service_event_info()?.event_type,
            )),
            _ => None,
        })
        .collect();
    // get_gait was recorded server-side only (REQUEST_RECEIVED x3); evaluate on both sides:
    // only the client's REQUEST_SENT is replayed
    let want = [
        ("/vsr/repertoire/get_gait", 1),
        ("/vsr/repertoire/get_gait", 1),
        ("/vsr/repertoire/get_gait", 1),
        ("/vsr/sim_0/evaluate", 0),
    ];
    assert_eq!(requests, want.map(|(s, k)| (s.to_string(), k)));
    let last = all.last().map_or(0, |m| m.log_time);
    let clocks: Vec<_> = plan
        .iter()
        .filter_map(|i| {
            if let PlayItem::Clock { at, time } = i {
                Some((*at, *time))
            } else {
                None
            }
        })
        .collect();
    // bag span ~1.99 s at rate 2 -> ~1 s of wall time -> 40 ticks at 40 Hz (+ the one at 0)
    assert!(
        (39..=41).contains(&clocks.len()),
        "{} clock ticks",
        clocks.len()
    );
    for (k, (at, time)) in clocks.iter().enumerate() {
        assert_eq!(*at, std::time::Duration::from_nanos(k as u64 * 25_000_000));
        assert_eq!(time.to_nanos() as u64, start + k as u64 * 50_000_000);
        assert!(time.to_nanos() as u64 <= last);
    }
    let bad = PlayOptions {
        rate: 0.0,
        ..PlayOptions::default()
    };
    assert!(matches!(
        schedule(&all, &bad),
        Err(BagError::InvalidOption(_))
    ));
    let bad = PlayOptions {
        clock_hz: Some(f64::NAN),
        ..PlayOptions::default()
    };
    assert!(matches!(
        schedule(&all, &bad),
        Err(BagError::InvalidOption(_))
    ));
    assert!(schedule(&[], &PlayOptions::default())
        .expect("empty")
        .is_empty());
    // a tiny rate with /clock: planned at once, ticks generated lazily (10 ms of bag time would
    // be 4e10 ticks at rate 1e-9 and 40 Hz)
    let t = std::time::Instant::now();
    let tiny = PlayOptions {
        rate: 1e-9,
        clock_hz: Some(40.0),
        ..PlayOptions::default()
    };
    let plan = schedule(&all, &tiny).expect("tiny rate");
    let first: Vec<PlayItem> = plan.iter().take(100).collect();
    assert_eq!(first.len(), 100);
    let ticks = first
        .iter()
        .filter(|i| matches!(i, PlayItem::Clock { .. }))
        .count();
    assert!(ticks >= 90, "{ticks} ticks in the first 100 items");
    assert!(t.elapsed() < std::time::Duration::from_secs(2));
}

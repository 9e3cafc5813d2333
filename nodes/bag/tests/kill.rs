//! Crash safety: a recorder killed with SIGKILL loses at most the last second; `recover`
//! makes the rest readable by us and by rosbags / mcap_ros2.
//!
//! The writer runs in a child process: this test binary re-executed on `kill_and_recover` with
//! `VSR_BAG_KILL_CHILD_DIR` set, which makes that run the writer instead of the test.

mod common;

use common::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use vsr_bag::*;
use vsr_msgs::{GetGait, GetGaitRequest, GetGaitResponse, RobotState};

const CHILD_ENV: &str = "VSR_BAG_KILL_CHILD_DIR";
const STEP_NS: u64 = 5_000_000;

/// The child: writes messages into `dir` until it is killed.
fn kill_writer_child(dir: std::ffi::OsString) {
    let w = BagWriter::create(&dir, BagWriterOptions::default()).expect("create");
    let robot = w
        .add_topic_for::<RobotState>("/vsr/robot_state", &[QosProfile::default()])
        .expect("topic");
    let srv = w
        .add_service::<GetGait>("/vsr/repertoire/get_gait")
        .expect("service");
    let req = GetGaitRequest {
        terrain: "flat".into(),
    };
    let resp = GetGaitResponse {
        ok: true,
        ..Default::default()
    };
    let start = Instant::now();
    // Bounded: the parent kills us after ~2.5 s; never outlive it by more than 30 s.
    for step in 0u64..(30_000_000_000 / STEP_NS) {
        let t = now_ns();
        w.write(robot, &robot_state(step), t, t).expect("write");
        if step % 100 == 0 {
            let call = ServiceCall::<GetGait> {
                client_gid: [3; 16],
                sequence_number: step as i64,
                request: &req,
                response: Some(&resp),
                request_time_ns: t,
                response_time_ns: t,
                side: CallSide::Server,
            };
            w.write_service_call(srv, &call).expect("call");
        }
        if step == 0 {
            println!("child: first message written");
        }
        // pace at ~200 Hz
        let next = start + Duration::from_nanos((step + 1) * STEP_NS);
        if let Some(d) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(d);
        }
    }
}

/// Kills (by its PID) and reaps the child if the test fails before the planned SIGKILL.
struct KillOnDrop(std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

#[test]
fn kill_and_recover() {
    if let Some(dir) = std::env::var_os(CHILD_ENV) {
        return kill_writer_child(dir);
    }
    let py = python(); // fail early if the independent readers are missing
    drop(py);
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("killed_bag");
    let exe = std::env::current_exe().expect("test exe");
    let child = Command::new(exe)
        .args([
            "kill_and_recover",
            "--exact",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, &dir)
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("spawn writer child");
    let mut child = KillOnDrop(child);
    let pid = child.0.id();
    let mcap = dir.join("killed_bag_0.mcap");
    let t0 = Instant::now();
    while !mcap.exists() && t0.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(mcap.exists(), "child did not create {mcap:?}");
    std::thread::sleep(Duration::from_millis(2500));
    let kill_ns = now_ns();
    // SIGKILL the child we started, by its PID.
    let rc = unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
    assert_eq!(rc, 0, "kill({pid}) failed");
    let status = child.0.wait().expect("wait");
    assert!(!status.success(), "child must have died by the signal");

    // Before recovery: a clear error, not a panic.
    match BagReader::open(&dir) {
        Err(BagError::MissingMetadata(_)) => {}
        other => panic!("expected MissingMetadata, got {:?}", other.err()),
    }
    match BagReader::open(&mcap) {
        Err(e @ BagError::Truncated { .. }) => {
            assert!(e.to_string().contains("vsr bag recover"), "{e}")
        }
        other => panic!("expected Truncated, got {:?}", other.err()),
    }

    let report = recover(&dir).expect("recover");
    println!("{report:?}");
    assert!(report.metadata_written);
    let f = &report.files[0];
    assert!(!f.was_complete && f.backup.as_ref().is_some_and(|b| b.exists()));
    assert!(
        f.chunks_kept >= 2,
        "expected several flushed chunks, got {}",
        f.chunks_kept
    );

    let r = BagReader::open(&dir).expect("recovered bag opens");
    let robot = r
        .messages_where(|c| c.topic == "/vsr/robot_state")
        .expect("messages");
    assert!(
        robot.len() > 200,
        "only {} messages survived 2.5 s at 200 Hz",
        robot.len()
    );
    for (i, m) in robot.iter().enumerate() {
        let s: RobotState = m.decode().expect("every surviving message decodes");
        assert_eq!(
            s,
            robot_state(i as u64),
            "messages must be a gap-free prefix"
        );
    }
    let last = robot.last().map(|m| m.log_time).unwrap_or(0);
    let lost_ns = kill_ns.saturating_sub(last);
    println!(
        "kept {} robot states; last one {:.3} s before the kill",
        robot.len(),
        lost_ns as f64 * 1e-9
    );
    assert!(
        lost_ns <= 1_000_000_000,
        "lost {:.3} s (> 1 s) of messages",
        lost_ns as f64 * 1e-9
    );

    // Our info, and the independent readers, agree with what was recovered.
    let i = info(&dir).expect("info");
    assert_eq!(i.message_count, report.messages());
    let events = i
        .count("/vsr/repertoire/get_gait/_service_event")
        .unwrap_or(0);
    assert!(
        events >= 2 && events.is_multiple_of(2),
        "{events} service events"
    );
    let expect = serde_json::json!({
        "counts": {"/vsr/robot_state": robot.len(), "/vsr/repertoire/get_gait/_service_event": events},
        "first": {"/vsr/robot_state": serde_json::to_value(robot_state(0)).expect("json")},
        "version": 9,
    });
    check_with_python(&dir, &expect);

    // Recovering again is a no-op on the (now complete) file.
    let again = recover(&dir).expect("recover twice");
    assert!(again.files[0].was_complete && !again.metadata_written);
}

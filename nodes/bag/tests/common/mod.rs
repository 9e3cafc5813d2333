//! Shared helpers of the vsr-bag integration tests: the venv Python, and realistic messages.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use vsr_msgs::builtin_interfaces::Time;
use vsr_msgs::geometry_msgs::Point;
use vsr_msgs::std_msgs::Header;
use vsr_msgs::{Gait, RobotState, VoxelState};

/// The workspace root.
pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `VSR_PYTHON`, default `<workspace>/.venv/bin/python`; panics (fails the test) with a clear
/// message if it cannot run or lacks rosbags / mcap / mcap_ros2.
pub fn python() -> PathBuf {
    let py = std::env::var_os("VSR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join(".venv/bin/python"));
    let probe = Command::new(&py)
        .args(["-c", "import rosbags, mcap, mcap_ros2, numpy"])
        .output()
        .unwrap_or_else(|e| panic!("cannot run Python {py:?} ({e}); set VSR_PYTHON to a python with rosbags, mcap, mcap-ros2-support"));
    assert!(
        probe.status.success(),
        "{py:?} lacks rosbags/mcap/mcap_ros2 (set VSR_PYTHON): {}",
        String::from_utf8_lossy(&probe.stderr)
    );
    py
}

/// Runs tests/bag/check_bag.py on `bag` with `expect` and asserts it passed.
pub fn check_with_python(bag: &Path, expect: &serde_json::Value) -> String {
    let py = python();
    let exp = bag.with_extension("expect.json");
    std::fs::write(&exp, serde_json::to_vec(expect).expect("json")).expect("write expect");
    let out = Command::new(py)
        .arg(workspace().join("tests/bag/check_bag.py"))
        .arg(bag)
        .arg(&exp)
        .output()
        .expect("run check_bag.py");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    println!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success(),
        "independent readers failed on {bag:?}:\n{stdout}"
    );
    assert!(stdout.contains(" passed, 0 failed"), "{stdout}");
    stdout
}

/// A gait for `n` voxels.
pub fn gait(n: usize, seed: u64) -> Gait {
    let f = |i: usize| ((seed as f64) * 0.37 + i as f64 * 0.61).sin();
    Gait {
        genes: (0..n + 2).map(f).collect(),
        amplitude: 0.3,
        frequency_hz: 2.0,
        phases_rad: (0..n).map(|i| f(i) * std::f64::consts::PI).collect(),
    }
}

/// A realistic robot state: 5 voxels in a row (the paper's biped body is of this size).
pub fn robot_state(step: u64) -> RobotState {
    let t = step as f64 * 0.01;
    let voxels = (0..5)
        .map(|i| {
            let x = i as f64 + t * 0.1;
            let p = |dx: f64, dy: f64| Point {
                x: x + dx,
                y: dy,
                z: 0.0,
            };
            VoxelState {
                grid_x: i,
                grid_y: 0,
                corners: [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)],
                centre: p(0.5, 0.5),
                area_ratio: 1.0 + 0.1 * (t + i as f64).sin(),
                control: (t * 12.0 + i as f64).sin(),
            }
        })
        .collect();
    RobotState {
        header: Header {
            stamp: Time::from_nanos((t * 1e9) as i64),
            frame_id: "vsr_world".into(),
        },
        sim_time: t,
        terrain: "flat".into(),
        gait: gait(5, 7),
        voxels,
        centre: Point {
            x: 2.5 + t * 0.1,
            y: 0.5,
            z: 0.0,
        },
        pitch: 0.01 * t.sin(),
    }
}

//! Writer throughput: RobotState messages (5 voxels, as the sim node publishes them) into a
//! rosbag2 MCAP bag, uncompressed and zstd. Reports messages/s (`writes`) and MB/s
//! (`bytes`, CDR payload incl. the 4-byte header); each iteration creates a bag, writes
//! `N` messages and closes it (summary + metadata.yaml included), and checks none was dropped.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::{Duration, Instant};
use vsr_bag::{BagWriter, BagWriterOptions, Compression, QosProfile};
use vsr_msgs::builtin_interfaces::Time;
use vsr_msgs::geometry_msgs::Point;
use vsr_msgs::std_msgs::Header;
use vsr_msgs::{Gait, RobotState, VoxelState};

const N: u64 = 5_000;

fn robot_state(step: u64) -> RobotState {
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
        gait: Gait {
            genes: (0..7).map(|i| (i as f64 * 0.3).sin()).collect(),
            amplitude: 0.3,
            frequency_hz: 2.0,
            phases_rad: (0..5).map(|i| i as f64 * 0.5).collect(),
        },
        voxels,
        centre: Point {
            x: 2.5 + t * 0.1,
            y: 0.5,
            z: 0.0,
        },
        pitch: 0.01 * t.sin(),
    }
}

fn run(dir: &std::path::Path, compression: Compression, msgs: &[RobotState]) -> Duration {
    let _ = std::fs::remove_dir_all(dir);
    let start = Instant::now();
    let w = BagWriter::create(
        dir,
        BagWriterOptions {
            compression,
            ..Default::default()
        },
    )
    .expect("create");
    let ch = w
        .add_topic_for::<RobotState>("/vsr/robot_state", &[QosProfile::default()])
        .expect("topic");
    for (i, m) in msgs.iter().enumerate() {
        let t = 1_765_000_000_000_000_000 + i as u64 * 10_000_000;
        w.write(ch, m, t, t).expect("write");
    }
    let stats = w.close().expect("close");
    let elapsed = start.elapsed();
    assert_eq!(stats.messages, msgs.len() as u64, "dropped messages");
    elapsed
}

fn bench(c: &mut Criterion) {
    let msgs: Vec<RobotState> = (0..N).map(robot_state).collect();
    let payload: u64 = msgs
        .iter()
        .map(|m| vsr_msgs::cdr::encode(m).map_or(0, |b| b.len() as u64))
        .sum();
    eprintln!("RobotState payload: {} bytes/message", payload / N);
    let tmp = tempfile::tempdir().expect("tmp");
    let mut modes = vec![("none", Compression::None)];
    if cfg!(feature = "zstd") {
        modes.push(("zstd", Compression::Zstd));
    }
    for (unit, throughput) in [
        ("writes", Throughput::Elements(N)),
        ("bytes", Throughput::Bytes(payload)),
    ] {
        let mut g = c.benchmark_group(format!("bag_writer_robot_state_{unit}"));
        g.throughput(throughput);
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(4));
        for (name, comp) in &modes {
            let dir = tmp.path().join(format!("{unit}_{name}"));
            g.bench_with_input(BenchmarkId::from_parameter(name), comp, |b, &comp| {
                b.iter_custom(|iters| (0..iters).map(|_| run(&dir, comp, &msgs)).sum())
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Writes a small demo bag (robot states, a gait, a get_gait call) and prints `vsr bag info`
//! of it: `cargo run -p vsr-bag --example demo_bag -- OUT_DIR [--humble] [--zstd]`.

use vsr_bag::{
    info, BagWriter, BagWriterOptions, CallSide, Compression, MetadataVersion, QosProfile,
    ServiceCall,
};
use vsr_msgs::{Gait, GetGait, GetGaitRequest, GetGaitResponse, RobotState, VoxelState};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.iter().find(|a| !a.starts_with("--")) else {
        return Err("usage: demo_bag OUT_DIR [--humble] [--zstd]".into());
    };
    let mut opts = BagWriterOptions::default();
    if args.iter().any(|a| a == "--humble") {
        opts.metadata_version = MetadataVersion::V8;
    }
    if args.iter().any(|a| a == "--zstd") {
        opts.compression = Compression::Zstd;
    }
    let w = BagWriter::create(out, opts)?;
    let robot = w.add_topic_for::<RobotState>("/vsr/robot_state", &[QosProfile::default()])?;
    let gait = w.add_topic_for::<Gait>("/vsr/gait", &[QosProfile::transient_local(1)])?;
    let srv = w.add_service::<GetGait>("/vsr/repertoire/get_gait")?;
    let t0 = vsr_bag::now_ns();
    let g = Gait {
        genes: vec![0.1, -0.2, 0.3],
        amplitude: 0.3,
        frequency_hz: 2.0,
        phases_rad: vec![0.0; 5],
    };
    w.write(gait, &g, t0, t0)?;
    for i in 0..100u64 {
        let s = RobotState {
            sim_time: i as f64 * 0.01,
            terrain: "flat".into(),
            gait: g.clone(),
            voxels: vec![VoxelState::default(); 5],
            ..Default::default()
        };
        let t = t0 + i * 10_000_000;
        w.write(robot, &s, t, t)?;
    }
    let req = GetGaitRequest {
        terrain: "flat".into(),
    };
    let resp = GetGaitResponse {
        ok: true,
        source: "archive".into(),
        ..Default::default()
    };
    w.write_service_call(
        srv,
        &ServiceCall {
            client_gid: [1; 16],
            sequence_number: 1,
            request: &req,
            response: Some(&resp),
            request_time_ns: t0 + 500_000_000,
            response_time_ns: t0 + 501_000_000,
            side: CallSide::Server,
        },
    )?;
    w.close()?;
    print!("{}", info(out)?);
    Ok(())
}

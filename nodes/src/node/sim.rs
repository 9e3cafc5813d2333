//! The sim node `/vsr/sim_<id>`: batch evaluation on its own service name, and a live robot.
//!
//! * serves `/vsr/sim_<id>/evaluate` (`vsr_msgs/srv/Evaluate`, the batch in parallel) and
//!   `/vsr/sim_<id>/run_gait` (`vsr_msgs/srv/RunGait`: switch the live robot's terrain, gait, rate);
//! * runs the live robot (current gait on current terrain, at `rate` × real time, episodes of
//!   `episode_s` restarted) and publishes `/vsr/robot_state` (`vsr_msgs/RobotState`),
//!   `/vsr/markers` (`visualization_msgs/MarkerArray`) and `/clock` (`rosgraph_msgs/Clock`,
//!   the accumulated simulated time);
//! * switches gait on `/vsr/gait` (`vsr_msgs/Gait`) and terrain on `/vsr/terrain`
//!   (`vsr_msgs/TerrainReport`).
//!
//! Options: `--id ID` (node name `sim_ID`, default `0`). Parameters (`--ros-args -p`):
//! `terrain` (flat), `rate` (1.0; 0 stops the live robot), `publish_hz` (20), `episode_s` (25, also
//! the default for evaluate requests with duration 0), `max_batch` (10000), `genes` (initial gait),
//! `live` (true; false: evaluation only, no live robot and nothing published), `publish_clock`
//! (true; with several sim nodes let only one publish `/clock`), `service_mapping` (empty: from
//! RMW_IMPLEMENTATION).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::Context as _;
use futures::StreamExt;
use ros2_client::{ParameterValue, Publisher};
use sim_core::{GeneMapping, Genome, Shape, Simulation, Terrain};
use vsr_msgs::{
    builtin_interfaces::Time,
    geometry_msgs::{Point, Pose, Quaternion, Vector3},
    std_msgs::{ColorRGBA, Header},
    visualization_msgs::{Marker, MarkerArray},
    EvaluateRequest, EvaluateResponse, Gait, RobotState, RunGaitRequest, RunGaitResponse,
    VoxelState,
};
use vsr_ros::{clock::ClockPublisher, qos, serve, shutdown, NodeSpec, RosNode, Shutdown};

use super::common::{names, take_option, Failure};
use super::engine;

/// The gait the live robot starts with.
pub const DEFAULT_GENES: [f64; 5] = [0.87, 0.77, 0.18, 0.10, 0.41];

/// What the live robot should run (changed by topics and `run_gait`).
#[derive(Clone)]
struct LiveCmd {
    terrain: Terrain,
    genome: Genome,
    rate: f64,
    terrain_gen: u64,
    genome_gen: u64,
}

/// Runs the sim node until SIGINT/SIGTERM (or `VSR_RUN_SECS`). `args` excludes the program name.
pub fn run_sim(args: Vec<String>) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(sim_main(args))
}

fn valid_id(id: &str) -> bool {
    !id.is_empty() && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

async fn sim_main(mut argv: Vec<String>) -> anyhow::Result<()> {
    let id = take_option(&mut argv, "--id").unwrap_or_else(|| "0".into());
    anyhow::ensure!(valid_id(&id), "--id {id:?}: letters, digits and '_' only");
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: format!("sim_{id}"),
        parameters: vec![
            ("terrain".into(), ParameterValue::String("flat".into())),
            ("rate".into(), ParameterValue::Double(1.0)),
            ("publish_hz".into(), ParameterValue::Double(20.0)),
            ("episode_s".into(), ParameterValue::Double(25.0)),
            (
                "max_batch".into(),
                ParameterValue::Integer(engine::MAX_BATCH as i64),
            ),
            (
                "genes".into(),
                ParameterValue::DoubleArray(DEFAULT_GENES.to_vec()),
            ),
            ("live".into(), ParameterValue::Boolean(true)),
            ("publish_clock".into(), ParameterValue::Boolean(true)),
            (
                "service_mapping".into(),
                ParameterValue::String(String::new()),
            ),
        ],
    };
    let (mut rn, rest) = RosNode::start(&spec, &argv)?;
    anyhow::ensure!(rest.is_empty(), "unknown arguments: {rest:?}");
    let episode_s = engine::check_duration(rn.param_f64("episode_s").unwrap_or(25.0))
        .map_err(|e| anyhow::anyhow!("parameter episode_s: {e}"))?;
    let rate = rn.param_f64("rate").unwrap_or(1.0);
    anyhow::ensure!(
        rate.is_finite() && (0.0..=100.0).contains(&rate),
        "parameter rate {rate} not in [0, 100]"
    );
    let hz = rn.param_f64("publish_hz").unwrap_or(20.0);
    anyhow::ensure!(
        hz.is_finite() && hz > 0.0 && hz <= 1000.0,
        "parameter publish_hz {hz} not in (0, 1000]"
    );
    let max_batch =
        usize::try_from(rn.param_i64("max_batch").unwrap_or(10_000).max(1)).unwrap_or(1);
    let terrain = engine::parse_terrain(rn.param_str("terrain").unwrap_or("flat"))
        .map_err(|e| anyhow::anyhow!("parameter {e}"))?;
    let genes = match rn.param("genes") {
        Some(ParameterValue::DoubleArray(g)) => g.clone(),
        _ => DEFAULT_GENES.to_vec(),
    };
    let genome = Genome::new(genes, &Shape::biped()).context("parameter genes")?;
    let live_on = rn.param_bool("live").unwrap_or(true);
    let publish_clock = rn.param_bool("publish_clock").unwrap_or(true);

    let (eval_srv, eval_bad, eval_name) =
        rn.server::<EvaluateRequest, EvaluateResponse>("~/evaluate", "vsr_msgs", "Evaluate")?;
    let (run_srv, run_bad, _) =
        rn.server::<RunGaitRequest, RunGaitResponse>("~/run_gait", "vsr_msgs", "RunGait")?;
    let state_pub = rn.publisher::<RobotState>(
        names::ROBOT_STATE,
        "vsr_msgs",
        "RobotState",
        &qos::ros_default(),
    )?;
    let marker_pub = rn.publisher::<MarkerArray>(
        names::MARKERS,
        "visualization_msgs",
        "MarkerArray",
        &qos::ros_default(),
    )?;
    let clock = if live_on && publish_clock {
        Some(ClockPublisher::new(&mut rn.node)?)
    } else {
        None
    };
    let gait_sub = rn.subscription::<Gait>(names::GAIT, "vsr_msgs", "Gait", &qos::latched())?;
    let terrain_sub = super::common::TerrainReports::subscribe(&mut rn)?;
    let _spin = rn.spawn_spinner()?;
    let logger = Arc::clone(&rn.logger);
    logger.info(format!(
        "sim node up: {eval_name}, live robot {} on {} at rate {rate}, mapping {:?}",
        if live_on { "on" } else { "off" },
        terrain.name(),
        rn.mapping
    ));

    let stop = Shutdown::new();
    let live = Arc::new(Mutex::new(LiveCmd {
        terrain,
        genome,
        rate,
        terrain_gen: 0,
        genome_gen: 0,
    }));

    let lg = Arc::clone(&logger);
    // Batches run one at a time (each already uses every core through rayon); the others wait
    // here instead of piling up blocking threads.
    let eval_slots = Arc::new(tokio::sync::Semaphore::new(1));
    let eval_task = tokio::spawn(serve(
        Arc::new(eval_srv),
        eval_bad,
        Arc::clone(&logger),
        stop.clone(),
        EvaluateResponse::failure,
        move |req: EvaluateRequest| {
            let lg = Arc::clone(&lg);
            let slots = Arc::clone(&eval_slots);
            async move {
                match engine::validate_evaluate(&req, episode_s, max_batch) {
                    Err(m) => {
                        lg.warn(format!("evaluate rejected: {m}"));
                        EvaluateResponse::failure(m)
                    }
                    Ok(job) => {
                        let n = job.genomes.len();
                        let t = job.terrain.name().to_string();
                        let d = job.cfg.duration_s;
                        let t0 = Instant::now();
                        let Ok(_slot) = slots.acquire_owned().await else {
                            return EvaluateResponse::failure("node shutting down".into());
                        };
                        match tokio::task::spawn_blocking(move || engine::run_eval_job(&job)).await
                        {
                            Ok(results) => {
                                lg.debug(format!(
                                    "evaluated {n} gaits on {t} in {:?}",
                                    t0.elapsed()
                                ));
                                EvaluateResponse {
                                    ok: true,
                                    message: format!("{n} gaits evaluated on {t}, {d} s episodes"),
                                    results,
                                }
                            }
                            Err(e) => EvaluateResponse::failure(format!("evaluation failed: {e}")),
                        }
                    }
                }
            }
        },
    ));

    let lv = Arc::clone(&live);
    let lg = Arc::clone(&logger);
    let run_task = tokio::spawn(serve(
        Arc::new(run_srv),
        run_bad,
        Arc::clone(&logger),
        stop.clone(),
        RunGaitResponse::failure,
        move |req: RunGaitRequest| {
            let r = apply_run_gait(&lv, &req);
            if let Err(m) = &r {
                lg.warn(format!("run_gait rejected: {m}"));
            }
            async move {
                match r {
                    Ok(m) => RunGaitResponse {
                        ok: true,
                        message: m,
                    },
                    Err(m) => RunGaitResponse::failure(m),
                }
            }
        },
    ));

    let lv = Arc::clone(&live);
    let lg = Arc::clone(&logger);
    let s2 = stop.clone();
    let gait_task = tokio::spawn(async move {
        let stream = gait_sub.async_stream();
        futures::pin_mut!(stream);
        loop {
            let item = tokio::select! { _ = s2.wait() => break, i = stream.next() => i };
            let Some(item) = item else { break };
            match item {
                Ok((g, _)) => match Genome::new(g.genes.clone(), &Shape::biped()) {
                    Ok(genome) => {
                        if let Ok(mut c) = lv.lock() {
                            c.genome = genome;
                            c.genome_gen += 1;
                        }
                        lg.info(format!("gait switched to {:?}", g.genes));
                    }
                    Err(e) => lg.warn(format!("ignored a gait on {}: {e}", names::GAIT)),
                },
                Err(e) => lg.warn(format!("undecodable message on {}: {e}", names::GAIT)),
            }
        }
    });

    let lv = Arc::clone(&live);
    let lg = Arc::clone(&logger);
    let s3 = stop.clone();
    let terrain_task = tokio::spawn(async move {
        let stream = terrain_sub.stream();
        futures::pin_mut!(stream);
        loop {
            let item = tokio::select! { _ = s3.wait() => break, i = stream.next() => i };
            let Some(item) = item else { break };
            match item {
                Ok(r) => match engine::parse_terrain(&r.terrain) {
                    Ok(t) => {
                        let name = t.name().to_string();
                        if let Ok(mut c) = lv.lock() {
                            if c.terrain.name() != name {
                                c.terrain = t;
                                c.terrain_gen += 1;
                            }
                        }
                        lg.info(format!("live terrain: {name}"));
                    }
                    Err(e) => lg.warn(format!("ignored a terrain report: {e}")),
                },
                Err(e) => lg.warn(format!("undecodable message on {}: {e}", names::TERRAIN)),
            }
        }
    });

    let pubs = LivePubs {
        state: state_pub,
        markers: marker_pub,
        clock,
    };
    let lv = Arc::clone(&live);
    let s4 = stop.clone();
    let lg = Arc::clone(&logger);
    let live_thread = if live_on {
        Some(
            std::thread::Builder::new()
                .name("live-robot".into())
                .spawn(move || live_loop(lv, pubs, hz, episode_s, s4, lg))?,
        )
    } else {
        None
    };

    let reason = shutdown::wait_for_stop(&stop, shutdown::run_limit_from_env()).await;
    logger.info(format!("sim node stopping ({reason:?})"));
    for t in [eval_task, run_task, gait_task, terrain_task] {
        let _ = tokio::time::timeout(Duration::from_secs(5), t).await;
    }
    if let Some(t) = live_thread {
        let _ = t.join();
    }
    Ok(())
}

fn apply_run_gait(live: &Mutex<LiveCmd>, req: &RunGaitRequest) -> Result<String, String> {
    let terrain = if req.terrain.trim().is_empty() {
        None
    } else {
        Some(engine::parse_terrain(&req.terrain)?)
    };
    let genome = if req.gait.genes.is_empty() {
        None
    } else {
        Some(
            Genome::new(req.gait.genes.clone(), &Shape::biped())
                .map_err(|e| format!("gait: {e}"))?,
        )
    };
    if !(req.rate.is_finite() && (0.0..=100.0).contains(&req.rate)) {
        return Err(format!(
            "rate {} is not in [0, 100] (0 keeps the current rate)",
            req.rate
        ));
    }
    let mut c = live
        .lock()
        .map_err(|_| "live robot state poisoned".to_string())?;
    let mut msg = Vec::new();
    if let Some(t) = terrain {
        msg.push(format!("terrain {}", t.name()));
        c.terrain = t;
        c.terrain_gen += 1;
    }
    if let Some(g) = genome {
        msg.push("new gait".to_string());
        c.genome = g;
        c.genome_gen += 1;
    }
    if req.rate > 0.0 {
        c.rate = req.rate;
        msg.push(format!("rate {}", req.rate));
    }
    Ok(if msg.is_empty() {
        "nothing to change".into()
    } else {
        format!("live robot: {}", msg.join(", "))
    })
}

struct LivePubs {
    state: Publisher<RobotState>,
    markers: Publisher<MarkerArray>,
    clock: Option<ClockPublisher>,
}

fn point(p: [f64; 2]) -> Point {
    Point {
        x: p[0],
        y: p[1],
        z: 0.0,
    }
}

fn live_loop(
    live: Arc<Mutex<LiveCmd>>,
    pubs: LivePubs,
    hz: f64,
    episode_s: f64,
    stop: Shutdown,
    logger: Arc<vsr_ros::log::RosLogger>,
) {
    let cfg = engine::eval_config(episode_s);
    let cells: Vec<(i32, i32)> = cfg.shape.cells().to_vec();
    let tick = Duration::from_secs_f64(1.0 / hz);
    let mut cmd = match live.lock() {
        Ok(c) => c.clone(),
        Err(_) => return,
    };
    let mut sim = match Simulation::new(&cmd.genome, &cmd.terrain, &cfg) {
        Ok(s) => s,
        Err(e) => {
            logger.error(format!("live robot cannot start: {e}"));
            return;
        }
    };
    let mut offset = 0.0;
    let mut next = Instant::now();
    while !stop.is_triggered() {
        next += tick;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            next = now;
        }
        let new = match live.lock() {
            Ok(c) => c.clone(),
            Err(_) => break,
        };
        if new.terrain_gen != cmd.terrain_gen {
            offset += sim.time_s();
            match Simulation::new(&new.genome, &new.terrain, &cfg) {
                Ok(s) => sim = s,
                Err(e) => logger.warn(format!("live robot: cannot switch terrain: {e}")),
            }
        } else if new.genome_gen != cmd.genome_gen {
            if let Err(e) = sim.set_genome(&new.genome) {
                logger.warn(format!("live robot: cannot switch gait: {e}"));
            }
        }
        cmd = new;
        if cmd.rate > 0.0 {
            let target = sim.time_s() + tick.as_secs_f64() * cmd.rate;
            let mut n = 0;
            while sim.time_s() < target && n < 100_000 {
                if let Err(e) = sim.step() {
                    logger.warn(format!("live robot blew up ({e}); restarting the episode"));
                    offset += sim.time_s();
                    match Simulation::new(&cmd.genome, &cmd.terrain, &cfg) {
                        Ok(s) => sim = s,
                        Err(_) => return,
                    }
                    break;
                }
                n += 1;
            }
        }
        if sim.time_s() >= episode_s {
            offset += sim.time_s();
            if let Ok(s) = Simulation::new(&cmd.genome, &cmd.terrain, &cfg) {
                sim = s;
            }
        }
        let t_total = offset + sim.time_s();
        if let Some(c) = &pubs.clock {
            c.publish_secs(t_total);
        }
        let stamp = Time::from_nanos((t_total * 1e9) as i64);
        let header = Header {
            stamp,
            frame_id: "world".into(),
        };
        let frame = sim.frame();
        let voxels: Vec<VoxelState> = frame
            .voxels
            .iter()
            .enumerate()
            .map(|(i, v)| VoxelState {
                grid_x: cells.get(i).map_or(0, |c| c.0),
                grid_y: cells.get(i).map_or(0, |c| c.1),
                corners: v.corners.map(point),
                centre: point(v.centre),
                area_ratio: v.area_ratio,
                control: v.control,
            })
            .collect();
        let state = RobotState {
            header: header.clone(),
            sim_time: sim.time_s(),
            terrain: cmd.terrain.name().to_string(),
            gait: engine::gait_msg(&cmd.genome, GeneMapping::default()),
            voxels,
            centre: point(frame.centre),
            pitch: frame.pitch_rad,
        };
        let markers = markers(&header, &frame, &cmd.terrain);
        if let Err(e) = pubs.state.publish(state) {
            tracing::debug!("robot_state publish: {e:?}");
        }
        if let Err(e) = pubs.markers.publish(markers) {
            tracing::debug!("markers publish: {e:?}");
        }
    }
}

fn color(r: f32, g: f32, b: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a: 1.0 }
}

fn base_marker(header: &Header, ns: &str, id: i32, type_: i32) -> Marker {
    Marker {
        header: header.clone(),
        ns: ns.into(),
        id,
        type_,
        action: Marker::ADD,
        pose: Pose {
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
            ..Default::default()
        },
        scale: Vector3 {
            x: 0.01,
            y: 0.01,
            z: 0.01,
        },
        color: color(1.0, 1.0, 1.0),
        ..Default::default()
    }
}

/// RViz markers: voxel outlines coloured by control (blue −1 … red +1), the terrain near the robot,
/// and the robot's centre.
fn markers(header: &Header, frame: &sim_core::TraceFrame, terrain: &Terrain) -> MarkerArray {
    let mut vox = base_marker(header, "voxels", 0, Marker::LINE_LIST);
    for v in &frame.voxels {
        let u = v.control.clamp(-1.0, 1.0) as f32;
        let c = color(0.5 + 0.5 * u, 0.2, 0.5 - 0.5 * u);
        for k in 0..4 {
            vox.points.push(point(v.corners[k]));
            vox.points.push(point(v.corners[(k + 1) % 4]));
            vox.colors.push(c);
            vox.colors.push(c);
        }
    }
    let mut ground = base_marker(header, "terrain", 1, Marker::LINE_STRIP);
    ground.color = color(0.6, 0.6, 0.6);
    let cx = frame.centre[0];
    ground.points = terrain
        .points()
        .iter()
        .filter(|(x, _)| (x - cx).abs() < 3.0)
        .map(|&(x, y)| point([x, y]))
        .collect();
    let mut centre = base_marker(header, "centre", 2, Marker::SPHERE);
    centre.pose.position = point(frame.centre);
    centre.scale = Vector3 {
        x: 0.03,
        y: 0.03,
        z: 0.03,
    };
    centre.color = color(1.0, 0.8, 0.0);
    MarkerArray {
        markers: vec![vox, ground, centre],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn live() -> Mutex<LiveCmd> {
        Mutex::new(LiveCmd {
            terrain: Terrain::parse("flat").expect("flat"),
            genome: Genome::new(DEFAULT_GENES.to_vec(), &Shape::biped()).expect("genome"),
            rate: 1.0,
            terrain_gen: 0,
            genome_gen: 0,
        })
    }

    #[test]
    fn run_gait_validates_everything() {
        let l = live();
        let mut req = RunGaitRequest {
            terrain: "lava".into(),
            gait: Gait::default(),
            rate: 0.0,
        };
        assert!(apply_run_gait(&l, &req).unwrap_err().contains("lava"));
        req.terrain = "spiky".into();
        req.rate = f64::NAN;
        assert!(apply_run_gait(&l, &req).unwrap_err().contains("rate"));
        req.rate = 2.0;
        req.gait.genes = vec![0.5, 0.5, 0.5, 0.5, 1.5];
        assert!(apply_run_gait(&l, &req).unwrap_err().contains("gene 4"));
        req.gait.genes = vec![0.5; 5];
        let m = apply_run_gait(&l, &req).expect("ok");
        assert!(m.contains("spiky"), "{m}");
        let c = l.lock().expect("lock");
        assert_eq!(
            (c.terrain.name(), c.rate, c.terrain_gen, c.genome_gen),
            ("spiky", 2.0, 1, 1)
        );
    }

    #[test]
    fn markers_cover_the_robot() {
        let cfg = engine::eval_config(1.0);
        let t = Terrain::parse("spiky").expect("t");
        let g = Genome::new(DEFAULT_GENES.to_vec(), &cfg.shape).expect("g");
        let sim = Simulation::new(&g, &t, &cfg).expect("sim");
        let f = sim.frame();
        let m = markers(&Header::default(), &f, &t);
        assert_eq!(m.markers.len(), 3);
        assert_eq!(m.markers[0].points.len(), 8 * f.voxels.len());
        assert_eq!(m.markers[0].colors.len(), m.markers[0].points.len());
        assert!(!m.markers[1].points.is_empty());
    }
}

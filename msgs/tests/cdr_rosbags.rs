//! The CDR bytes of every vsr_msgs type (and of the standard types the crate defines) equal
//! those of rosbags' independent serializer built from our .msg/.srv files, and every file
//! parses there (tests/msgs/check_cdr.py). Needs the workspace venv: `VSR_PYTHON`, default
//! `<workspace>/.venv/bin/python`; a missing interpreter or rosbags is a failure, not a skip.

use serde::Serialize;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::Command;
use vsr_msgs::builtin_interfaces::{Duration, Time};
use vsr_msgs::geometry_msgs::{Point, Pose, Quaternion, Vector3};
use vsr_msgs::rosgraph_msgs::Clock;
use vsr_msgs::sensor_msgs::CompressedImage;
use vsr_msgs::service_msgs::ServiceEventInfo;
use vsr_msgs::std_msgs::{ColorRGBA, Header};
use vsr_msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use vsr_msgs::*;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn python() -> PathBuf {
    let py = std::env::var_os("VSR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join(".venv/bin/python"));
    let probe = Command::new(&py)
        .args(["-c", "import rosbags, numpy"])
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run the Python interpreter {py:?} ({e}); set VSR_PYTHON to a python with rosbags")
        });
    assert!(
        probe.status.success(),
        "{py:?} has no rosbags/numpy (set VSR_PYTHON): {}",
        String::from_utf8_lossy(&probe.stderr)
    );
    py
}

fn entry<T: RosInterface + Serialize>(v: &T) -> Value {
    entry_raw(T::TYPE, &T::definition(), v)
}

fn entry_raw<T: Serialize>(ty: &str, definition: &str, v: &T) -> Value {
    let bytes = cdr::encode(v).expect("encode");
    assert_eq!(&bytes[..4], &[0, 1, 0, 0], "encapsulation header");
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    json!({"type": ty, "value": serde_json::to_value(v).expect("json"), "cdr": hex, "definition": definition})
}

fn pt(x: f64, y: f64) -> Point {
    Point { x, y, z: -0.25 }
}

fn gait() -> Gait {
    Gait {
        genes: vec![0.5, -0.75, 0.125, 1.0, -1.0],
        amplitude: 0.35,
        frequency_hz: 2.5,
        phases_rad: vec![0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI],
    }
}

fn header() -> Header {
    Header {
        stamp: Time {
            sec: 1_700_000_123,
            nanosec: 456_789,
        },
        frame_id: "vsr_world".into(),
    }
}

fn elite() -> Elite {
    Elite {
        gait: gait(),
        fitness: 3.75,
        squish: 0.2,
        wobble: 0.6,
        cell: 37,
        evaluation: 12_345_678_901,
    }
}

fn summary() -> ArchiveSummary {
    ArchiveSummary {
        id: "flat-map-elites-42".into(),
        terrain: "flat".into(),
        algorithm: "map-elites".into(),
        seed: 42,
        shape: vec![10, 10],
        bounds_low: vec![0.0, 0.0],
        bounds_high: vec![1.0, 0.5],
        elites: 57,
        coverage: 0.57,
        qd_score: 123.5,
        best_fitness: 4.25,
        evaluations: 10_000,
        created: Time {
            sec: 1_765_000_000,
            nanosec: 999_999_999,
        },
    }
}

fn voxel(i: i32) -> VoxelState {
    let x = f64::from(i);
    VoxelState {
        grid_x: i,
        grid_y: -i,
        corners: [pt(x, 0.0), pt(x + 1.0, 0.0), pt(x + 1.0, 1.0), pt(x, 1.0)],
        centre: pt(x + 0.5, 0.5),
        area_ratio: 0.93,
        control: -0.4,
    }
}

fn marker() -> Marker {
    Marker {
        header: header(),
        ns: "voxels".into(),
        id: 3,
        type_: Marker::LINE_STRIP,
        action: Marker::ADD,
        pose: Pose {
            position: pt(1.0, 2.0),
            orientation: Quaternion::from_yaw(0.3),
        },
        scale: Vector3 {
            x: 0.01,
            y: 1.0,
            z: 1.0,
        },
        color: ColorRGBA {
            r: 0.1,
            g: 0.5,
            b: 1.0,
            a: 0.75,
        },
        lifetime: Duration {
            sec: 1,
            nanosec: 500_000_000,
        },
        frame_locked: true,
        points: vec![pt(0.0, 0.0), pt(1.0, 0.5)],
        colors: vec![ColorRGBA {
            r: 1.0,
            g: 0.0,
            b: 0.0,
            a: 1.0,
        }],
        texture_resource: "embedded://t".into(),
        texture: CompressedImage {
            header: header(),
            format: "png".into(),
            data: vec![137, 80, 78],
        },
        uv_coordinates: vec![UVCoordinate { u: 0.25, v: 0.75 }],
        text: "vsr ü".into(),
        mesh_resource: String::new(),
        mesh_file: MeshFile {
            filename: "m.stl".into(),
            data: vec![1, 2, 3, 4, 5],
        },
        mesh_use_embedded_materials: false,
    }
}

fn info(event_type: u8) -> ServiceEventInfo {
    ServiceEventInfo {
        event_type,
        stamp: Time {
            sec: 12,
            nanosec: 34,
        },
        client_gid: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16],
        sequence_number: 7,
    }
}

fn event<S: RosService>(req: Option<S::Request>, resp: Option<S::Response>) -> Value {
    let kind = if req.is_some() {
        ServiceEventInfo::REQUEST_RECEIVED
    } else {
        ServiceEventInfo::RESPONSE_SENT
    };
    let ev: ServiceEvent<S::Request, S::Response> = ServiceEvent {
        info: info(kind),
        request: req.into_iter().collect(),
        response: resp.into_iter().collect(),
    };
    entry_raw(&S::event_type(), &S::event_definition(), &ev)
}

fn samples() -> Vec<Value> {
    let robot = RobotState {
        header: header(),
        sim_time: 12.5,
        terrain: "spiky".into(),
        gait: gait(),
        voxels: (0..3).map(voxel).collect(),
        centre: pt(1.5, 0.5),
        pitch: -0.05,
    };
    let progress = OptimisationProgress {
        job_id: "job-1".into(),
        algorithm: "cma-es".into(),
        terrain: "hilly".into(),
        evaluations: 512,
        budget: 1000,
        best_fitness: 2.5,
        qd_score: 0.0,
        coverage: 0.0,
        done: false,
        message: "running".into(),
    };
    let evaluation = Evaluation {
        ok: false,
        message: "gene 2 is NaN".into(),
        fitness: -1.0,
        delta_x: 0.5,
        squish: 0.1,
        wobble: 0.2,
        steps: 3000,
    };
    let eval_req = EvaluateRequest {
        terrain: "steppy".into(),
        duration: 30.0,
        gaits: vec![gait(), Gait::default()],
    };
    let eval_resp = EvaluateResponse {
        ok: true,
        message: String::new(),
        results: vec![evaluation.clone(), Evaluation::default()],
    };
    let opt_req = OptimiseRequest {
        algorithm: "map-elites".into(),
        terrain: "flat".into(),
        budget: 5000,
        batch_size: 64,
        seed: u64::MAX - 1,
        wait: true,
    };
    let opt_resp = OptimiseResponse {
        ok: true,
        message: "done".into(),
        job_id: "job-2".into(),
        summary: summary(),
    };
    let gg_req = GetGaitRequest {
        terrain: "spiky".into(),
    };
    let gg_resp = GetGaitResponse {
        ok: true,
        message: String::new(),
        elite: elite(),
        source: "transfer".into(),
        archive_id: "flat-map-elites-42".into(),
    };
    let la_resp = ListArchivesResponse {
        ok: true,
        message: "2 archives".into(),
        archives: vec![summary(), ArchiveSummary::default()],
    };
    let ga_req = GetArchiveRequest {
        id: "flat-map-elites-42".into(),
    };
    let ga_resp = GetArchiveResponse {
        ok: true,
        message: String::new(),
        summary: summary(),
        elites: vec![elite(), elite()],
    };
    let rg_req = RunGaitRequest {
        terrain: "ice".into(),
        gait: gait(),
        rate: 1.0,
    };
    let rg_resp = RunGaitResponse {
        ok: false,
        message: "unknown terrain \"ice\"".into(),
    };
    let sa_req = StoreArchiveRequest {
        id: "flat-map-elites-42".into(),
        terrain: "flat".into(),
        algorithm: "map-elites".into(),
        seed: 42,
        evaluations: 2000,
        episode_s: 25.0,
        archive_json: "{\"format_version\":1}".into(),
    };
    let sa_resp = StoreArchiveResponse {
        ok: true,
        message: "stored".into(),
        summary: summary(),
    };

    vec![
        entry(&gait()),
        entry(&elite()),
        entry(&evaluation),
        entry(&summary()),
        entry(&voxel(2)),
        entry(&robot),
        entry(&progress),
        entry(&TerrainReport {
            header: header(),
            terrain: "hilly".into(),
        }),
        entry(&eval_req),
        entry(&eval_resp),
        entry(&opt_req),
        entry(&opt_resp),
        entry(&gg_req),
        entry(&gg_resp),
        entry(&ListArchivesRequest::default()),
        entry(&la_resp),
        entry(&ga_req),
        entry(&ga_resp),
        entry(&rg_req),
        entry(&rg_resp),
        // standard types
        entry(&Time {
            sec: -5,
            nanosec: 7,
        }),
        entry(&Duration { sec: 3, nanosec: 1 }),
        entry(&header()),
        entry(&ColorRGBA {
            r: 0.5,
            g: 0.25,
            b: 0.125,
            a: 1.0,
        }),
        entry(&pt(1.0, -2.0)),
        entry(&Vector3 {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        }),
        entry(&Quaternion::from_yaw(1.0)),
        entry(&Pose::default()),
        entry(&CompressedImage {
            header: header(),
            format: "jpeg".into(),
            data: vec![255, 216, 255],
        }),
        entry(&UVCoordinate { u: 0.5, v: 0.125 }),
        entry(&MeshFile {
            filename: "a.dae".into(),
            data: vec![9; 7],
        }),
        entry(&marker()),
        entry(&MarkerArray {
            markers: vec![marker(), Marker::default()],
        }),
        entry(&Clock {
            clock: Time {
                sec: 100,
                nanosec: 5,
            },
        }),
        entry(&info(ServiceEventInfo::RESPONSE_RECEIVED)),
        // service events (full _Event definitions, ROS-NOTES §3)
        event::<Evaluate>(
            Some(EvaluateRequest {
                terrain: "flat".into(),
                duration: 1.0,
                gaits: vec![gait()],
            }),
            None,
        ),
        event::<Optimise>(None, Some(opt_resp.clone())),
        event::<GetGait>(Some(gg_req.clone()), None),
        event::<GetGait>(None, Some(gg_resp.clone())),
        event::<ListArchives>(Some(ListArchivesRequest::default()), None),
        event::<GetArchive>(None, Some(ga_resp.clone())),
        event::<RunGait>(Some(rg_req.clone()), None),
        entry(&sa_req),
        entry(&sa_resp),
        event::<StoreArchive>(Some(sa_req.clone()), Some(sa_resp.clone())),
    ]
}

fn run_check(store: &str) {
    let py = python();
    let samples = samples();
    let file =
        std::env::temp_dir().join(format!("vsr-msgs-cdr-{}-{store}.json", std::process::id()));
    std::fs::write(&file, serde_json::to_vec(&samples).expect("json")).expect("write samples");
    let out = Command::new(&py)
        .arg(workspace().join("tests/msgs/check_cdr.py"))
        .args(["--store", store, "--msgs"])
        .arg(workspace().join("msgs"))
        .arg(&file)
        .output()
        .expect("run check_cdr.py");
    let _ = std::fs::remove_file(&file);
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success(),
        "check_cdr.py --store {store} failed:\n{stdout}"
    );
    let expected = format!("{} types byte-identical, 0 failures", count_types(&samples));
    assert!(
        stdout.contains(&expected),
        "expected '{expected}' in the output"
    );
}

fn count_types(samples: &[Value]) -> usize {
    let mut t: Vec<&str> = samples.iter().filter_map(|s| s["type"].as_str()).collect();
    t.sort_unstable();
    t.dedup();
    t.len()
}

#[test]
fn cdr_matches_rosbags_jazzy() {
    run_check("ros2_jazzy");
}

/// Humble's layouts of the standard types are the same (Marker included); service_msgs does
/// not exist there and is registered from our definitions.
#[test]
fn cdr_matches_rosbags_humble() {
    run_check("ros2_humble");
}

#[test]
fn every_vsr_type_is_sampled() {
    let samples = samples();
    let sampled: Vec<&str> = samples.iter().filter_map(|s| s["type"].as_str()).collect();
    for t in vsr_msgs::all_types() {
        assert!(sampled.contains(&t.as_str()), "no CDR sample for {t}");
    }
}

#[test]
fn cdr_roundtrips_in_rust() {
    let m = marker();
    let bytes = cdr::encode(&m).expect("encode");
    let back: Marker = cdr::decode(&bytes).expect("decode");
    assert_eq!(back, m);
    assert!(matches!(
        cdr::decode::<Marker>(&bytes[..2]),
        Err(cdr::CdrError::TooShort(2))
    ));
    assert!(cdr::decode::<Marker>(&bytes[..bytes.len() / 2]).is_err());
    assert!(matches!(
        cdr::decode::<Gait>(&[0, 9, 0, 0]),
        Err(cdr::CdrError::Representation(0, 9))
    ));
}

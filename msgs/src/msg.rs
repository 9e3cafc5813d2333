//! The `vsr_msgs/msg/*` messages (see `msg/*.msg` for units and conventions).

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::Point;
use crate::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `vsr_msgs/msg/Gait`: a genome and the controller parameters decoded from it.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Gait {
    /// The optimiser's genome.
    pub genes: Vec<f64>,
    /// Actuation amplitude (relative area change, 0..1).
    pub amplitude: f64,
    /// Actuation frequency, Hz.
    pub frequency_hz: f64,
    /// Per-voxel phase offsets, radians, in grid order.
    pub phases_rad: Vec<f64>,
}
crate::ros_interface!(Gait, "vsr_msgs/msg/Gait");

/// `vsr_msgs/msg/Elite`: one archive elite.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Elite {
    /// The gait.
    pub gait: Gait,
    /// Fitness on the training terrain (delta x, metres).
    pub fitness: f64,
    /// Behaviour descriptor: mean area compression (0..1).
    pub squish: f64,
    /// Behaviour descriptor: mean pitch oscillation (0..1).
    pub wobble: f64,
    /// Row-major archive cell index.
    pub cell: u32,
    /// Evaluation number that produced it (1-based, 0 = unknown).
    pub evaluation: u64,
}
crate::ros_interface!(Elite, "vsr_msgs/msg/Elite");

/// `vsr_msgs/msg/Evaluation`: the outcome of one gait on one terrain.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Evaluation {
    /// false if the gait could not be evaluated.
    pub ok: bool,
    /// Why not, or empty.
    pub message: String,
    /// Fitness (delta x, metres).
    pub fitness: f64,
    /// Displacement along +x, metres.
    pub delta_x: f64,
    /// Mean area compression (0..1).
    pub squish: f64,
    /// Mean pitch oscillation (0..1).
    pub wobble: f64,
    /// Simulation steps run.
    pub steps: u32,
}
crate::ros_interface!(Evaluation, "vsr_msgs/msg/Evaluation");

/// `vsr_msgs/msg/ArchiveSummary`: a stored archive without its elites.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ArchiveSummary {
    /// Store-wide archive id.
    pub id: String,
    /// Training terrain.
    pub terrain: String,
    /// "map-elites", "cma-es" or "cma-me".
    pub algorithm: String,
    /// Run seed.
    pub seed: u64,
    /// Grid shape (cells per behaviour dimension); empty for CMA-ES.
    pub shape: Vec<u32>,
    /// Behaviour-space lower bounds.
    pub bounds_low: Vec<f64>,
    /// Behaviour-space upper bounds.
    pub bounds_high: Vec<f64>,
    /// Filled cells.
    pub elites: u32,
    /// Filled fraction (0..1).
    pub coverage: f64,
    /// QD score, metres.
    pub qd_score: f64,
    /// Best fitness, metres.
    pub best_fitness: f64,
    /// Evaluations spent.
    pub evaluations: u64,
    /// Creation time (wall clock).
    pub created: Time,
}
crate::ros_interface!(ArchiveSummary, "vsr_msgs/msg/ArchiveSummary");

/// `vsr_msgs/msg/VoxelState`: one voxel of the live robot.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct VoxelState {
    /// Grid column.
    pub grid_x: i32,
    /// Grid row.
    pub grid_y: i32,
    /// Corners, metres, counter-clockwise from bottom-left.
    pub corners: [Point; 4],
    /// Centre, metres.
    pub centre: Point,
    /// Area / rest area.
    pub area_ratio: f64,
    /// Control signal (-1..1).
    pub control: f64,
}
crate::ros_interface!(VoxelState, "vsr_msgs/msg/VoxelState");

/// `vsr_msgs/msg/RobotState`: the live robot, every control step on `/vsr/robot_state`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// Stamp = sim time, frame = world frame.
    pub header: Header,
    /// Simulated seconds since the run started.
    pub sim_time: f64,
    /// Current terrain.
    pub terrain: String,
    /// Current gait.
    pub gait: Gait,
    /// Every voxel in grid order.
    pub voxels: Vec<VoxelState>,
    /// Centre of mass, metres.
    pub centre: Point,
    /// Body pitch, radians.
    pub pitch: f64,
}
crate::ros_interface!(RobotState, "vsr_msgs/msg/RobotState");

/// `vsr_msgs/msg/OptimisationProgress`: an optimisation job's progress.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct OptimisationProgress {
    /// Job id.
    pub job_id: String,
    /// Algorithm.
    pub algorithm: String,
    /// Terrain.
    pub terrain: String,
    /// Evaluations done.
    pub evaluations: u64,
    /// Evaluation budget.
    pub budget: u64,
    /// Best fitness so far, metres.
    pub best_fitness: f64,
    /// QD score so far.
    pub qd_score: f64,
    /// Coverage so far (0..1).
    pub coverage: f64,
    /// Last message of the job.
    pub done: bool,
    /// Status or error.
    pub message: String,
}
crate::ros_interface!(OptimisationProgress, "vsr_msgs/msg/OptimisationProgress");

/// `vsr_msgs/msg/TerrainReport`: the terrain a robot reports it is on (`/vsr/terrain`).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct TerrainReport {
    /// Stamp = detection time.
    pub header: Header,
    /// Terrain name or spec.
    pub terrain: String,
}
crate::ros_interface!(TerrainReport, "vsr_msgs/msg/TerrainReport");

//! The `vsr_msgs/msg/*` messages (see `msg/*.msg` for units and conventions).

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::Point;
use crate::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `vsr_msgs/msg/Gait`: a genome and the controller parameters decoded from it (the Rieffel
/// lab's mapping); every voxel of column c follows `u = clip(A·sin(−2πft + φ_c), −1, 1)`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Gait {
    /// The genome, 2 + one gene per column (5 for the biped), each in [0, 1].
    pub genes: Vec<f64>,
    /// Amplitude A = 10·`genes[0]` (0..10; u is clipped, so A > 1 saturates the wave).
    pub amplitude: f64,
    /// Frequency f = 4·`genes[1]` Hz (0..4), the same for every voxel.
    pub frequency_hz: f64,
    /// Phase of each column, 2π·`genes[2 + c]` rad, one per column ordered by x (3 for the biped).
    pub phases_rad: Vec<f64>,
}
crate::ros_interface!(Gait, "vsr_msgs/msg/Gait");

/// `vsr_msgs/msg/Elite`: one archive elite (MAP-Elites, CMA-ME, or CMA-ES's 10×10 archive).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Elite {
    /// The gait.
    pub gait: Gait,
    /// Speed |ΔX|/T in m/s on the training terrain (on the requested one after a transfer).
    pub fitness: f64,
    /// Squish: variance over every step of the bottom-left to top-right corner distance, m².
    pub squish: f64,
    /// Wobble: variance over every step of the unwrapped body pitch, rad².
    pub wobble: f64,
    /// Row-major archive cell index (squish row, wobble column).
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
    /// Speed |ΔX|/T, m/s (the paper's fitness).
    pub fitness: f64,
    /// Signed displacement of the robot's centre along +x, metres.
    pub delta_x: f64,
    /// Squish: variance over every step of the bottom-left to top-right corner distance, m².
    pub squish: f64,
    /// Wobble: variance over every step of the unwrapped body pitch, rad².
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
    /// Grid shape (cells per behaviour dimension: squish, wobble); `[10, 10]` for every
    /// algorithm (CMA-ES keeps an archive too).
    pub shape: Vec<u32>,
    /// Behaviour-space lower bounds (squish m², wobble rad²).
    pub bounds_low: Vec<f64>,
    /// Behaviour-space upper bounds (squish m², wobble rad²).
    pub bounds_high: Vec<f64>,
    /// Filled cells.
    pub elites: u32,
    /// Filled fraction (0..1).
    pub coverage: f64,
    /// QD score: the sum of the elites' fitness (offset 0), m/s.
    pub qd_score: f64,
    /// Best fitness, m/s (0 without elites).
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
    /// Corners, metres, clockwise from top-left (top-left, top-right, bottom-right, bottom-left).
    pub corners: [Point; 4],
    /// Centre (mean of the four corner squares' centres), metres.
    pub centre: Point,
    /// Area / nominal voxel area (side²); about 0.997 at rest.
    pub area_ratio: f64,
    /// Control signal of the voxel's column (-1..1).
    pub control: f64,
}
crate::ros_interface!(VoxelState, "vsr_msgs/msg/VoxelState");

/// `vsr_msgs/msg/RobotState`: the live robot, on `/vsr/robot_state` at the sim node's
/// `publish_hz` (default 20 Hz, wall clock).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// Stamp = simulated time accumulated over every episode (as `/clock`), frame = "world".
    pub header: Header,
    /// Simulated seconds since the current episode started (restarted every `episode_s` and on a
    /// terrain change).
    pub sim_time: f64,
    /// Current terrain.
    pub terrain: String,
    /// Current gait.
    pub gait: Gait,
    /// Every voxel in grid order.
    pub voxels: Vec<VoxelState>,
    /// Centre (mean of the voxel centres), metres.
    pub centre: Point,
    /// Body pitch (top-left to top-right outer corner, unwrapped, counter-clockwise), radians.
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
    /// Best fitness so far, m/s.
    pub best_fitness: f64,
    /// QD score of the job's 10×10 archive so far (every algorithm keeps one), m/s.
    pub qd_score: f64,
    /// Coverage of the job's archive so far (0..1).
    pub coverage: f64,
    /// The job's last message: sent after its archive was stored, or when it failed.
    pub done: bool,
    /// Empty after a batch, "storing" while the archive is handed over; last message
    /// "done: …" or "failed: …".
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

//! The `vsr_msgs/srv/*` services: a `…Request`/`…Response` pair and a [`crate::RosService`]
//! marker type each (see `srv/*.srv`). Every response starts with `bool ok, string message`.

use crate::msg::{ArchiveSummary, Elite, Evaluation, Gait};
use serde::{Deserialize, Serialize};

/// Request of `vsr_msgs/srv/Evaluate`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct EvaluateRequest {
    /// Terrain name or spec.
    pub terrain: String,
    /// Simulated seconds per evaluation (0 = the node's default).
    pub duration: f64,
    /// Gaits to evaluate (only `genes` is read).
    pub gaits: Vec<Gait>,
}
/// Response of `vsr_msgs/srv/Evaluate`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct EvaluateResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// One result per gait, in order.
    pub results: Vec<Evaluation>,
}
crate::ros_service!(
    /// `vsr_msgs/srv/Evaluate`: evaluate a batch of gaits on a terrain.
    Evaluate, EvaluateRequest, EvaluateResponse, "vsr_msgs/srv/Evaluate"
);

/// Request of `vsr_msgs/srv/Optimise`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct OptimiseRequest {
    /// "map-elites", "cma-es" or "cma-me".
    pub algorithm: String,
    /// Terrain.
    pub terrain: String,
    /// Evaluations.
    pub budget: u32,
    /// Gaits per batch (0 = default).
    pub batch_size: u32,
    /// Seed.
    pub seed: u64,
    /// Answer when done and stored (true) or when queued (false; follow the job on
    /// `/vsr/optimisation_progress`).
    pub wait: bool,
}
/// Response of `vsr_msgs/srv/Optimise`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct OptimiseResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// The job's id.
    pub job_id: String,
    /// The archive's summary (when `wait` and done).
    pub summary: ArchiveSummary,
}
crate::ros_service!(
    /// `vsr_msgs/srv/Optimise`: run (queue) an optimisation.
    Optimise, OptimiseRequest, OptimiseResponse, "vsr_msgs/srv/Optimise"
);

/// Request of `vsr_msgs/srv/GetGait`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct GetGaitRequest {
    /// Terrain.
    pub terrain: String,
}
/// Response of `vsr_msgs/srv/GetGait`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct GetGaitResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// The chosen elite.
    pub elite: Elite,
    /// "archive", "transfer" or "transfer-cached" (empty on failure).
    pub source: String,
    /// Archive the elite comes from.
    pub archive_id: String,
}
crate::ros_service!(
    /// `vsr_msgs/srv/GetGait`: the best gait for a terrain.
    GetGait, GetGaitRequest, GetGaitResponse, "vsr_msgs/srv/GetGait"
);

/// Request of `vsr_msgs/srv/ListArchives` (empty). rosidl gives an empty structure the
/// placeholder field `uint8 structure_needs_at_least_one_member`, which is on the wire.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ListArchivesRequest {
    /// rosidl's placeholder for empty structures (always 0).
    pub structure_needs_at_least_one_member: u8,
}
/// Response of `vsr_msgs/srv/ListArchives`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ListArchivesResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// Every stored archive.
    pub archives: Vec<ArchiveSummary>,
}
crate::ros_service!(
    /// `vsr_msgs/srv/ListArchives`: every stored archive.
    ListArchives, ListArchivesRequest, ListArchivesResponse, "vsr_msgs/srv/ListArchives"
);

/// Request of `vsr_msgs/srv/GetArchive`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct GetArchiveRequest {
    /// Archive id.
    pub id: String,
}
/// Response of `vsr_msgs/srv/GetArchive`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct GetArchiveResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// The archive's summary.
    pub summary: ArchiveSummary,
    /// All its elites.
    pub elites: Vec<Elite>,
}
crate::ros_service!(
    /// `vsr_msgs/srv/GetArchive`: one archive with its elites.
    GetArchive, GetArchiveRequest, GetArchiveResponse, "vsr_msgs/srv/GetArchive"
);

/// Request of `vsr_msgs/srv/RunGait`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct RunGaitRequest {
    /// Terrain (empty = keep).
    pub terrain: String,
    /// Gait to run.
    pub gait: Gait,
    /// Real-time factor (0 = keep).
    pub rate: f64,
}
/// Response of `vsr_msgs/srv/RunGait`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct RunGaitResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
}
crate::ros_service!(
    /// `vsr_msgs/srv/RunGait`: run a gait live on a sim node.
    RunGait, RunGaitRequest, RunGaitResponse, "vsr_msgs/srv/RunGait"
);

/// Request of `vsr_msgs/srv/StoreArchive`: a finished archive (optimiser → repertoire).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StoreArchiveRequest {
    /// Archive id (file-name safe).
    pub id: String,
    /// Canonical training terrain name.
    pub terrain: String,
    /// Algorithm (`map-elites`, `cma-es`, `cma-me`).
    pub algorithm: String,
    /// Seed of the run.
    pub seed: u64,
    /// Evaluations spent.
    pub evaluations: u64,
    /// Episode length, s.
    pub episode_s: f64,
    /// The archive as `optim::GridArchive` JSON.
    pub archive_json: String,
}
/// Response of `vsr_msgs/srv/StoreArchive`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StoreArchiveResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// Summary of the stored archive.
    pub summary: ArchiveSummary,
}
crate::ros_service!(
    /// `vsr_msgs/srv/StoreArchive`: the optimiser hands a finished archive to the repertoire.
    StoreArchive, StoreArchiveRequest, StoreArchiveResponse, "vsr_msgs/srv/StoreArchive"
);

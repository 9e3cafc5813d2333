"""vsr_msgs (and the std types it uses) as Cyclone IDL structs, field for field with msgs/msg/*.msg
and msgs/srv/*.srv, with the rmw type names. Service halves carry the Cyclone request header
(`client_guid`, `seq`) first, as rmw_cyclonedds puts it on the wire."""

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t

from rospeer import Header, Point, Time


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0
    w: t.float64 = 1.0


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0


@dataclass
class ColorRGBA(IdlStruct, typename="std_msgs::msg::dds_::ColorRGBA_"):
    r: t.float32 = 0.0
    g: t.float32 = 0.0
    b: t.float32 = 0.0
    a: t.float32 = 0.0


@dataclass
class DurationMsg(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: t.int32 = 0
    nanosec: t.uint32 = 0


@dataclass
class CompressedImage(IdlStruct, typename="sensor_msgs::msg::dds_::CompressedImage_"):
    header: Header = field(default_factory=Header)
    format: str = ""
    data: t.sequence[t.uint8] = field(default_factory=list)


@dataclass
class UVCoordinate(IdlStruct, typename="visualization_msgs::msg::dds_::UVCoordinate_"):
    u: t.float32 = 0.0
    v: t.float32 = 0.0


@dataclass
class MeshFile(IdlStruct, typename="visualization_msgs::msg::dds_::MeshFile_"):
    filename: str = ""
    data: t.sequence[t.uint8] = field(default_factory=list)


@dataclass
class Marker(IdlStruct, typename="visualization_msgs::msg::dds_::Marker_"):
    header: Header = field(default_factory=Header)
    ns: str = ""
    id: t.int32 = 0
    type: t.int32 = 0
    action: t.int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: DurationMsg = field(default_factory=DurationMsg)
    frame_locked: bool = False
    points: t.sequence[Point] = field(default_factory=list)
    colors: t.sequence[ColorRGBA] = field(default_factory=list)
    texture_resource: str = ""
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: t.sequence[UVCoordinate] = field(default_factory=list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


@dataclass
class MarkerArray(IdlStruct, typename="visualization_msgs::msg::dds_::MarkerArray_"):
    markers: t.sequence[Marker] = field(default_factory=list)


@dataclass
class Gait(IdlStruct, typename="vsr_msgs::msg::dds_::Gait_"):
    genes: t.sequence[t.float64] = field(default_factory=list)
    amplitude: t.float64 = 0.0
    frequency_hz: t.float64 = 0.0
    phases_rad: t.sequence[t.float64] = field(default_factory=list)


@dataclass
class Elite(IdlStruct, typename="vsr_msgs::msg::dds_::Elite_"):
    gait: Gait = field(default_factory=Gait)
    fitness: t.float64 = 0.0
    squish: t.float64 = 0.0
    wobble: t.float64 = 0.0
    cell: t.uint32 = 0
    evaluation: t.uint64 = 0


@dataclass
class Evaluation(IdlStruct, typename="vsr_msgs::msg::dds_::Evaluation_"):
    ok: bool = False
    message: str = ""
    fitness: t.float64 = 0.0
    delta_x: t.float64 = 0.0
    squish: t.float64 = 0.0
    wobble: t.float64 = 0.0
    steps: t.uint32 = 0


@dataclass
class ArchiveSummary(IdlStruct, typename="vsr_msgs::msg::dds_::ArchiveSummary_"):
    id: str = ""
    terrain: str = ""
    algorithm: str = ""
    seed: t.uint64 = 0
    shape: t.sequence[t.uint32] = field(default_factory=list)
    bounds_low: t.sequence[t.float64] = field(default_factory=list)
    bounds_high: t.sequence[t.float64] = field(default_factory=list)
    elites: t.uint32 = 0
    coverage: t.float64 = 0.0
    qd_score: t.float64 = 0.0
    best_fitness: t.float64 = 0.0
    evaluations: t.uint64 = 0
    created: Time = field(default_factory=Time)


@dataclass
class VoxelState(IdlStruct, typename="vsr_msgs::msg::dds_::VoxelState_"):
    grid_x: t.int32 = 0
    grid_y: t.int32 = 0
    corners: t.array[Point, 4] = field(default_factory=lambda: [Point() for _ in range(4)])
    centre: Point = field(default_factory=Point)
    area_ratio: t.float64 = 0.0
    control: t.float64 = 0.0


@dataclass
class RobotState(IdlStruct, typename="vsr_msgs::msg::dds_::RobotState_"):
    header: Header = field(default_factory=Header)
    sim_time: t.float64 = 0.0
    terrain: str = ""
    gait: Gait = field(default_factory=Gait)
    voxels: t.sequence[VoxelState] = field(default_factory=list)
    centre: Point = field(default_factory=Point)
    pitch: t.float64 = 0.0


@dataclass
class OptimisationProgress(IdlStruct, typename="vsr_msgs::msg::dds_::OptimisationProgress_"):
    job_id: str = ""
    algorithm: str = ""
    terrain: str = ""
    evaluations: t.uint64 = 0
    budget: t.uint64 = 0
    best_fitness: t.float64 = 0.0
    qd_score: t.float64 = 0.0
    coverage: t.float64 = 0.0
    done: bool = False
    message: str = ""


@dataclass
class TerrainReport(IdlStruct, typename="vsr_msgs::msg::dds_::TerrainReport_"):
    header: Header = field(default_factory=Header)
    terrain: str = ""


# ---- services (Cyclone mapping: header first) -------------------------------------------------

@dataclass
class EvaluateReq(IdlStruct, typename="vsr_msgs::srv::dds_::Evaluate_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    terrain: str = ""
    duration: t.float64 = 0.0
    gaits: t.sequence[Gait] = field(default_factory=list)


@dataclass
class EvaluateRep(IdlStruct, typename="vsr_msgs::srv::dds_::Evaluate_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""
    results: t.sequence[Evaluation] = field(default_factory=list)


@dataclass
class OptimiseReq(IdlStruct, typename="vsr_msgs::srv::dds_::Optimise_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    algorithm: str = ""
    terrain: str = ""
    budget: t.uint32 = 0
    batch_size: t.uint32 = 0
    seed: t.uint64 = 0
    wait: bool = True


@dataclass
class OptimiseRep(IdlStruct, typename="vsr_msgs::srv::dds_::Optimise_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""
    job_id: str = ""
    summary: ArchiveSummary = field(default_factory=ArchiveSummary)


@dataclass
class GetGaitReq(IdlStruct, typename="vsr_msgs::srv::dds_::GetGait_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    terrain: str = ""


@dataclass
class GetGaitRep(IdlStruct, typename="vsr_msgs::srv::dds_::GetGait_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""
    elite: Elite = field(default_factory=Elite)
    source: str = ""
    archive_id: str = ""


@dataclass
class ListArchivesReq(IdlStruct, typename="vsr_msgs::srv::dds_::ListArchives_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    structure_needs_at_least_one_member: t.uint8 = 0


@dataclass
class ListArchivesRep(IdlStruct, typename="vsr_msgs::srv::dds_::ListArchives_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""
    archives: t.sequence[ArchiveSummary] = field(default_factory=list)


@dataclass
class GetArchiveReq(IdlStruct, typename="vsr_msgs::srv::dds_::GetArchive_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    id: str = ""


@dataclass
class GetArchiveRep(IdlStruct, typename="vsr_msgs::srv::dds_::GetArchive_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""
    summary: ArchiveSummary = field(default_factory=ArchiveSummary)
    elites: t.sequence[Elite] = field(default_factory=list)


@dataclass
class RunGaitReq(IdlStruct, typename="vsr_msgs::srv::dds_::RunGait_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    terrain: str = ""
    gait: Gait = field(default_factory=Gait)
    rate: t.float64 = 0.0


@dataclass
class RunGaitRep(IdlStruct, typename="vsr_msgs::srv::dds_::RunGait_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""


@dataclass
class StoreArchiveReq(IdlStruct, typename="vsr_msgs::srv::dds_::StoreArchive_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    id: str = ""
    terrain: str = ""
    algorithm: str = ""
    seed: t.uint64 = 0
    evaluations: t.uint64 = 0
    episode_s: t.float64 = 0.0
    archive_json: str = ""


@dataclass
class StoreArchiveRep(IdlStruct, typename="vsr_msgs::srv::dds_::StoreArchive_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    ok: bool = False
    message: str = ""
    summary: ArchiveSummary = field(default_factory=ArchiveSummary)


# ---- rcl_interfaces parameter services, as `ros2 param` on rmw_cyclonedds_cpp sends them --------

@dataclass
class ParameterValue(IdlStruct, typename="rcl_interfaces::msg::dds_::ParameterValue_"):
    type: t.uint8 = 0
    bool_value: bool = False
    integer_value: t.int64 = 0
    double_value: t.float64 = 0.0
    string_value: str = ""
    byte_array_value: t.sequence[t.uint8] = field(default_factory=list)
    bool_array_value: t.sequence[bool] = field(default_factory=list)
    integer_array_value: t.sequence[t.int64] = field(default_factory=list)
    double_array_value: t.sequence[t.float64] = field(default_factory=list)
    string_array_value: t.sequence[str] = field(default_factory=list)


@dataclass
class GetParametersReq(IdlStruct, typename="rcl_interfaces::srv::dds_::GetParameters_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    names: t.sequence[str] = field(default_factory=list)


@dataclass
class GetParametersRep(IdlStruct, typename="rcl_interfaces::srv::dds_::GetParameters_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    values: t.sequence[ParameterValue] = field(default_factory=list)

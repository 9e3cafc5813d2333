cmake_minimum_required(VERSION 3.8)
project(vsr_msgs)

# This directory is also the Rust crate vsr-msgs (Cargo.toml, src/, tests/, deps/); colcon builds
# it as the ament_cmake package declared in package.xml and only the files listed here.

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Gait.msg"
  "msg/Elite.msg"
  "msg/Evaluation.msg"
  "msg/ArchiveSummary.msg"
  "msg/VoxelState.msg"
  "msg/RobotState.msg"
  "msg/OptimisationProgress.msg"
  "msg/TerrainReport.msg"
  "srv/Evaluate.srv"
  "srv/Optimise.srv"
  "srv/GetGait.srv"
  "srv/ListArchives.srv"
  "srv/GetArchive.srv"
  "srv/RunGait.srv"
  "srv/StoreArchive.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

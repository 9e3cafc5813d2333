# The live robot of a sim node, published every control step on /vsr/robot_state.

# Stamp = sim time; frame_id = the world frame ("world").
std_msgs/Header header
# Simulated time since the run started, in seconds.
float64 sim_time
# Terrain the robot is on.
string terrain
# Gait the robot is running.
Gait gait
# Every voxel, in the robot's grid order.
VoxelState[] voxels
# Centre of mass of the robot in metres (world frame).
geometry_msgs/Point centre
# Pitch of the body in radians (counter-clockwise positive).
float64 pitch

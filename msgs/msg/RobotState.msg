# The live robot of a sim node, published on /vsr/robot_state at the node's publish_hz
# (default 20 Hz, wall clock; between two messages the simulation advances rate / publish_hz
# seconds). Nothing is published by a sim node started with live:=false.

# Stamp = simulated time accumulated over every episode (the same as /clock);
# frame_id = the world frame ("world").
std_msgs/Header header
# Simulated time since the current episode started, in seconds (the live robot restarts its
# episode every episode_s seconds and when the terrain changes).
float64 sim_time
# Terrain the robot is on.
string terrain
# Gait the robot is running.
Gait gait
# Every voxel, in the robot's grid order.
VoxelState[] voxels
# Centre of the robot (mean of the voxel centres) in metres (world frame).
geometry_msgs/Point centre
# Pitch of the body in radians (counter-clockwise positive, unwrapped): the angle of the line from
# the top-left to the top-right outer corner.
float64 pitch

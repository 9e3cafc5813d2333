# The state of one voxel of the robot.

# Position of the voxel in the robot's grid (column, row), in cells.
int32 grid_x
int32 grid_y
# Corner positions in metres (world frame, z = 0), counter-clockwise from bottom-left.
geometry_msgs/Point[4] corners
# Centre of the voxel in metres.
geometry_msgs/Point centre
# Current area divided by rest area (dimensionless; 1 = at rest).
float64 area_ratio
# Current control signal of the voxel (dimensionless, -1..1).
float64 control

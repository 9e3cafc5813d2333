# The state of one voxel of the robot.

# Position of the voxel in the robot's grid (column, row), in cells.
int32 grid_x
int32 grid_y
# Corner positions in metres (world frame, z = 0): the outer corners of the voxel's four corner
# squares, clockwise from top-left (top-left, top-right, bottom-right, bottom-left).
geometry_msgs/Point[4] corners
# Centre of the voxel in metres (the mean of its four corner squares' centres).
geometry_msgs/Point centre
# Area of the corners' quadrilateral divided by the nominal voxel area (side^2); dimensionless,
# 1 = the nominal area, about 0.997 at rest under gravity.
float64 area_ratio
# Current control signal of the voxel (its column's u, dimensionless, -1..1).
float64 control

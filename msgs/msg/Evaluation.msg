# The outcome of simulating one gait on one terrain.

# false when the gait could not be evaluated (bad genes, unknown terrain, unstable simulation).
bool ok
# Why ok is false, or empty.
string message
# Fitness: speed |delta_x| / T in m/s, T the episode length (the paper's fitness).
float64 fitness
# Displacement of the robot's centre (mean of the voxel centres) along +x in metres over the
# episode (signed; fitness is its absolute value divided by T).
float64 delta_x
# Behaviour descriptor squish: population variance, over every simulation step, of the distance
# between the robot's bottom-left and top-right outer corners, in m^2 (>= 0).
float64 squish
# Behaviour descriptor wobble: population variance, over every simulation step, of the unwrapped
# body pitch (the line from the top-left to the top-right outer corner), in rad^2 (>= 0).
float64 wobble
# Number of simulation steps run (dt = 1/60 s; 1501 for a 25-s episode).
uint32 steps

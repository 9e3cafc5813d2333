# The outcome of simulating one gait on one terrain.

# false when the gait could not be evaluated (bad genes, unknown terrain, unstable simulation).
bool ok
# Why ok is false, or empty.
string message
# Fitness: delta_x in metres (the paper's fitness).
float64 fitness
# Displacement of the robot's centre along +x in metres over the evaluation.
float64 delta_x
# Behaviour descriptor: mean area compression (dimensionless, 0..1).
float64 squish
# Behaviour descriptor: mean pitch oscillation (dimensionless, 0..1).
float64 wobble
# Number of simulation steps run.
uint32 steps

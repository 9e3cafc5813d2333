# One elite of an archive (MAP-Elites, CMA-ME, or the 10x10 archive CMA-ES keeps of everything it
# evaluated): a gait and its outcome.

Gait gait
# Fitness: speed |delta_x| / T in m/s over an episode of T seconds, on the training terrain (in a
# GetGait answer with source "transfer" or "transfer-cached": on the requested terrain).
float64 fitness
# Behaviour descriptor 1 (squish): population variance, over every simulation step, of the
# distance between the robot's bottom-left and top-right outer corners, in m^2 (>= 0).
float64 squish
# Behaviour descriptor 2 (wobble): population variance, over every simulation step, of the
# unwrapped body pitch (the line from the top-left to the top-right outer corner), in rad^2 (>= 0).
float64 wobble
# Linear index of the archive cell (row-major over the archive shape: squish row, wobble column).
uint32 cell
# Which evaluation of the run produced this elite (1-based; 0 = unknown).
uint64 evaluation

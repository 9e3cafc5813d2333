# One elite of a MAP-Elites archive (or the best of a CMA-ES run): a gait and its outcome.

Gait gait
# Fitness on the training terrain: distance travelled along +x in metres.
float64 fitness
# Behaviour descriptor 1: mean area compression of the voxels (dimensionless, 0..1).
float64 squish
# Behaviour descriptor 2: mean pitch oscillation of the body (dimensionless, 0..1).
float64 wobble
# Linear index of the archive cell (row-major over the archive shape); 0 for CMA-ES.
uint32 cell
# Which evaluation of the run produced this elite (1-based; 0 = unknown).
uint64 evaluation

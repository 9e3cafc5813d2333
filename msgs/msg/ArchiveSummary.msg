# What a stored archive (repertoire) is, without its elites.

# Store-wide unique archive id.
string id
# Terrain the archive was trained on (a built-in name or a terrain spec).
string terrain
# Algorithm that produced it: "map-elites", "cma-es" or "cma-me".
string algorithm
# Seed of the run.
uint64 seed
# Archive grid shape (cells per behaviour dimension: squish, wobble); [10, 10] for archives built
# by the optimiser node, whatever the algorithm (CMA-ES keeps a 10x10 archive too).
uint32[] shape
# Lower bounds of the behaviour space, one per dimension (squish m^2, wobble rad^2).
float64[] bounds_low
# Upper bounds of the behaviour space, one per dimension (squish m^2, wobble rad^2); values
# outside the bounds are clipped into the edge cells.
float64[] bounds_high
# Number of filled cells (elites).
uint32 elites
# Fraction of cells filled (0..1).
float64 coverage
# QD score: sum of the elites' fitness (offset 0, fitness is never negative), m/s.
float64 qd_score
# Best fitness in the archive, m/s (0 for an archive without elites).
float64 best_fitness
# Evaluations spent to build it.
uint64 evaluations
# When the archive was created (wall clock).
builtin_interfaces/Time created

# What a stored archive (repertoire) is, without its elites.

# Store-wide unique archive id.
string id
# Terrain the archive was trained on (a built-in name or a terrain spec).
string terrain
# Algorithm that produced it: "map-elites", "cma-es" or "cma-me".
string algorithm
# Seed of the run.
uint64 seed
# Archive grid shape (cells per behaviour dimension: squish, wobble); empty for CMA-ES.
uint32[] shape
# Lower bounds of the behaviour space, one per dimension.
float64[] bounds_low
# Upper bounds of the behaviour space, one per dimension.
float64[] bounds_high
# Number of filled cells (elites).
uint32 elites
# Fraction of cells filled (0..1).
float64 coverage
# QD score: sum of the elites' fitness (offset so every elite counts positively), metres.
float64 qd_score
# Best fitness in the archive, metres.
float64 best_fitness
# Evaluations spent to build it.
uint64 evaluations
# When the archive was created (wall clock).
builtin_interfaces/Time created

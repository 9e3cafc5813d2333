# Progress of an optimisation job, published by the optimiser node while it runs.

string job_id
# "map-elites", "cma-es" or "cma-me".
string algorithm
string terrain
# Evaluations done so far and the job's budget.
uint64 evaluations
uint64 budget
# Best fitness so far, metres.
float64 best_fitness
# QD score so far (0 for CMA-ES), metres.
float64 qd_score
# Archive coverage so far (0..1; 0 for CMA-ES).
float64 coverage
# true on the last message of a job (finished, failed or cancelled).
bool done
# Human-readable status, the error when a job failed.
string message

# Progress of an optimisation job, published by the optimiser node on /vsr/optimisation_progress
# after every batch, while the archive is being stored, and once when the job ends.

string job_id
# "map-elites", "cma-es" or "cma-me".
string algorithm
string terrain
# Evaluations done so far and the job's budget.
uint64 evaluations
uint64 budget
# Best fitness so far, m/s.
float64 best_fitness
# QD score of the job's 10x10 archive so far (every algorithm keeps one, CMA-ES too), m/s.
float64 qd_score
# Coverage of the job's 10x10 archive so far (0..1).
float64 coverage
# true on the last message of a job only: sent after the archive was stored in the repertoire,
# or when the job failed (including when the archive could not be stored or was refused).
bool done
# Empty after a batch; "storing" while the archive is handed to the repertoire; on the last
# message "done: ..." on success, "failed: <why>" otherwise.
string message

# One gait of the voxel-based soft robot: the optimiser's genome and the controller
# parameters decoded from it (sim-core's sinusoidal controller, the Rieffel lab's mapping).
# Every voxel of column c follows u = clip(amplitude * sin(-2*pi*frequency_hz*t + phases_rad[c]), -1, 1).

# The genome: 2 + one gene per column of the robot (5 for the biped), each in [0, 1]:
# [amplitude gene, frequency gene, phase gene of column 0, column 1, ...].
float64[] genes
# Actuation amplitude A = 10 * genes[0] (dimensionless, 0..10); the control u is clipped to
# [-1, 1], so with A > 1 the wave saturates into a square-ish wave.
float64 amplitude
# Actuation frequency f = 4 * genes[1] in Hz (0..4), the same for every voxel.
float64 frequency_hz
# Phase of each column in radians, 2*pi * genes[2 + c], one per column ordered by x (3 for the
# biped); every voxel of a column shares its phase.
float64[] phases_rad

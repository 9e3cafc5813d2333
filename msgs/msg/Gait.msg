# One gait of the voxel-based soft robot: the optimiser's genome and the controller
# parameters decoded from it (sim-core's sinusoidal controller).

# The genome as the optimiser sees it (dimensionless, the optimiser's bounds).
float64[] genes
# Actuation amplitude: peak relative change of a voxel's rest area (dimensionless, 0..1).
float64 amplitude
# Actuation frequency in Hz (the same for every voxel).
float64 frequency_hz
# Phase offset of each voxel's actuation in radians, one per voxel in the robot's grid order.
float64[] phases_rad

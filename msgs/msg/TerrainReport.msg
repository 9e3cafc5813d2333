# A robot's report of the terrain it is on (published on /vsr/terrain).

# Stamp = when the terrain was detected.
std_msgs/Header header
# Terrain name (one of the built-in six) or a terrain spec.
string terrain

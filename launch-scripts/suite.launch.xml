<?xml version="1.0"?>
<!-- The vsr suite for ROS 2 users: `ros2 launch vsr_nodes suite.launch.xml` after
     `launch-scripts/install-ament.sh PREFIX` and `source PREFIX/setup.sh` (or with the package on
     AMENT_PREFIX_PATH). Same nodes as `vsr launch`, without its bootstrap step; build repertoires
     with `ros2 service call /vsr/optimiser/optimise vsr_msgs/srv/Optimise "{algorithm: map-elites,
     terrain: flat, budget: 400, batch_size: 20, seed: 1, wait: true}"`. -->
<launch>
  <arg name="store" default="vsr-store" description="archive store directory of the repertoire"/>
  <arg name="episode_s" default="25.0" description="episode length of evaluations and the live robot, s"/>
  <arg name="record" default="true" description="start the recorder (bag in bags/TIMESTAMP)"/>

  <node pkg="vsr_nodes" exec="sim_node" name="sim_1" namespace="/vsr" output="screen" args="--id 1">
    <param name="episode_s" value="$(var episode_s)"/>
  </node>
  <node pkg="vsr_nodes" exec="sim_node" name="sim_2" namespace="/vsr" output="screen" args="--id 2">
    <param name="episode_s" value="$(var episode_s)"/>
    <param name="live" value="false"/>
    <param name="publish_clock" value="false"/>
  </node>
  <node pkg="vsr_nodes" exec="optimiser_node" name="optimiser" namespace="/vsr" output="screen">
    <param name="episode_s" value="$(var episode_s)"/>
  </node>
  <node pkg="vsr_nodes" exec="repertoire_node" name="repertoire" namespace="/vsr" output="screen">
    <param name="store" value="$(var store)"/>
  </node>
  <node pkg="vsr_nodes" exec="recorder" name="recorder" namespace="/vsr" output="screen"
        if="$(var record)"/>
</launch>

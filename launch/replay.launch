<launch>
  <!-- Replays a recorded (or simulated) flight through the same matching pipeline as the real
       flight, optionally generates the inspection trajectory from the accepted TF, and shows it all
       in RVIZ (rviz/inspection.rviz).
       first a bag: rosrun turbine_sim make_bag with the flags scenario paper_os1_64, seed 1, out
       /tmp/p.bag (XML comments cannot hold a double dash: see rviz/README.md for the command line)
       roslaunch launch/replay.launch bag:=/tmp/p.bag
       roslaunch launch/replay.launch bag:=/tmp/v.bag points:=/velodyne_points rate:=0.5 rviz:=false -->
  <arg name="bag" doc="bag file to play (required), e.g. written by `rosrun turbine_sim make_bag`"/>
  <arg name="points" default="/os_cloud_node/points" doc="PointCloud2 topic of the LiDAR in the bag (/velodyne_points for a VLP-16)"/>
  <arg name="rate" default="1.0" doc="playback speed factor (rosbag play -r); lower it on a slow machine"/>
  <arg name="start" default="0.0" doc="s, start this far into the bag (rosbag play -s)"/>
  <arg name="loop" default="false" doc="true: play the bag in a loop (the pipeline resets on the jump back in time)"/>
  <arg name="delay" default="3.0" doc="s of wall time to wait before playing, so the pipeline and RVIZ are subscribed"/>
  <arg name="turbine_file" default="$(find turbine_description)/config/turbines/default.yaml" doc="the turbine's dimensions (turbine_description config/turbines/*.yaml, every dimension; default the paper's 45 m / 30 m turbine), for the matcher and the trajectory node"/>
  <arg name="model_pcd" default="" doc="optional model PCD for the matcher; empty = build the model from turbine_file"/>
  <arg name="trajectory" default="true" doc="true: run trajectory_gen's node on the accepted TF (path and markers in RVIZ)"/>
  <arg name="trajectory_config" default="$(find trajectory_gen)/config/trajectory.yaml" doc="trajectory_node parameters; the turbine comes from turbine_file"/>
  <arg name="trajectory_output_dir" default="/tmp/trajectory_gen" doc="where trajectory_node writes its CSVs (empty: do not write)"/>
  <arg name="rviz" default="true" doc="true: start RVIZ with rviz_config"/>
  <arg name="rviz_config" default="$(dirname)/../rviz/inspection.rviz" doc="RVIZ configuration file"/>

  <!-- The pipeline, on simulated time from the bag's clock. -->
  <include file="$(dirname)/matching.launch">
    <arg name="use_sim_time" value="true"/>
    <arg name="points" value="$(arg points)"/>
    <arg name="turbine_file" value="$(arg turbine_file)"/>
    <arg name="model_pcd" value="$(arg model_pcd)"/>
  </include>

  <!-- -loop only when asked: roslaunch has no conditional argument strings, so two nodes. -->
  <node unless="$(arg loop)" pkg="rosbag" type="play" name="player" output="screen"
        args="--clock -q --delay=$(arg delay) -r $(arg rate) -s $(arg start) $(arg bag)"/>
  <node if="$(arg loop)" pkg="rosbag" type="play" name="player" output="screen"
        args="--clock -q --loop --delay=$(arg delay) -r $(arg rate) -s $(arg start) $(arg bag)"/>

  <node if="$(arg trajectory)" pkg="trajectory_gen" type="trajectory_node" name="trajectory_node" output="screen">
    <rosparam command="load" file="$(arg trajectory_config)"/>
    <param name="output_dir" value="$(arg trajectory_output_dir)"/>
    <rosparam command="load" file="$(arg turbine_file)" ns="turbine"/>
    <!-- it acts only on a fresh accepted match from the matcher's manager (docs/CONTRACTS.md 8.2) -->
    <remap from="~match_in" to="/turbine_matching/matcher/match_out"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)" output="log"/>
</launch>

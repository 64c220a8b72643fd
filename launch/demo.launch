<launch>
  <!-- The simulated inspection mission, end to end, headless by default:
         roslaunch launch/demo.launch output:=/tmp/turbine_demo
       Phase 1 (real time): turbine_sim's live simulator flies the climb in front of the turning
       turbine, the matching pipeline locks on (TF world -> turbine), trajectory_gen builds the
       trajectory from the accepted TF. Phase 2 (faster than real time): the mission node stops the
       simulator, flies the trajectory with a simulated UAV, and at every station runs the range
       finder through the real trigger firmware in simavr, renders the gimbal camera at every
       shutter pulse and tags the images. It then writes OUTPUT/report.json, report.md,
       coverage.png, images/ and exits, which ends this launch (required="true"). -->
  <arg name="output" default="/tmp/turbine_demo" doc="campaign root: the run files into OUTPUT/FARM/TURBINE_ID/UTC-DATE-TIME/ (report.html, report.json, report.md, coverage.png, images/, trajectory/), never over an earlier inspection"/>
  <arg name="farm_file" default="$(dirname)/../turbine_inspection/config/farms/pometeno_brdo_example.csv" doc="farm layout CSV (turbine id, WGS 84 position, ground height, dimensions); the default is an EXAMPLE with made-up positions"/>
  <arg name="turbine_id" default="T01" doc="the inspected turbine in farm_file: its dimensions configure the matcher and the trajectory, its position is the matcher's prior"/>
  <arg name="simulated_turbine_id" default="T01" doc="the farm row the simulator's turbine stands at (georeferences the simulated world); turbine_id:=T02 with this T01 shows the refusal of a turbine far from its farm position"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz"/>
  <arg name="scenario" default="paper_os1_64" doc="turbine_sim scenario (name or YAML path); its turbine must match the matching/trajectory defaults"/>
  <arg name="seed" default="-1" doc="simulator noise seed; -1 keeps the scenario's"/>
  <arg name="points_topic" default="/os_cloud_node/points" doc="LiDAR topic: /os_cloud_node/points for os1-* scenarios, /velodyne_points for vlp16"/>
  <arg name="max_stations" default="0" doc="0 = fly every station; N = stop after the first N (short test runs)"/>
  <arg name="time_scale" default="20.0" doc="x real time of the simulated flight between stations in phase 2 (0 = no pacing)"/>
  <arg name="accept_timeout_s" default="300.0" doc="s of wall time to wait for an accepted match before the mission gives up (and still writes a report)"/>
  <arg name="firmware_dir" default="$(dirname)/../firmware" doc="firmware/ folder: build/camera_trigger.elf and build/fw_sim (built with make if missing)"/>
  <arg name="firmware_build_dir" default="$(arg firmware_dir)/build" doc="where camera_trigger.elf and fw_sim are (or are built to)"/>
  <arg name="firmware_backend" default="auto" doc="auto: the real ELF in simavr if available, else firmware/lib/trigger built for the host (fw_host); simavr; host"/>

  <!-- A relative output is relative to where roslaunch was started (nodes run in ROS_HOME). -->
  <arg name="output_dir" value="$(eval arg('output') if arg('output').startswith('/') else optenv('PWD', '.') + '/' + arg('output'))" doc="absolute form of output (not to be set)"/>

  <!-- Phase 1: the live simulator (wall time), the matching pipeline, the trajectory node. -->
  <include file="$(find turbine_sim)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="points_topic" value="$(arg points_topic)"/>
  </include>

  <!-- The turbine's dimensions from the farm file (one value per argument, read by
       turbine_inspection's farm_turbine tool; a missing id or a bad row stops the launch). -->
  <arg name="farm_turbine" value="$(find turbine_inspection)/scripts/farm_turbine $(arg farm_file) $(arg turbine_id)" doc="the lookup command (not to be set)"/>
  <include file="$(dirname)/matching.launch">
    <arg name="points" value="$(arg points_topic)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_turbine)"/>
  </include>

  <!-- trajectory_gen writes into a staging folder unique to this launch; the mission files it
       into the inspection folder's trajectory/ at the end. -->
  <arg name="trajectory_staging" value="$(arg output_dir)/.staging/$(anon trajectory)" doc="(not to be set)"/>
  <include file="$(find trajectory_gen)/launch/trajectory.launch">
    <arg name="output_dir" value="$(arg trajectory_staging)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_turbine)"/>
  </include>

  <!-- The mission: lock-on bookkeeping, simulated flight, stations, report. Ends the launch. -->
  <node pkg="turbine_inspection" type="mission_node" name="mission" output="screen" required="true">
    <rosparam command="load" file="$(find turbine_inspection)/config/mission.yaml"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="trajectory_dir" value="$(arg trajectory_staging)"/>
    <param name="farm_file" value="$(arg farm_file)"/>
    <param name="turbine_id" value="$(arg turbine_id)"/>
    <param name="simulated_turbine_id" value="$(arg simulated_turbine_id)"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="max_stations" value="$(arg max_stations)"/>
    <param name="time_scale" value="$(arg time_scale)"/>
    <param name="accept_timeout_s" value="$(arg accept_timeout_s)"/>
    <param name="firmware_dir" value="$(arg firmware_dir)"/>
    <param name="firmware_build_dir" value="$(arg firmware_build_dir)"/>
    <param name="firmware_backend" value="$(arg firmware_backend)"/>
    <param name="simulator_node" value="/turbine_sim"/>
    <param name="trajectory_node" value="/trajectory_node"/>
    <remap from="~match_in" to="/turbine_matching/matcher/match_out"/>
    <remap from="~true_pose_in" to="/sim/base_link_pose_true"/>
    <remap from="~trajectory_in" to="/tracker/input_trajectory"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find turbine_inspection)/../rviz/inspection.rviz"/>
</launch>

<launch>
  <!-- The simulated inspection mission, end to end, headless by default:
         roslaunch launch/demo.launch output:=/tmp/turbine_demo
       Phase 1 (real time): turbine_sim's live simulator flies the climb in front of the turning
       turbine, the matching pipeline locks on (TF world -> turbine, TurbineMatch accepted).
       Phase 2 (real time): the mission node hands the UAV over to the demo's simulated UAV
       (uav_sim_node: a LARICS TOPP tracker emulator + a 5 kg multirotor model in 5 m/s gusts);
       the executive flies station by station through it (legs at the tracker's 100 Hz,
       arrival, gimbal, arm, dwell, disarm, return to the start). The mission node is the
       simulated trigger: at every arm it runs the range finder through the real trigger
       firmware in simavr at the UAV's actual pose, renders the gimbal camera at every shutter
       pulse and tags the images. When the executive is back at the start it writes
       report.html, report.json, report.md, coverage.png, images/ (geotagged JPEGs) and
       matching.bag (record_bag) into OUTPUT/FARM/TURBINE_ID/UTC-DATE-TIME/ and exits, which ends this launch
       (required="true"). The LiDAR simulator and the matcher keep running (fresh evidence). -->
  <arg name="output" default="/tmp/turbine_demo" doc="campaign root: the run files into OUTPUT/FARM/TURBINE_ID/UTC-DATE-TIME/ (report.html, report.json, report.md, coverage.png, images/, trajectory/), never over an earlier inspection"/>
  <arg name="farm_file" default="$(dirname)/../turbine_inspection/config/farms/pometeno_brdo_example.csv" doc="farm layout CSV (turbine id, WGS 84 position, ground height, dimensions); the default is an EXAMPLE with made-up positions"/>
  <arg name="turbine_id" default="T01" doc="the inspected turbine in farm_file: its dimensions configure the matcher, the trajectory and the executive, its position is the matcher's prior"/>
  <arg name="simulated_turbine_id" default="T01" doc="the farm row the simulator's turbine stands at (georeferences the simulated world); turbine_id:=T02 with this T01 shows the refusal of a turbine far from its farm position"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz"/>
  <arg name="scenario" default="paper_os1_64" doc="turbine_sim scenario (name or YAML path); its turbine must match the matching/trajectory defaults; nacelle_yaw:=true replaces it by yaw_demo"/>
  <arg name="nacelle_yaw" default="false" doc="the yawing-nacelle variant (issue 12.5): scenario yaw_demo (paper_os1_64's turbine), the nacelle yaws 20 deg at 1 deg/s from the moment half of the stations are done (the mission asks the simulator); the executive re-plans, the report's nacelle_yaw section gives the re-plans, the clearance against the moving rotor and the coverage"/>
  <arg name="replan" default="true" doc="false: the executive never re-plans (its replan thresholds 1e6 m / 360 deg, no settled re-plan): only to see the yaw test fail"/>
  <arg name="nacelle_yaw_at_fraction" default="0.5" doc="with nacelle_yaw: the fraction of the target stations done when the yaw starts (0.5 = halfway)"/>
  <arg name="sim_scenario" value="$(eval 'yaw_demo' if arg('nacelle_yaw') else arg('scenario'))" doc="the scenario actually simulated (not to be set)"/>
  <arg name="seed" default="-1" doc="simulator noise seed; -1 keeps the scenario's"/>
  <arg name="points_topic" default="/os_cloud_node/points" doc="LiDAR topic: /os_cloud_node/points for os1-* scenarios, /velodyne_points for vlp16"/>
  <arg name="max_stations" default="0" doc="0 = fly every station; N = only the first N, then return (short test runs)"/>
  <arg name="tracker" default="topp" doc="executive's tracker adapter: topp (tracker/input_trajectory at 100 Hz) or pose (tracker/input_pose via points); the simulated UAV speaks both"/>
  <arg name="gust_amplitude_mps" default="5.0" doc="m/s, peak wind gust of the simulated UAV (0 = calm)"/>
  <arg name="record_bag" default="true" doc="record the matching topics (/tf, /tf_static, TurbineMatch, RotorState, /diagnostics, odometry, executive state and re-plans, the simulator's true poses; not the LiDAR clouds: ~6-7 MB/s) into the inspection folder's matching.bag (turbine_inspection config/mission.yaml bag_topics)"/>
  <arg name="accept_timeout_s" default="300.0" doc="s of wall time to wait for an accepted match before the mission gives up (and still writes a report)"/>
  <arg name="firmware_dir" default="$(dirname)/../firmware" doc="firmware/ folder: build/camera_trigger.elf and build/fw_sim (built with make if missing)"/>
  <arg name="firmware_build_dir" default="$(arg firmware_dir)/build" doc="where camera_trigger.elf and fw_sim are (or are built to)"/>
  <arg name="rotor_state" default="true" doc="true: the simulated trigger seeds the firmware's prediction from /turbine_matching/rotor_state (valid only; reactive otherwise) so the pulse leads the blade by the shutter lag; false: the reactive mode at every station (the old behaviour)"/>
  <arg name="shutter_lag_ms" default="80" doc="ms, the demo camera's shutter lag (pulse -> exposure; the board is told LAG)"/>
  <arg name="firmware_backend" default="host" doc="host: firmware/lib/trigger built for the host (fw_host, faster than real time, fires within 0.2 ms of the ELF); simavr: the real ELF in simavr (on a loaded 2-core machine ~1.4x slower than real time: the dwells then stretch until the shots arrive); auto: simavr if available"/>

  <!-- A relative output is relative to where roslaunch was started (nodes run in ROS_HOME). -->
  <arg name="output_dir" value="$(eval arg('output') if arg('output').startswith('/') else optenv('PWD', '.') + '/' + arg('output'))" doc="absolute form of output (not to be set)"/>

  <!-- Phase 1: the live simulator (wall time), the matching pipeline, the trajectory node. -->
  <include file="$(find turbine_sim)/launch/sim.launch">
    <arg name="scenario" value="$(arg sim_scenario)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="points_topic" value="$(arg points_topic)"/>
    <arg name="nacelle_yaw_on_request" value="$(arg nacelle_yaw)"/>
  </include>

  <!-- The turbine's dimensions from the farm file (every dimension as one YAML mapping, read by
       turbine_inspection's farm_turbine tool into each node's turbine/ namespace; a missing id
       or a bad row stops the launch). -->
  <arg name="farm_turbine" value="$(find turbine_inspection)/scripts/farm_turbine $(arg farm_file) $(arg turbine_id) --dimensions" doc="the lookup command (not to be set)"/>
  <include file="$(dirname)/matching.launch">
    <arg name="points" value="$(arg points_topic)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_turbine)"/>
  </include>

  <!-- The trajectory node writes the plan's CSVs (into a staging folder unique to this launch;
       the mission files it into the inspection folder's trajectory/ at the end) and markers; its
       trajectory goes to a display topic, NOT to the tracker: the executive flies the plan leg
       by leg. -->
  <arg name="trajectory_staging" value="$(arg output_dir)/.staging/$(anon trajectory)" doc="(not to be set)"/>
  <include file="$(find trajectory_gen)/launch/trajectory.launch">
    <arg name="output_dir" value="$(arg trajectory_staging)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_turbine)"/>
    <arg name="tracker_topic" value="/trajectory_node/planned_trajectory"/>
  </include>

  <!-- Phase 2: the simulated UAV (TOPP tracker emulator + multirotor in gusts) and the executive. -->
  <include file="$(find turbine_inspection)/launch/uav_sim.launch">
    <arg name="initial_pose_topic" value="/mission/initial_pose_out"/>
    <arg name="odometry_topic" value="/odometry"/>
  </include>
  <param name="uav_sim/uav/gust_amplitude_mps" value="$(arg gust_amplitude_mps)"/>
  <include file="$(find turbine_inspection)/launch/executive.launch">
    <arg name="tracker" value="$(arg tracker)"/>
    <arg name="odometry_topic" value="/odometry"/>
    <arg name="trigger_ns" value="/mission"/>
    <arg name="turbine_publisher" value="/turbine_matching/turbine_matching_manager"/>
    <arg name="progress_file" value="$(arg output_dir)/.staging/$(anon executive)/progress.json"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_turbine)"/>
  </include>
  <param name="executive/max_stations" value="$(arg max_stations)"/>
  <group unless="$(arg replan)">
    <param name="executive/replan_yaw_deg" value="360.0"/>
    <param name="executive/replan_translation_m" value="1000000.0"/>
    <param name="executive/settled_yaw_deg" value="0.0"/>
    <param name="executive/settled_translation_m" value="0.0"/>
  </group>

  <!-- The mission: lock-on bookkeeping, hand-over, the simulated trigger and camera, report.
       Ends the launch. -->
  <node pkg="turbine_inspection" type="mission_node" name="mission" output="screen" required="true">
    <rosparam command="load" file="$(find turbine_inspection)/config/mission.yaml"/>
    <rosparam command="load" file="$(find trajectory_gen)/config/trajectory.yaml" ns="trajectory"/>
    <param name="trajectory/turbine" type="yaml" command="$(arg farm_turbine)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="trajectory_dir" value="$(arg trajectory_staging)"/>
    <param name="farm_file" value="$(arg farm_file)"/>
    <param name="turbine_id" value="$(arg turbine_id)"/>
    <param name="simulated_turbine_id" value="$(arg simulated_turbine_id)"/>
    <param name="scenario" value="$(arg sim_scenario)"/>
    <param name="max_stations" value="$(arg max_stations)"/>
    <param name="nacelle_yaw_at_fraction" value="$(eval arg('nacelle_yaw_at_fraction') if arg('nacelle_yaw') else 0.0)"/>
    <param name="accept_timeout_s" value="$(arg accept_timeout_s)"/>
    <param name="record_bag" value="$(arg record_bag)"/>
    <param name="firmware_dir" value="$(arg firmware_dir)"/>
    <param name="firmware_build_dir" value="$(arg firmware_build_dir)"/>
    <param name="firmware_backend" value="$(arg firmware_backend)"/>
    <param name="rotor_state/use" value="$(arg rotor_state)"/>
    <param name="camera/shutter_lag_ms" value="$(arg shutter_lag_ms)"/>
    <remap from="~match_in" to="/turbine_matching/matcher/match_out"/>
    <remap from="~true_pose_in" to="/sim/base_link_pose_true"/>
    <remap from="~odometry_in" to="/odometry"/>
    <remap from="~executive_state_in" to="/executive/state"/>
    <remap from="~station_report_in" to="/executive/station_report"/>
    <remap from="~gimbal_in" to="/gimbal/pitch_command"/>
    <remap from="~rotor_state_in" to="/turbine_matching/rotor_state"/>
    <remap from="~sim_start_time_in" to="/turbine_sim/start_time_out"/>
    <remap from="~true_turbine_pose_in" to="/turbine_sim/true_turbine_pose_out"/>
    <remap from="~replans_in" to="/executive/replans"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find turbine_inspection)/../rviz/inspection.rviz"/>
</launch>

<launch>
  <!-- The real inspection flight on the UAV, everything in the UAV's namespace `ns` with relative
       topics: LiDAR driver topic -> turbine matching (one nodelet manager, launch/matching.launch)
       -> TurbineMatch + TF world -> turbine -> the mission executive (turbine_inspection), which
       plans with trajectory_gen's core and flies station by station through the tracker
       (`tracker`: topp = LARICS uav_ros_tracker's TOPP tracker: tracker/input_trajectory,
       tracker/status, tracker/enable, tracker/reset; pose = tracker/input_pose only), points the
       gimbal, arms and disarms the trigger board (camera_trigger's trigger_bridge on a serial
       port) and returns to the start point; the image tagger on the camera topic. The trajectory
       node only writes the plan's CSVs and markers (its trajectory goes to a display topic, not to
       the tracker). The drivers (LiDAR, autopilot/odometry, tracker, camera, gimbal) are started
       separately, in the same namespace. With `ns` set, the frames default to `ns/map`,
       `ns/base_link`, `ns/turbine` too; `odom_topic` turns the autopilot's nav_msgs/Odometry into
       the TF the matcher needs when the autopilot publishes none (odometry_to_tf). The images' GPS
       position needs the world frame's origin (georeference:=) or the autopilot's GPS fix
       (geo_source:=fix): without either the launch stops.
         roslaunch launch/drone.launch ns:=red tracker:=topp lidar_driver:=velodyne port:=/dev/ttyACM0 georeference:="43.61 16.47 702.0 0.0"
         roslaunch launch/drone.launch lidar_driver:=livox_ros_driver2 ns:=red odom_topic:=/red/odometry geo_source:=fix
         roslaunch launch/drone.launch ns:=red farm_file:=FARM.csv turbine_id:=T01 georeference:="43.61 16.47 702.0 0.0"
       (tested command lines per driver: turbine_matching/README.md "LiDAR drivers") -->
  <arg name="ns" default="" doc="the UAV's namespace (LARICS: UAV_NAMESPACE, e.g. red): every topic below is relative to it, and the frames default to ns/map, ns/base_link, ns/turbine; empty = no namespace, frames world, base_link, turbine"/>
  <arg name="tracker" default="topp" doc="topp (LARICS TOPP tracker: tracker/input_trajectory at its sampling rate, tracker/status, tracker/enable, tracker/reset) or pose (tracker/input_pose)"/>
  <arg name="odometry" default="mavros/global_position/local" doc="nav_msgs/Odometry of the UAV, relative to ns (the LARICS default)"/>
  <arg name="gimbal_interface" default="auto" doc="float64 (gimbal/pitch_command, rad), mavros_mount (mavros_msgs/MountControl on mavros/mount_control/command, deg; needs mavros_msgs, not in Debian) or auto (mavros_mount when mavros_msgs is installed)"/>
  <arg name="lidar_driver" default="auto"
       doc="point-time convention and default topic of the LiDAR driver: auto (decided from each cloud; topic os_cloud_node/points) | velodyne (velodyne_points) | ouster_example1 (os1_node/points) | ouster_example2 (os_cloud_node/points) | ouster_ros (ouster/points) | livox_ros_driver2 (livox/lidar, PointCloud2: xfer_format 0) (docs/CONTRACTS.md 3, 8.3)"/>
  <arg name="points" default="$(eval ('/' + arg('ns') if arg('ns') else '') + {'velodyne': '/velodyne_points', 'ouster_example1': '/os1_node/points', 'ouster_ros': '/ouster/points', 'livox_ros_driver2': '/livox/lidar'}.get(arg('lidar_driver'), '/os_cloud_node/points'))"
       doc="sensor_msgs/PointCloud2 topic of the LiDAR driver (default: the driver's topic in ns, chosen by lidar_driver)"/>
  <arg name="world_frame" default="$(eval arg('ns') + '/map' if arg('ns') else 'world')" doc="odometry / map frame (TF world_frame -> base_frame from the autopilot or from odom_topic)"/>
  <arg name="odom_topic" default="" doc="nav_msgs/Odometry broadcast as TF world_frame -> base_frame by odometry_to_tf (covariance ignored), e.g. the same topic as odometry; empty = the autopilot publishes that TF itself"/>
  <arg name="use_sim_time" default="false" doc="true when replaying a bag with --clock (tests)"/>
  <arg name="base_frame" default="$(eval arg('ns') + '/base_link' if arg('ns') else 'base_link')" doc="UAV body frame"/>
  <arg name="turbine_frame" default="$(eval arg('ns') + '/turbine' if arg('ns') else 'turbine')" doc="frame broadcast once the match is accepted"/>
  <arg name="turbine_file" default="$(find turbine_description)/config/turbines/default.yaml" doc="the inspected turbine's dimensions (turbine_description config/turbines/*.yaml: every dimension, units in the file; default the paper's 45 m / 30 m turbine): one file for the matcher, the trajectory node, the executive, the trigger bridge and the tagger"/>
  <arg name="farm_file" default="" doc="farm layout CSV (turbine_inspection config/farms/*.csv: turbine id, WGS 84 position, ground height, dimensions); with turbine_id set, the dimensions come from its row instead of turbine_file and its position is the matcher's prior (a turbine farther than prior/radius_m is refused); empty = no farm"/>
  <arg name="turbine_id" default="" doc="the inspected turbine's id in farm_file (required with farm_file)"/>
  <arg name="georeference" default="" doc="the world frame's origin on WGS 84 as 'LAT_DEG LON_DEG ELLIPSOIDAL_HEIGHT_M YAW_DEG' (yaw: world +x counter-clockwise from East; the autopilot's local-frame origin): converts the farm position into world_frame for the prior (required with farm_file) and georeferences the tagger's images (required with geo_source georeference: a flight never tags its images with an example origin)"/>
  <arg name="geo_source" default="georeference" doc="where the images' GPS position comes from: georeference (the camera's world position through georeference) or fix (the autopilot's sensor_msgs/NavSatFix on gps_fix_topic nearest the shot)"/>
  <arg name="gps_fix_topic" default="mavros/global_position/global" doc="sensor_msgs/NavSatFix of the autopilot, relative to ns (used with geo_source fix)"/>
  <arg name="farm_turbine" value="$(eval '' if not arg('farm_file') else find('turbine_inspection') + '/scripts/farm_turbine ' + arg('farm_file') + ' ' + (arg('turbine_id') or 'TURBINE_ID_NOT_SET'))" doc="the farm lookup command (not to be set)"/>
  <arg name="farm_dimensions" value="$(eval arg('farm_turbine') + ' --dimensions' if arg('farm_turbine') else '')" doc="(not to be set)"/>
  <arg name="farm_prior" value="$(eval arg('farm_turbine') + ' --georeference ' + arg('georeference') if arg('farm_turbine') else '')" doc="(not to be set)"/>
  <arg name="port" default="/dev/ttyACM0" doc="serial device of the trigger board (Arduino Mega 2560 USB)"/>
  <arg name="image_topic" default="camera/image_raw" doc="camera images (sensor_msgs/Image) for the tagger, relative to ns"/>
  <arg name="gimbal_pitch_topic" default="gimbal/pitch" doc="measured gimbal pitch (std_msgs/Float64, rad, negative = down), relative to ns"/>
  <arg name="output" default="$(env HOME)/inspection" doc="output directory: trajectory/ CSVs and images/ with their sidecars"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz (on the drone; the ground station uses launch/ground.launch)"/>
  <arg name="matcher_node" value="$(eval ('/' + arg('ns') if arg('ns') else '') + '/turbine_matching/turbine_matching_manager')" doc="the matcher's node name on the master (the nodelet manager): the only accepted TurbineMatch publisher (not to be set)"/>

  <group ns="$(eval arg('ns') if arg('ns') else '/')">
  <node if="$(eval arg('odom_topic') != '')" pkg="turbine_matching" type="odometry_to_tf" name="odometry_to_tf" output="screen">
    <rosparam command="load" file="$(find turbine_matching)/config/odometry_to_tf.yaml"/>
    <remap from="~odom_in" to="$(arg odom_topic)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>

  <remap from="gps_fix_in" to="$(arg gps_fix_topic)"/>
  <include file="$(find turbine_bringup)/launch/matching.launch">
    <arg name="turbine_file" value="$(arg turbine_file)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_dimensions)"/>
    <arg name="prior_cmd" value="$(arg farm_prior)"/>
    <arg name="points" value="$(arg points)"/>
    <arg name="lidar_driver" value="$(arg lidar_driver)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="turbine_frame" value="$(arg turbine_frame)"/>
    <arg name="body_frame" value="$(arg base_frame)"/>
  </include>

  <include file="$(find trajectory_gen)/launch/trajectory.launch">
    <arg name="turbine_file" value="$(arg turbine_file)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_dimensions)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="turbine_frame" value="$(arg turbine_frame)"/>
    <arg name="output_dir" value="$(arg output)/trajectory"/>
    <arg name="tracker_topic" value="trajectory_node/planned_trajectory"/>
    <arg name="match_topic" value="turbine_matching/matcher/match_out"/>
    <arg name="turbine_publisher" value="$(arg matcher_node)"/>
  </include>

  <include file="$(find turbine_inspection)/launch/executive.launch">
    <arg name="turbine_file" value="$(arg turbine_file)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_dimensions)"/>
    <arg name="tracker" value="$(arg tracker)"/>
    <arg name="match_topic" value="turbine_matching/matcher/match_out"/>
    <arg name="turbine_publisher" value="$(arg matcher_node)"/>
    <arg name="odometry_topic" value="$(arg odometry)"/>
    <arg name="trigger_ns" value="trigger_bridge"/>
    <arg name="progress_file" value="$(arg output)/executive_progress.json"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
  </include>
  <param name="executive/gimbal/interface" value="$(arg gimbal_interface)"/>

  <include file="$(find camera_trigger)/launch/camera_trigger.launch">
    <arg name="turbine_file" value="$(arg turbine_file)"/>
    <arg name="farm_turbine_cmd" value="$(arg farm_dimensions)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="image_topic" value="$(arg image_topic)"/>
    <arg name="gimbal_pitch_topic" value="$(arg gimbal_pitch_topic)"/>
    <arg name="output_dir" value="$(arg output)/images"/>
    <arg name="trajectory_csv" value="$(arg output)/trajectory/trajectory_turbine.csv"/>
    <arg name="trajectory_frame" value="turbine"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="turbine_frame" value="$(arg turbine_frame)"/>
  </include>

  <!-- the georeference of world_frame for the images, the same one the prior is converted with -->
  <param name="image_tagger/geo_source" value="$(arg geo_source)"/>
  <param if="$(eval arg('georeference') != '' and len(arg('georeference').split()) != 4)" name="georeference_malformed"
         command="python3 -c &quot;import sys; sys.exit('drone.launch: georeference:=\&quot;$(arg georeference)\&quot; must be four numbers: LAT_DEG LON_DEG ELLIPSOIDAL_HEIGHT_M YAW_DEG')&quot;"/>
  <group if="$(eval len(arg('georeference').split()) == 4)">
    <param name="image_tagger/georeference/latitude_deg" type="double" value="$(eval arg('georeference').split()[0])"/>
    <param name="image_tagger/georeference/longitude_deg" type="double" value="$(eval arg('georeference').split()[1])"/>
    <param name="image_tagger/georeference/ellipsoidal_height_m" type="double" value="$(eval arg('georeference').split()[2])"/>
    <param name="image_tagger/georeference/yaw_deg" type="double" value="$(eval arg('georeference').split()[3])"/>
  </group>

  <!-- No georeference and no GPS fix: the launch stops with one line while roslaunch reads this
       file (after the farm's own checks), before any node starts; the images would otherwise carry
       image_tagger.yaml's example origin, kilometres off. -->
  <param if="$(eval arg('geo_source') == 'georeference' and arg('georeference') == '')" name="georeference_required"
         command="python3 -c &quot;import sys; sys.exit('drone.launch: the images need the world frame origin: georeference:=\&quot;LAT_DEG LON_DEG ELLIPSOIDAL_HEIGHT_M YAW_DEG\&quot; (the autopilot local origin), or geo_source:=fix (the autopilot NavSatFix on gps_fix_topic)')&quot;"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find turbine_bringup)/rviz/inspection.rviz"/>
  </group>
</launch>

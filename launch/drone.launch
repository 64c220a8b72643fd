<launch>
  <!-- The real inspection flight on the UAV: LiDAR driver topic -> turbine matching (one nodelet
       manager, launch/matching.launch) -> TF world -> turbine -> trajectory_gen -> the tracker;
       the trigger board on a serial port (camera_trigger's trigger_bridge) and the image tagger on
       the camera topic. The drivers (LiDAR, odometry, camera, gimbal) are started separately.
         roslaunch launch/drone.launch lidar_driver:=velodyne port:=/dev/ttyACM0 image_topic:=/camera/image_raw
         roslaunch launch/drone.launch lidar_driver:=livox_ros_driver2 ns:=red odom_topic:=/red/odometry
       (tested command lines per driver: turbine_matching/README.md "LiDAR drivers") -->
  <arg name="lidar_driver" default="auto"
       doc="point-time convention and default topic of the LiDAR driver: auto (decided from each cloud; topic /os_cloud_node/points) | velodyne (/velodyne_points) | ouster_example1 (/os1_node/points) | ouster_example2 (/os_cloud_node/points) | ouster_ros (/ouster/points) | livox_ros_driver2 (/livox/lidar, PointCloud2: xfer_format 0) (docs/CONTRACTS.md 3, 8.3)"/>
  <arg name="points" default="$(eval {'velodyne': '/velodyne_points', 'ouster_example1': '/os1_node/points', 'ouster_ros': '/ouster/points', 'livox_ros_driver2': '/livox/lidar'}.get(arg('lidar_driver'), '/os_cloud_node/points'))"
       doc="sensor_msgs/PointCloud2 topic of the LiDAR driver (default chosen by lidar_driver)"/>
  <arg name="ns" default="" doc="frame prefix of a namespaced UAV: ns:=red gives the frames red/map, red/base_link, red/turbine (topics keep their names)"/>
  <arg name="world_frame" default="$(eval arg('ns') + '/map' if arg('ns') else 'world')" doc="odometry / map frame (TF world_frame -> base_frame from the autopilot or from odom_topic)"/>
  <arg name="base_frame" default="$(eval arg('ns') + '/base_link' if arg('ns') else 'base_link')" doc="UAV body frame"/>
  <arg name="turbine_frame" default="$(eval arg('ns') + '/turbine' if arg('ns') else 'turbine')" doc="frame broadcast once the match is accepted"/>
  <arg name="odom_topic" default="" doc="nav_msgs/Odometry of the autopilot (e.g. /mavros/local_position/odom, /red/odometry): broadcast as TF world_frame -> base_frame by odometry_to_tf (covariance ignored); empty = the TF comes from the autopilot itself"/>
  <arg name="hub_height" default="45.0" doc="m, ground to hub centre"/>
  <arg name="rotor_radius" default="30.0" doc="m, hub centre to blade tip"/>
  <arg name="rotor_width" default="2.0" doc="m, thickness of the swept disc in the model"/>
  <arg name="rotor_overhang" default="4.0" doc="m, tower axis to rotor plane"/>
  <arg name="rotor_tilt_deg" default="5.0" doc="deg, upward tilt of the rotor axis"/>
  <arg name="tower_diameter_foot" default="4.0" doc="m, tower diameter at the ground"/>
  <arg name="tower_diameter_top" default="2.5" doc="m, tower diameter below the nacelle"/>
  <arg name="hub_diameter" default="3.0" doc="m, spinner sphere"/>
  <arg name="port" default="/dev/ttyACM0" doc="serial device of the trigger board (Arduino Mega 2560 USB)"/>
  <arg name="image_topic" default="/camera/image_raw" doc="camera images (sensor_msgs/Image) for the tagger"/>
  <arg name="gimbal_pitch_topic" default="/gimbal/pitch" doc="gimbal pitch (std_msgs/Float64, rad, negative = down)"/>
  <arg name="tracker_topic" default="/tracker/input_trajectory" doc="MultiDOFJointTrajectory input of the trajectory tracker"/>
  <arg name="output" default="$(env HOME)/inspection" doc="output directory: trajectory/ CSVs and images/ with their sidecars"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz"/>
  <arg name="use_sim_time" default="false" doc="true when replaying a bag with --clock (tests)"/>

  <node if="$(eval arg('odom_topic') != '')" pkg="turbine_matching" type="odometry_to_tf" name="odometry_to_tf" output="screen">
    <rosparam command="load" file="$(find turbine_matching)/config/odometry_to_tf.yaml"/>
    <remap from="~odom_in" to="$(arg odom_topic)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>

  <include file="$(dirname)/matching.launch">
    <arg name="points" value="$(arg points)"/>
    <arg name="lidar_driver" value="$(arg lidar_driver)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="turbine_frame" value="$(arg turbine_frame)"/>
    <arg name="body_frame" value="$(arg base_frame)"/>
    <arg name="hub_height" value="$(arg hub_height)"/>
    <arg name="rotor_radius" value="$(arg rotor_radius)"/>
    <arg name="rotor_width" value="$(arg rotor_width)"/>
    <arg name="rotor_overhang" value="$(arg rotor_overhang)"/>
    <arg name="rotor_tilt_deg" value="$(arg rotor_tilt_deg)"/>
    <arg name="tower_diameter_foot" value="$(arg tower_diameter_foot)"/>
    <arg name="tower_diameter_top" value="$(arg tower_diameter_top)"/>
  </include>

  <include file="$(find trajectory_gen)/launch/trajectory.launch">
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="turbine_frame" value="$(arg turbine_frame)"/>
    <arg name="output_dir" value="$(arg output)/trajectory"/>
    <arg name="tracker_topic" value="$(arg tracker_topic)"/>
  </include>

  <include file="$(find camera_trigger)/launch/camera_trigger.launch">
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

  <!-- One set of turbine dimensions for every node (after the includes: these override their
       YAML defaults; names as docs/CONTRACTS.md section 2). -->
  <group ns="trajectory_node/turbine">
    <param name="hub_height" value="$(arg hub_height)"/>
    <param name="rotor_radius" value="$(arg rotor_radius)"/>
    <param name="rotor_width" value="$(arg rotor_width)"/>
    <param name="rotor_overhang" value="$(arg rotor_overhang)"/>
    <param name="rotor_tilt_deg" value="$(arg rotor_tilt_deg)"/>
    <param name="tower_diameter_foot" value="$(arg tower_diameter_foot)"/>
    <param name="tower_diameter_top" value="$(arg tower_diameter_top)"/>
    <param name="hub_diameter" value="$(arg hub_diameter)"/>
  </group>
  <group ns="trigger_bridge/turbine">
    <param name="hub_height" value="$(arg hub_height)"/>
    <param name="rotor_radius" value="$(arg rotor_radius)"/>
    <param name="rotor_width" value="$(arg rotor_width)"/>
    <param name="rotor_overhang" value="$(arg rotor_overhang)"/>
    <param name="rotor_tilt_deg" value="$(arg rotor_tilt_deg)"/>
    <param name="tower_diameter_foot" value="$(arg tower_diameter_foot)"/>
    <param name="tower_diameter_top" value="$(arg tower_diameter_top)"/>
    <param name="hub_diameter" value="$(arg hub_diameter)"/>
  </group>
  <group ns="image_tagger/turbine">
    <param name="hub_height" value="$(arg hub_height)"/>
    <param name="rotor_radius" value="$(arg rotor_radius)"/>
    <param name="rotor_width" value="$(arg rotor_width)"/>
    <param name="rotor_overhang" value="$(arg rotor_overhang)"/>
    <param name="rotor_tilt_deg" value="$(arg rotor_tilt_deg)"/>
    <param name="hub_diameter" value="$(arg hub_diameter)"/>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find turbine_inspection)/../rviz/inspection.rviz"/>
</launch>

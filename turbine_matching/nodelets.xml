<library path="lib/libturbine_matching_nodelets">
  <class name="turbine_matching/MapBuilder" type="turbine_matching::MapBuilderNodelet" base_class_type="nodelet::Nodelet">
    <description>Stages 1-2: registers scans with the odometry TF into a bounded world-frame voxel map.</description>
  </class>
  <class name="turbine_matching/GroundFilter" type="turbine_matching::GroundFilterNodelet" base_class_type="nodelet::Nodelet">
    <description>Stage 3: removes the near-horizontal ground plane found by RANSAC.</description>
  </class>
  <class name="turbine_matching/Clusterer" type="turbine_matching::ClusterNodelet" base_class_type="nodelet::Nodelet">
    <description>Stage 4: Euclidean clustering; label = cluster id (largest first).</description>
  </class>
  <class name="turbine_matching/Matcher" type="turbine_matching::MatcherNodelet" base_class_type="nodelet::Nodelet">
    <description>Stages 5-6: 4-DoF ICP of each cluster against the turbine model, acceptance, TF world -> turbine.</description>
  </class>
  <class name="turbine_matching/Rotor" type="turbine_matching::RotorNodelet" base_class_type="nodelet::Nodelet">
    <description>Rotor speed and blade azimuth from the de-skewed scans in the accepted turbine frame: turbine_matching/RotorState.</description>
  </class>
</library>

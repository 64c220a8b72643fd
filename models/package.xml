<?xml version="1.0"?>
<package format="3">
  <name>turbine_models</name>
  <version>0.1.0</version>
  <description>
    The turbine model (folder models/): the headless Blender script that builds the tower + rotor
    disc + nacelle model, make_model.sh (Blender OBJ + turbine_matching's sample_model PCD), the
    committed defaults for the paper's turbine (pometeno_brdo.obj / .pcd / .png) and their tests.
    Found with $(find turbine_models); installed into share/turbine_models/.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>turbine_matching</exec_depend>  <!-- sample_model (make_model.sh) -->
  <exec_depend>blender</exec_depend>  <!-- make_model.sh / generate_turbine_model.py only -->
  <test_depend>turbine_matching</test_depend>  <!-- the tests run sample_model (so configured first) -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-numpy</test_depend>
</package>

#!/usr/bin/env bash
# Installs every system dependency of the stack from Debian 12's own archive (ROS 1 is packaged by
# Debian: ROS_DISTRO=Debian, everything in /usr). Idempotent: re-running it only checks.
# Run as root (or with sudo). Why each package is needed is said beside it.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo

PKGS=(
  # --- build tooling ---
  catkin                        # catkin_make / catkin CMake macros (the workspace build)
  catkin-lint                   # static checks of package.xml / CMakeLists.txt (run by the tests)
  cmake g++ make                # the C++ toolchain catkin drives
  clang-format                  # .clang-format check of the C++ sources
  pmccabe                       # C/C++ function lengths (scripts/function_lengths.py, a static check)
  libgtest-dev googletest       # gtest for the ROS-free core libraries (catkin_add_gtest)
  python3-catkin-pkg python3-rospkg python3-empy  # catkin's Python side (Debian's, not pyenv's)
  # --- ROS 1 core ---
  ros-base-dev                  # roscpp, rospy, roslaunch, rosbag, tf2 ... (the Debian ROS meta package)
  librostest-dev python3-rostest  # rostest integration tests (each starts its own roscore)
  python3-rosbag librosbag-dev  # reading and writing .bag fixtures (simulator, tests, benchmark)
  python3-roslaunch rosbash rospack-tools python3-rosunit
  libnodeletlib-dev libnodelet-dev python3-nodelet libnodeletlib-tools  # nodelet pipeline stages
  pluginlib-dev                 # nodelet plugins (pluginlib 5: class_list_macros.hpp)
  # --- messages ---
  libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libtrajectory-msgs-dev
  libvisualization-msgs-dev libdiagnostic-msgs-dev libstd-srvs-dev libtf2-msgs-dev
  python3-sensor-msgs python3-geometry-msgs python3-nav-msgs python3-trajectory-msgs
  python3-visualization-msgs python3-std-msgs python3-std-srvs python3-tf2-msgs
  python3-diagnostic-msgs
  # --- TF and PCL ---
  libtf2-ros-dev python3-tf2-ros libtf2-eigen-dev libtf2-sensor-msgs-dev libtf2-geometry-msgs-dev
  libpcl-dev                    # PCL 1.13: VoxelGrid, RANSAC, Euclidean clustering, KdTree, ICP baseline
  libpcl-ros-dev libpcl-conversions-dev  # PointCloud2 <-> pcl::PointCloud
  libeigen3-dev                 # linear algebra in every core library
  libyaml-cpp-dev               # loading scenario / config YAML in C++ tools
  # --- Python (Debian's, used by tools and tests) ---
  python3-numpy python3-yaml python3-pytest python3-matplotlib python3-scipy
  # --- camera side ---
  libopencv-dev libcv-bridge-dev python3-cv-bridge python3-opencv libimage-transport-dev
  gir1.2-gexiv2-0.10 python3-gi  # libexiv2 via GExiv2: EXIF GPS + XMP (drone-dji and our namespace) in the JPEGs
  python3-pyproj                # PROJ: world ENU <-> WGS 84 geodetic for the geotags and the farm prior
  libimage-exiftool-perl        # exiftool: the tests read the tags back with an independent reader
  # --- inspection report ---
  chromium                      # headless browser test of report.html (renders, images load, screenshot)
  # --- visualisation ---
  rviz xvfb imagemagick x11-utils  # RVIZ under a virtual X server; `import` takes screenshots
  # --- turbine model ---
  blender                       # headless model generation (models/generate_turbine_model.py)
  # --- firmware ---
  arduino-mk arduino-core-avr gcc-avr avr-libc binutils-avr  # builds the Mega 2560 sketch
  simavr                        # runs the real AVR ELF in the firmware tests
  libsimavr-dev libelf-dev pkg-config  # a small simavr harness (UART + pin 8 probe) in C
  clang libclang-rt-14-dev      # libFuzzer for the range-finder frame parser
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PKGS[@]} packages already installed"
  exit 0
fi
echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install_deps: done"

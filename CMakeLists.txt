# adaptive_guide: ROS 1 package root. The compiled parts are ROS-free C++ in cpp_controller/: the
# Cartesian impedance controller and the global planner's grid A*. Built two ways:
#  - by scikit-build-core through `pip install -e .`: the Python modules adaptive_guide.impedance
#    and adaptive_guide.grid_astar;
#  - by plain CMake (make test): the libraries, their gtest suites (ctest) and the C++ benchmark.
cmake_minimum_required(VERSION 3.16)
project(adaptive_guide VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(ADAPTIVE_GUIDE_TESTS "Build the C++ tests and benchmark" ON)
# The project's own targets (library, binding, tests, benchmark) build warning-free: every warning
# is an error. Third-party headers (Eigen, KDL, urdfdom, pybind11) are SYSTEM includes, so their
# warnings do not count. OFF only to try a newer compiler whose new warnings are not fixed yet.
option(ADAPTIVE_GUIDE_WERROR "Treat warnings in the project's own code as errors" ON)
set(ADAPTIVE_GUIDE_WARNINGS -Wall -Wextra)
if(ADAPTIVE_GUIDE_WERROR)
  list(APPEND ADAPTIVE_GUIDE_WARNINGS -Werror)
endif()
if(SKBUILD)
  set(ADAPTIVE_GUIDE_TESTS OFF)
endif()

if(ADAPTIVE_GUIDE_TESTS)
  enable_testing()  # here, so that ctest finds the tests from the build folder's top
endif()
add_subdirectory(cpp_controller)

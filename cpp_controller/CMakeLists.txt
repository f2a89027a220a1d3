# ROS-free Cartesian impedance controller: Eigen + KDL + urdfdom (Debian packages).
# Debian's packages are searched first: pinocchio's wheels ship their own urdfdom and Eigen under
# site-packages (cmeel), which must not leak into this build.
set(_debian_cmake /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake)
find_package(Eigen3 REQUIRED NO_MODULE PATHS /usr/share/eigen3/cmake NO_DEFAULT_PATH)
find_package(orocos_kdl REQUIRED PATHS ${_debian_cmake}/orocos_kdl NO_DEFAULT_PATH)
# kdl_parser's CMake config drags in ROS 2's ament through urdf/pluginlib: find it directly.
find_path(kdl_parser_INCLUDE_DIRS kdl_parser/kdl_parser.hpp REQUIRED)
find_library(kdl_parser_LIBRARIES kdl_parser REQUIRED)
find_package(urdfdom REQUIRED PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/urdfdom/cmake
             NO_DEFAULT_PATH)
find_package(urdfdom_headers REQUIRED PATHS /usr/share/urdfdom_headers/cmake NO_DEFAULT_PATH)
message(STATUS "adaptive_guide: Eigen ${Eigen3_DIR}, KDL ${orocos_kdl_DIR}, urdfdom ${urdfdom_DIR}")

add_library(adaptive_guide_controller STATIC src/cartesian_impedance_controller.cpp)
target_include_directories(adaptive_guide_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# third-party headers: SYSTEM, so that -Werror applies to our code only
target_include_directories(adaptive_guide_controller SYSTEM
  PUBLIC ${orocos_kdl_INCLUDE_DIRS} ${kdl_parser_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS}
         ${urdfdom_headers_INCLUDE_DIRS})
target_link_libraries(adaptive_guide_controller
  PUBLIC Eigen3::Eigen ${orocos_kdl_LIBRARIES} ${kdl_parser_LIBRARIES} ${urdfdom_LIBRARIES})
target_compile_options(adaptive_guide_controller PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})

# ROS-free grid A* of the global planner (no third-party dependency).
add_library(adaptive_guide_planning STATIC src/grid_astar.cpp)
target_include_directories(adaptive_guide_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(adaptive_guide_planning PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})

# LD_PRELOAD shim of the ROS graph's processes: wildcard binds go to loopback
# (src/loopback_bind.cpp says why); at build/cpp/libadaptive_guide_loopback_bind.so, where
# bringup/supervisor.py looks for it.
if(NOT SKBUILD)
  add_library(adaptive_guide_loopback_bind SHARED src/loopback_bind.cpp)
  target_link_libraries(adaptive_guide_loopback_bind PRIVATE ${CMAKE_DL_LIBS})
  target_compile_options(adaptive_guide_loopback_bind PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})
  set_target_properties(adaptive_guide_loopback_bind PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

if(SKBUILD)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  pybind11_add_module(impedance python/binding.cpp)
  target_link_libraries(impedance PRIVATE adaptive_guide_controller)
  target_compile_options(impedance PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})
  install(TARGETS impedance LIBRARY DESTINATION adaptive_guide)
  pybind11_add_module(grid_astar python/grid_astar_binding.cpp)
  target_link_libraries(grid_astar PRIVATE adaptive_guide_planning)
  target_compile_options(grid_astar PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})
  install(TARGETS grid_astar LIBRARY DESTINATION adaptive_guide)
endif()

if(ADAPTIVE_GUIDE_TESTS)
  find_package(GTest REQUIRED)
  set(_urdf ${PROJECT_SOURCE_DIR}/urdf/adaptive_guide.urdf)
  add_executable(test_controller test/test_controller.cpp)
  target_link_libraries(test_controller PRIVATE adaptive_guide_controller GTest::gtest
                        GTest::gtest_main)
  target_compile_definitions(test_controller PRIVATE ADAPTIVE_GUIDE_URDF="${_urdf}")
  target_compile_options(test_controller PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})
  include(GoogleTest)
  gtest_discover_tests(test_controller)  # one ctest test per gtest case

  add_executable(test_grid_astar test/test_grid_astar.cpp)
  target_link_libraries(test_grid_astar PRIVATE adaptive_guide_planning GTest::gtest
                        GTest::gtest_main)
  target_compile_options(test_grid_astar PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})
  gtest_discover_tests(test_grid_astar)

  add_executable(bench_update bench/bench_update.cpp)
  target_link_libraries(bench_update PRIVATE adaptive_guide_controller)
  target_compile_definitions(bench_update PRIVATE ADAPTIVE_GUIDE_URDF="${_urdf}")
  target_compile_options(bench_update PRIVATE ${ADAPTIVE_GUIDE_WARNINGS})
endif()

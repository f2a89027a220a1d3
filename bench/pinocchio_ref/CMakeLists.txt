# Reference for the controller benchmark: pinocchio (from the `pin` wheel, C++ headers and
# libraries under site-packages/cmeel.prefix) timing Jacobian + Coriolis + gravity on the same
# model and states. Built only by `make bench` (bench/bench_controller.py).
cmake_minimum_required(VERSION 3.16)
project(pinocchio_ref LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(pinocchio REQUIRED)
add_executable(pinocchio_ref pinocchio_ref.cpp)
target_link_libraries(pinocchio_ref PRIVATE pinocchio::pinocchio)
# warning-free like the project's own targets; pinocchio's headers come in as SYSTEM (imported)
target_compile_options(pinocchio_ref PRIVATE -Wall -Wextra -Werror)

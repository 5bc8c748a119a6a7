# The core library: everything the extension, swarm_bench and the tests share.
add_library(swarmnav_core STATIC
  src/obstacle.cpp
  src/geometry_checks.cpp
  src/obstacle_world.cpp
  src/neighbour_grid.cpp
  src/thread_pool.cpp
  src/world.cpp
  src/phi.cpp
  src/target_controller.cpp
  src/controller_params.cpp
  src/group_behaviour.cpp
  src/clustering.cpp
  src/obstacle_behaviour.cpp
  src/priority.cpp
  src/paper_controller.cpp
)
target_include_directories(swarmnav_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Eigen is part of the public API (Vec2); Box2D stays private: no b2 type in a public header.
target_link_libraries(swarmnav_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE box2d::box2d)

if(SWARMNAV_BUILD_BENCH)
  add_executable(swarm_bench bench/swarm_bench.cpp)
  target_link_libraries(swarm_bench PRIVATE swarmnav_core)
endif()

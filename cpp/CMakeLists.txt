# The engine in three rooms, one target each; the include paths make the layering a build rule.
#
#   swarmnav_control  cpp/src/control, headers cpp/include/swarmnav/{vec2.hpp,control/}.
#                     Eigen and nothing else: a controller sees its perception record and its
#                     memory. The world, the spatial indices and the thread pool are not on its
#                     include path, and Box2D is fenced off (below).
#   swarmnav_spatial  cpp/src/spatial: neighbour grid, obstacle index and the Box2D adapter.
#                     Box2D is PRIVATE here, linked and visible nowhere else (no b2 type in its
#                     headers; the engine and the bindings are fenced off too).
#   swarmnav_engine   cpp/src/engine: the world and its step, sensing, monitor, recorder, shapes,
#                     thread pool. Its public header is engine/world.hpp (include root cpp/src).
# swarmnav_core is what the extension, swarm_bench and the tests link: all three.

add_library(swarmnav_control STATIC
  src/control/phi.cpp
  src/control/group_behaviour.cpp
  src/control/target_controller.cpp
  src/control/controller_params.cpp
  src/control/clustering.cpp
  src/control/obstacle_behaviour.cpp
  src/control/priority.cpp
  src/control/paper_controller.cpp
  src/control/sensed_map.cpp
  src/control/escape_plan.cpp
  src/control/make_way.cpp
  src/control/ray_obstacles.cpp
  src/control/orca.cpp
  src/control/safety.cpp
  src/control/social_force.cpp
  src/control/potential_field.cpp
  src/control/bug.cpp
  src/control/registry.cpp
  src/control/orca_controller.cpp
  src/control/social_force_controller.cpp
  src/control/potential_field_controller.cpp
  src/control/bug_controller.cpp
)
target_include_directories(swarmnav_control PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmnav_control PUBLIC Eigen3::Eigen)

# Box2D's headers sit in a system include directory that every compile sees. A fence directory,
# searched first by the targets outside the spatial room, shadows each of them with a header that
# stops the build.
set(SWARMNAV_BOX2D_FENCE ${CMAKE_CURRENT_BINARY_DIR}/box2d_fence CACHE INTERNAL "")
get_target_property(_box2d_includes box2d::box2d INTERFACE_INCLUDE_DIRECTORIES)
if(NOT _box2d_includes)
  set(_box2d_includes /usr/include /usr/local/include)
endif()
foreach(_dir IN LISTS _box2d_includes)
  file(GLOB _box2d_headers RELATIVE ${_dir} ${_dir}/box2d/*.h)
  foreach(_h IN LISTS _box2d_headers)
    file(WRITE ${SWARMNAV_BOX2D_FENCE}/${_h}
      "#error \"<${_h}>: Box2D is private to cpp/src/spatial; a controller sees only its perception record and memory (docs/architecture.md)\"\n")
  endforeach()
endforeach()
target_include_directories(swarmnav_control BEFORE PRIVATE ${SWARMNAV_BOX2D_FENCE})

add_library(swarmnav_spatial STATIC
  src/spatial/neighbour_grid.cpp
  src/spatial/obstacle_world.cpp
  src/spatial/robot_bodies.cpp
)
target_include_directories(swarmnav_spatial PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(swarmnav_spatial PUBLIC swarmnav_control PRIVATE box2d::box2d)

add_library(swarmnav_engine STATIC
  src/engine/shapes.cpp
  src/engine/shape_checks.cpp
  src/engine/thread_pool.cpp
  src/engine/world.cpp
  src/engine/sensing.cpp
  src/engine/monitor.cpp
  src/engine/recorder.cpp
  src/engine/sensor_model.cpp
  src/engine/actuation.cpp
  src/engine/robot_models.cpp
)
target_include_directories(swarmnav_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(swarmnav_engine PUBLIC swarmnav_spatial swarmnav_control Threads::Threads)
target_include_directories(swarmnav_engine BEFORE PRIVATE ${SWARMNAV_BOX2D_FENCE})

add_library(swarmnav_core INTERFACE)
target_link_libraries(swarmnav_core INTERFACE swarmnav_engine)

if(SWARMNAV_BUILD_BENCH)
  add_executable(swarm_bench bench/swarm_bench.cpp)
  target_link_libraries(swarm_bench PRIVATE swarmnav_core)
endif()

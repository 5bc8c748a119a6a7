cmake_minimum_required(VERSION 3.18)
project(swarmnav LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SWARMNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SWARMNAV_BUILD_BENCH "Build the swarm_bench binary" ON)
option(SWARMNAV_BUILD_PYTHON "Build the Python extension swarmnav._core" OFF)
option(SWARMNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SWARMNAV_TSAN "Build with ThreadSanitizer (not together with SWARMNAV_SANITIZE)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(box2d 2.4 CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Bit-for-bit results across thread counts and builds: no FMA contraction, no fast-math.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
# Link-time optimisation in Release builds: the force laws, the sensing helpers and the Box2D
# adapter inline across files (3-4 % on swarm_bench's scene). The same IEEE operations either way:
# the flags above hold at link time too. The sanitizer builds (RelWithDebInfo) stay without it.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT _swarmnav_ipo LANGUAGES CXX)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ${_swarmnav_ipo})
endif()
if(SWARMNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SWARMNAV_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

add_subdirectory(cpp)

if(SWARMNAV_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

if(SWARMNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

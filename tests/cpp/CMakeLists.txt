# One GoogleTest binary over the three rooms' tests (tests/cpp/{control,spatial,engine}).
find_package(GTest CONFIG REQUIRED)
file(GLOB SWARMNAV_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/spatial/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cpp)
add_executable(swarmnav_tests ${SWARMNAV_TEST_SOURCES})
# The spatial tests compare the obstacle index with Box2D itself, so the test binary links it too.
target_link_libraries(swarmnav_tests PRIVATE swarmnav_core box2d::box2d GTest::gtest_main)
target_include_directories(swarmnav_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
include(GoogleTest)
gtest_discover_tests(swarmnav_tests DISCOVERY_TIMEOUT 60)

# safewalk::service — the DDS node (ServerApp) and safewalk-server.
# Needs the planner implementation (safewalk_planner); the obstacle map
# loader (safewalk_obstacles) is optional: without it a map is refused.
if(NOT TARGET safewalk_planner)
  message(STATUS "safewalk-server: skipped (no safewalk_planner target yet)")
  return()
endif()

add_library(safewalk_service STATIC src/server_app.cpp)
add_library(safewalk::service ALIAS safewalk_service)
target_include_directories(safewalk_service PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_service PUBLIC safewalk::planner safewalk::client)
target_compile_definitions(safewalk_service PRIVATE
  SAFEWALK_DEFAULT_SERVER_CONFIG="${SAFEWALK_SOURCE_CONFIG_DIR}/server.yaml")

set(_obstacles_header ${CMAKE_SOURCE_DIR}/server/obstacles/include/safewalk/obstacles/obstacle_map.hpp)
if(TARGET safewalk_obstacles AND EXISTS ${_obstacles_header})
  target_link_libraries(safewalk_service PRIVATE safewalk_obstacles)
  target_compile_definitions(safewalk_service PRIVATE SAFEWALK_SERVICE_WITH_OBSTACLES=1
    SAFEWALK_SERVICE_OBSTACLES_HEADER="safewalk/obstacles/obstacle_map.hpp")
else()
  target_compile_definitions(safewalk_service PRIVATE SAFEWALK_SERVICE_WITH_OBSTACLES=0)
endif()

add_executable(safewalk-server src/main.cpp)
target_link_libraries(safewalk-server PRIVATE safewalk::service CLI11::CLI11 Threads::Threads)

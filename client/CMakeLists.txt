# safewalk::client — typed DDS publishers/subscribers of the safewalk topics
# with the project's QoS, wire <-> planner conversions, JSON of the wire
# types; and safewalk-listen.
add_library(safewalk_client STATIC
  src/node.cpp
  src/convert.cpp
  src/json.cpp
  src/robot.cpp)
add_library(safewalk::client ALIAS safewalk_client)
set_target_properties(safewalk_client PROPERTIES EXPORT_NAME client)
# The planner's types.hpp and step_end.hpp are header-only (the client does
# not link the planner): convert.hpp's conversions and robot.hpp's helpers
# use its types and its step-end rule, so they are part of the client's
# public headers and installed with them.
set(SAFEWALK_PLANNER_TYPES_HEADER
  ${PROJECT_SOURCE_DIR}/server/planner/include/safewalk/planner/types.hpp
  ${PROJECT_SOURCE_DIR}/server/planner/include/safewalk/planner/step_end.hpp)
target_include_directories(safewalk_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/server/planner/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The default QoS file is the data directory's qos.xml (safewalk::paths).
target_link_libraries(safewalk_client PUBLIC
  safewalk::idl safewalk::paths Eigen3::Eigen nlohmann_json::nlohmann_json)

add_executable(safewalk-listen src/listen_main.cpp)
target_link_libraries(safewalk-listen PRIVATE safewalk::client safewalk::cli)

add_executable(safewalk-bridge src/bridge_main.cpp)
target_link_libraries(safewalk-bridge PRIVATE safewalk::client safewalk::cli)

if(SAFEWALK_INSTALL)
  install(TARGETS safewalk_client EXPORT safewalkTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(TARGETS safewalk-listen safewalk-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${SAFEWALK_PLANNER_TYPES_HEADER} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/safewalk/planner)
endif()

# safewalk-ros2-bridge and the ROS 2 message library (docs/ros2.md).
add_subdirectory(ros2_bridge)

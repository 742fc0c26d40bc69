# safewalk-ros2-bridge — the safewalk topics seen from ROS 2 on Fast DDS
# alone (docs/ros2.md): the ROS 2 message library (idl/ros2/), the bridge
# library (messages + Bridge, used by the tests) and the executable.
add_subdirectory(${PROJECT_SOURCE_DIR}/idl/ros2 ${PROJECT_BINARY_DIR}/idl/ros2)

add_library(safewalk_ros2_bridge STATIC
  src/messages.cpp
  src/bridge.cpp)
add_library(safewalk::ros2_bridge ALIAS safewalk_ros2_bridge)
target_include_directories(safewalk_ros2_bridge PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_ros2_bridge PUBLIC safewalk::client safewalk::ros2_msgs)

add_executable(safewalk-ros2-bridge src/main.cpp)
# planner/config.hpp (header only, for the robot's default foot size) includes
# the solver's options header.
target_include_directories(safewalk-ros2-bridge PRIVATE ${PROJECT_SOURCE_DIR}/server/solver/include)
target_link_libraries(safewalk-ros2-bridge PRIVATE safewalk::ros2_bridge safewalk::cli)

if(SAFEWALK_INSTALL)
  install(TARGETS safewalk-ros2-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# safewalk-ros2-bridge: the ROS 2 types on the wire, the messages made from
# plans, and the bridge between a "ROS 2 node" (a participant built from the
# ROS 2 message types alone) and the real safewalk-server.

# Byte-level CDR of the ROS 2 types and their names (no DDS traffic).
safewalk_add_test(test_ros2_cdr
  SOURCES test_cdr.cpp
  LIBS safewalk::ros2_msgs
  LABELS ros2)

# The messages made from plans, crowds and goal poses (no DDS traffic).
safewalk_add_test(test_ros2_messages
  SOURCES test_messages.cpp
  LIBS safewalk::ros2_bridge
  LABELS ros2)
target_include_directories(test_ros2_messages PRIVATE ${PROJECT_SOURCE_DIR}/tests/dds)

# safewalk-ros2-bridge and safewalk-server as processes on a private domain.
safewalk_add_test(test_ros2_bridge
  SOURCES test_bridge.cpp
  LIBS safewalk::ros2_msgs safewalk::client safewalk::version
  LABELS ros2 dds)
target_include_directories(test_ros2_bridge PRIVATE ${PROJECT_SOURCE_DIR}/tests/dds)
target_compile_definitions(test_ros2_bridge PRIVATE
  SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>"
  SAFEWALK_ROS2_BRIDGE_BIN="$<TARGET_FILE:safewalk-ros2-bridge>"
  SAFEWALK_SIM_BIN="$<TARGET_FILE:safewalk-sim>")
add_dependencies(test_ros2_bridge safewalk-server safewalk-ros2-bridge safewalk-sim)
# The Fast DDS discovery server (Debian package fastdds-tools, in scripts/bootstrap).
find_program(FAST_DISCOVERY_SERVER fast-discovery-server REQUIRED)
target_compile_definitions(test_ros2_bridge PRIVATE FAST_DISCOVERY_SERVER_BIN="${FAST_DISCOVERY_SERVER}")

# DDS Security end to end (docs/security.md). The credentials are made once
# per build by scripts/security-setup (rerun when the script changes): two
# robot ids, and a second deployment with a CA of its own.
set(_security_dir ${CMAKE_CURRENT_BINARY_DIR}/credentials)
set(_security_other_dir ${CMAKE_CURRENT_BINARY_DIR}/credentials-other-ca)
set(_security_setup ${PROJECT_SOURCE_DIR}/scripts/security-setup)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/credentials.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_security_dir} ${_security_other_dir}
  COMMAND ${_security_setup} ${_security_dir} --robot-id a --robot-id b > /dev/null
  COMMAND ${_security_setup} ${_security_other_dir} --robot-id a > /dev/null
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/credentials.stamp
  DEPENDS ${_security_setup}
  COMMENT "scripts/security-setup: test credentials")
add_custom_target(test_security_credentials DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/credentials.stamp)

safewalk_add_test(test_security_dds
  SOURCES test_security.cpp
  LIBS safewalk::client
  LABELS dds)
target_compile_definitions(test_security_dds PRIVATE
  SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>"
  SAFEWALK_SIM_BIN="$<TARGET_FILE:safewalk-sim>"
  SAFEWALK_LISTEN_BIN="$<TARGET_FILE:safewalk-listen>"
  SAFEWALK_BRIDGE_BIN="$<TARGET_FILE:safewalk-bridge>"
  SAFEWALK_SECURITY_DIR="${_security_dir}"
  SAFEWALK_SECURITY_OTHER_DIR="${_security_other_dir}")
add_dependencies(test_security_dds safewalk-server safewalk-sim safewalk-listen safewalk-bridge
  test_security_credentials)

# safewalk-ros2-bridge --security: its safewalk side with the ros2-bridge-a
# identity, its ROS 2 side seen by a plain "ROS 2 node" (tests/ros2).
safewalk_add_test(test_security_ros2_bridge
  SOURCES test_security_ros2_bridge.cpp
  LIBS safewalk::ros2_msgs safewalk::client
  LABELS dds ros2)
target_compile_definitions(test_security_ros2_bridge PRIVATE
  SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>"
  SAFEWALK_ROS2_BRIDGE_BIN="$<TARGET_FILE:safewalk-ros2-bridge>"
  SAFEWALK_SECURITY_DIR="${_security_dir}")
add_dependencies(test_security_ros2_bridge safewalk-server safewalk-ros2-bridge test_security_credentials)

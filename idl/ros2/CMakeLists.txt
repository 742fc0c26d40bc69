# safewalk::ros2_msgs — the ROS 2 messages the bridge speaks, written as IDL
# the way rosidl generates it from their .msg definitions (Humble and Jazzy
# give the same layouts; docs/ros2.md), compiled by `fastddsgen -typeros2`
# into one small static library. The type names are those rmw_fastrtps
# registers ("geometry_msgs::msg::dds_::PoseStamped_"), the C++ classes are
# geometry_msgs::msg::PoseStamped etc., headers "geometry_msgs/msg/PoseStamped.h"
# and "geometry_msgs/msg/PoseStampedPubSubTypes.h".
# Unlike rosidl's, every file has an include guard: fastddsgen's preprocessor
# would define a type twice where it is included twice (Path includes Header
# itself and through PoseStamped).
# Generated files live in the build tree only; never commit them.
set(ROS2_IDL_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(ROS2_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Every message of the library (pkg/msg/Name.idl).
set(ROS2_MESSAGES
  builtin_interfaces/msg/Time.idl
  builtin_interfaces/msg/Duration.idl
  std_msgs/msg/Header.idl
  std_msgs/msg/ColorRGBA.idl
  geometry_msgs/msg/Point.idl
  geometry_msgs/msg/Quaternion.idl
  geometry_msgs/msg/Pose.idl
  geometry_msgs/msg/PoseStamped.idl
  geometry_msgs/msg/Vector3.idl
  geometry_msgs/msg/Transform.idl
  geometry_msgs/msg/TransformStamped.idl
  nav_msgs/msg/Path.idl
  sensor_msgs/msg/CompressedImage.idl
  visualization_msgs/msg/UVCoordinate.idl
  visualization_msgs/msg/MeshFile.idl
  visualization_msgs/msg/Marker.idl
  visualization_msgs/msg/MarkerArray.idl
  diagnostic_msgs/msg/KeyValue.idl
  diagnostic_msgs/msg/DiagnosticStatus.idl
  diagnostic_msgs/msg/DiagnosticArray.idl
  tf2_msgs/msg/TFMessage.idl)
# The messages that include all the others (one fastddsgen run each).
set(ROS2_TOPS
  nav_msgs/msg/Path.idl
  visualization_msgs/msg/MarkerArray.idl
  diagnostic_msgs/msg/DiagnosticArray.idl
  tf2_msgs/msg/TFMessage.idl)

set(ROS2_IDL_FILES)
set(ROS2_GEN_FILES)
foreach(msg IN LISTS ROS2_MESSAGES)
  get_filename_component(name ${msg} NAME_WE)
  get_filename_component(dir ${msg} DIRECTORY)
  list(APPEND ROS2_IDL_FILES ${ROS2_IDL_ROOT}/${msg})
  foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
    list(APPEND ROS2_GEN_FILES ${ROS2_GEN_DIR}/${dir}/${name}${suffix})
  endforeach()
endforeach()

add_custom_command(
  OUTPUT ${ROS2_GEN_FILES}
  COMMAND ${CMAKE_COMMAND}
          -DFASTDDSGEN=${FASTDDSGEN} -DIDL_ROOT=${ROS2_IDL_ROOT} -DOUT_DIR=${ROS2_GEN_DIR}
          "-DTOPS=${ROS2_TOPS}" "-DMESSAGES=${ROS2_MESSAGES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/generate.cmake
  DEPENDS ${ROS2_IDL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/generate.cmake
  COMMENT "fastddsgen -typeros2: generating C++ from idl/ros2/"
  VERBATIM)

add_library(safewalk_ros2_msgs STATIC ${ROS2_GEN_FILES})
add_library(safewalk::ros2_msgs ALIAS safewalk_ros2_msgs)
target_include_directories(safewalk_ros2_msgs SYSTEM PUBLIC $<BUILD_INTERFACE:${ROS2_GEN_DIR}>)
target_link_libraries(safewalk_ros2_msgs PUBLIC fastcdr fastrtps)
# Generated code is not ours to warn about.
target_compile_options(safewalk_ros2_msgs PRIVATE -w)

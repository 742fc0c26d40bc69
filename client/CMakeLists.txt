# safewalk::client — typed DDS publishers/subscribers of the safewalk topics
# with the project's QoS, wire <-> planner conversions, JSON of the wire
# types; and safewalk-listen.
add_library(safewalk_client STATIC
  src/node.cpp
  src/convert.cpp
  src/json.cpp)
add_library(safewalk::client ALIAS safewalk_client)
target_include_directories(safewalk_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  # planner/types.hpp is header-only: the client does not link the planner.
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/server/planner/include>)
target_link_libraries(safewalk_client PUBLIC
  safewalk::idl Eigen3::Eigen nlohmann_json::nlohmann_json)
# Last resort of resolve_qos_file(): the source tree's config/qos.xml.
target_compile_definitions(safewalk_client PRIVATE
  SAFEWALK_DEFAULT_QOS_FILE="${SAFEWALK_SOURCE_CONFIG_DIR}/qos.xml")

add_executable(safewalk-listen src/listen_main.cpp)
target_link_libraries(safewalk-listen PRIVATE safewalk::client safewalk::cli)

add_executable(safewalk-bridge src/bridge_main.cpp)
target_link_libraries(safewalk-bridge PRIVATE safewalk::client safewalk::cli)

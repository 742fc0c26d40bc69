# DDS loopback integration tests. Every test process claims a private domain
# id with an flock (tests/support/private_domain.hpp), so parallel ctest runs
# and people on the default domain do not hear each other.

# (a) client library round trips, QoS, conversions, JSON.
safewalk_add_test(test_dds_client
  SOURCES test_client.cpp
  LIBS safewalk::client
  LABELS dds)

# JSON: from_json inverts to_json for every wire type, and refuses bad input
# naming the field (no DDS entity).
safewalk_add_test(test_dds_json
  SOURCES test_json.cpp
  LIBS safewalk::client
  LABELS dds)

# (b)-(d) the real safewalk-server as a separate process.
safewalk_add_test(test_dds_server
  SOURCES test_server.cpp
  LIBS safewalk::client safewalk::version
  LABELS dds)
target_compile_definitions(test_dds_server PRIVATE
  SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>"
  SAFEWALK_LISTEN_BIN="$<TARGET_FILE:safewalk-listen>")
add_dependencies(test_dds_server safewalk-server safewalk-listen)

# (optional) Cyclone DDS reads Fast DDS plans from the IDL alone.
find_package(CycloneDDS QUIET)
option(SAFEWALK_WITH_CYCLONE_INTEROP "Cross-vendor test: a Cyclone DDS subscriber reads Fast DDS plans"
  ${CycloneDDS_FOUND})
if(SAFEWALK_WITH_CYCLONE_INTEROP)
  if(NOT CycloneDDS_FOUND)
    message(FATAL_ERROR "SAFEWALK_WITH_CYCLONE_INTEROP needs Cyclone DDS: apt-get install cyclonedds-dev cyclonedds-tools")
  endif()
  add_subdirectory(cyclone)
endif()

# The client's robot helpers (robot.hpp), no DDS: against the simulator's
# states and the planner in process.
safewalk_add_test(test_client_robot
  SOURCES test_client_robot.cpp
  LIBS safewalk::client safewalk::sim
  LABELS client)

# Writer::write_when_matched: a goal nobody hears fails loudly, unwritten.
safewalk_add_test(test_dds_goal
  SOURCES test_goal.cpp
  LIBS safewalk::client
  LABELS dds)

# safewalk-bridge: JSON lines in, plans and error lines out, with the real
# safewalk-server.
safewalk_add_test(test_dds_bridge
  SOURCES test_bridge.cpp
  LIBS safewalk::client
  LABELS dds)
target_compile_definitions(test_dds_bridge PRIVATE
  SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>"
  SAFEWALK_BRIDGE_BIN="$<TARGET_FILE:safewalk-bridge>")
add_dependencies(test_dds_bridge safewalk-server safewalk-bridge)

# examples/json/walk.py through safewalk-bridge walks the demo like safewalk-sim.
if(TARGET safewalk-sim)
  safewalk_add_test(test_dds_json_walk
    SOURCES test_json_walk.cpp
    LIBS safewalk::client
    LABELS dds slow)
  target_compile_definitions(test_dds_json_walk PRIVATE
    SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>"
    SAFEWALK_SIM_BIN="$<TARGET_FILE:safewalk-sim>"
    SAFEWALK_BIN_DIR="$<TARGET_FILE_DIR:safewalk-bridge>"
    SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")
  add_dependencies(test_dds_json_walk safewalk-server safewalk-sim safewalk-bridge)
endif()

# Liveness of the simulated robot when the planning service dies or comes
# back: safewalk-server killed (SIGKILL) and restarted under a realtime
# safewalk-sim, real processes on private domains. LABELS dds slow.
if(TARGET safewalk-sim AND TARGET safewalk-server)
  safewalk_add_test(test_liveness_server_loss
    SOURCES test_liveness.cpp
    LIBS safewalk::sim nlohmann_json::nlohmann_json
    LABELS dds slow)
  target_include_directories(test_liveness_server_loss PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
  target_compile_definitions(test_liveness_server_loss PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
    SAFEWALK_SIM_EXE="$<TARGET_FILE:safewalk-sim>"
    SAFEWALK_SERVER_EXE="$<TARGET_FILE:safewalk-server>")
  add_dependencies(test_liveness_server_loss safewalk-sim safewalk-server safewalk_maps)
endif()

# The planner's stopping continuations followed open loop and checked with
# the simulator's constraint checks. LABELS planner.
safewalk_add_test(test_liveness_continuation
  SOURCES test_continuation.cpp
  LIBS safewalk::sim safewalk::planner
  LABELS planner)

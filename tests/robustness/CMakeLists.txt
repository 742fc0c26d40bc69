# The server under stale data, floods, second writers and silent robots:
# real safewalk-server processes on private domains.
safewalk_add_test(test_robustness_sessions
  SOURCES test_sessions.cpp
  LIBS safewalk::client
  LABELS dds)
safewalk_add_test(test_robustness_flood
  SOURCES test_flood.cpp
  LIBS safewalk::client
  LABELS dds slow)
foreach(t test_robustness_sessions test_robustness_flood)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/dds)
  target_compile_definitions(${t} PRIVATE SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>")
  add_dependencies(${t} safewalk-server)
endforeach()

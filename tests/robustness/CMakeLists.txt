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

# Scenarios cut at a line end, and the server's single hash of a pinned map
# (no DDS traffic).
safewalk_add_test(test_robustness_files
  SOURCES test_files.cpp
  LIBS safewalk::sim safewalk::service
  LABELS config)
add_dependencies(test_robustness_files safewalk_maps)

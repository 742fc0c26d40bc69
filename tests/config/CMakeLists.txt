# Tests of the configuration reader (safewalk::yaml) and of the files it reads:
# server.yaml (load_config and the executables' one-line refusal).
safewalk_add_test(test_config_reader SOURCES test_reader.cpp LIBS safewalk::yaml LABELS config)

safewalk_add_test(test_config_server SOURCES test_server_config.cpp LIBS safewalk::planner safewalk::version LABELS config)
if(TARGET safewalk-server)
  target_compile_definitions(test_config_server PRIVATE SAFEWALK_SERVER_EXE="$<TARGET_FILE:safewalk-server>")
  add_dependencies(test_config_server safewalk-server)
endif()
if(TARGET safewalk-eval)
  target_compile_definitions(test_config_server PRIVATE SAFEWALK_EVAL_EXE="$<TARGET_FILE:safewalk-eval>")
  add_dependencies(test_config_server safewalk-eval)
endif()
if(TARGET safewalk-sim)
  target_compile_definitions(test_config_server PRIVATE SAFEWALK_SIM_EXE="$<TARGET_FILE:safewalk-sim>")
  add_dependencies(test_config_server safewalk-sim)
endif()
add_dependencies(test_config_server safewalk_maps)  # the pinned-map case reads a shipped map
# The Safe SQP keys (parsed, validated, printed; not yet used by the period).
safewalk_add_test(test_config_safe_sqp SOURCES test_safe_sqp_config.cpp LIBS safewalk::planner LABELS config)

# tests of safewalk::sim (world, scenarios, run logs, evaluator, DDS loop).
safewalk_add_test(test_sim_world
  SOURCES test_plant.cpp test_constraints.cpp test_crowd.cpp test_scenario.cpp test_world.cpp
          test_runlog_checker.cpp test_world_obstacles.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_world PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")
add_dependencies(test_sim_world safewalk_maps)  # the shipped scenarios' maps

if(TARGET safewalk-eval)
  safewalk_add_test(test_sim_planner
    SOURCES test_acceptance.cpp test_eval.cpp
    LIBS safewalk::sim nlohmann_json::nlohmann_json
    LABELS sim)
  target_compile_definitions(test_sim_planner PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
    SAFEWALK_EVAL_EXE="$<TARGET_FILE:safewalk-eval>")
  add_dependencies(test_sim_planner safewalk-eval safewalk_maps)
endif()

if(TARGET safewalk-sim AND TARGET safewalk-server)
  safewalk_add_test(test_sim_dds
    SOURCES test_dds_loop.cpp
    LIBS safewalk::sim nlohmann_json::nlohmann_json
    LABELS dds)
  target_compile_definitions(test_sim_dds PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
    SAFEWALK_SIM_EXE="$<TARGET_FILE:safewalk-sim>"
    SAFEWALK_SERVER_EXE="$<TARGET_FILE:safewalk-server>")
  add_dependencies(test_sim_dds safewalk-sim safewalk-server safewalk_maps)
endif()

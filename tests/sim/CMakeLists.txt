# tests of safewalk::sim. Quick unit tests (world with scripted drivers, run
# logs, events, serialization, evaluation summaries): LABELS sim. Closed-loop
# runs with the real planner (whole scenarios, evaluations): LABELS sim slow.
# The DDS loop (server and simulator processes): LABELS dds slow.
safewalk_add_test(test_sim_units
  SOURCES test_plant.cpp test_constraints.cpp test_crowd.cpp test_scenario.cpp test_world.cpp
          test_runlog_checker.cpp test_world_obstacles.cpp test_events.cpp test_results_io.cpp
          test_export_csv.cpp test_intervals.cpp test_progress_metrics.cpp test_eval_compare.cpp
          test_results_py.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_units PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")
target_include_directories(test_sim_units PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
add_dependencies(test_sim_units safewalk_maps)  # the shipped scenarios' maps

# The simulator, the run log and the followed plans with variable tau and rotated feet.
safewalk_add_test(test_sim_variable_timing
  SOURCES test_variable_timing.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim)

# scripts/check_runlog.py on version 3 logs (rotated feet, the lines' tau).
safewalk_add_test(test_sim_runlog_checker_timing
  SOURCES test_runlog_checker_timing.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_runlog_checker_timing PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")

# The configurations and scenarios of the Safe SQP experiments (tables 8.7-8.9).
safewalk_add_test(test_sim_sqp_configs
  SOURCES test_sqp_configs.cpp
  LIBS safewalk::sim
  LABELS config)

# The sensor model of perception.hpp (noise, misses, latency, occlusion, coverage).
safewalk_add_test(test_sim_perception
  SOURCES test_perception.cpp
  LIBS safewalk::sim
  LABELS sim)

# The crowd models against their equations (docs/crowds.md).
safewalk_add_test(test_sim_crowd_models
  SOURCES test_crowd_models.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_crowd_models PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")

# safewalk-eval's flag checks (no crowd runs but one of 0.5 s).
safewalk_add_test(test_sim_eval_cli
  SOURCES test_eval_cli.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_eval_cli PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
  SAFEWALK_EVAL_EXE="$<TARGET_FILE:safewalk-eval>")
add_dependencies(test_sim_eval_cli safewalk-eval)

# scripts/plot_run.py's figures against a short closed-loop walk with the
# real planner (tests/sim/test_plot_run.py; about 20 s of CPU, animations).
safewalk_add_test(test_sim_plot
  SOURCES test_plot_run.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim slow)
target_compile_definitions(test_sim_plot PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")

# safewalk-eval --no-continuation: the same runs, less solver work.
safewalk_add_test(test_sim_eval_continuation
  SOURCES test_eval_continuation.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_eval_continuation PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
  SAFEWALK_EVAL_EXE="$<TARGET_FILE:safewalk-eval>")
add_dependencies(test_sim_eval_continuation safewalk-eval)

safewalk_add_test(test_sim_closed_loop
  SOURCES test_acceptance.cpp test_eval.cpp test_perception_eval.cpp test_eval_progress.cpp
  LIBS safewalk::sim nlohmann_json::nlohmann_json
  LABELS sim slow)
target_compile_definitions(test_sim_closed_loop PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
  SAFEWALK_EVAL_EXE="$<TARGET_FILE:safewalk-eval>")
add_dependencies(test_sim_closed_loop safewalk-eval safewalk_maps)

if(TARGET safewalk-sim AND TARGET safewalk-server)
  safewalk_add_test(test_sim_dds
    SOURCES test_dds_loop.cpp
    LIBS safewalk::sim nlohmann_json::nlohmann_json
    LABELS dds slow)
  target_compile_definitions(test_sim_dds PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}"
    SAFEWALK_SIM_EXE="$<TARGET_FILE:safewalk-sim>"
    SAFEWALK_SERVER_EXE="$<TARGET_FILE:safewalk-server>")
  add_dependencies(test_sim_dds safewalk-sim safewalk-server safewalk_maps)
endif()

# scripts/plot_sqp.py (figures 8.2-8.7) against synthetic version-3 run logs
# (tests/sim/test_plot_sqp.py; no planner run).
safewalk_add_test(test_sim_plot_sqp
  SOURCES test_plot_sqp.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS sim)
target_compile_definitions(test_sim_plot_sqp PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")

# scripts/reproduce_sqp.sh --check end to end (figures 8.2-8.7 over DDS on a
# private domain, evaluations, docs/results_sqp.md into a scratch folder).
# Skipped while the configuration reader refuses variable step timing.
if(TARGET safewalk-sim AND TARGET safewalk-server)
  safewalk_add_test(test_sim_reproduce_sqp
    SOURCES test_reproduce_sqp.cpp
    LIBS nlohmann_json::nlohmann_json
    LABELS sim slow dds)
  target_compile_definitions(test_sim_reproduce_sqp PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")
  add_dependencies(test_sim_reproduce_sqp safewalk-eval safewalk-sim safewalk-server)
endif()

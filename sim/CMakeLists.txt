# safewalk::sim — simulated robot + crowd world, scenarios, run logs, the
# batch evaluation; safewalk-eval (batch, in process) and safewalk-sim (over
# DDS, built with the DDS client: SAFEWALK_WITH_DDS).

add_library(safewalk_sim
  src/plant.cpp
  src/constraints.cpp
  src/crowd.cpp
  src/perception.cpp
  src/crowd_model.cpp
  src/crowd_model_social_force.cpp
  src/crowd_model_orca.cpp
  src/crowd_model_json.cpp
  src/scenario.cpp
  src/run_result.cpp
  src/result_json.cpp
  src/events.cpp
  src/reply_check.cpp
  src/world_run.cpp
  src/world.cpp
  src/run_log.cpp
  src/in_process_driver.cpp
  src/last_plan.cpp
  src/evaluation.cpp
  src/eval_io.cpp
  src/eval_compare.cpp
  src/intervals.cpp
  src/progress_metrics.cpp)
add_library(safewalk::sim ALIAS safewalk_sim)
target_include_directories(safewalk_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_sim
  PUBLIC Eigen3::Eigen safewalk::obstacles safewalk::planner
  PRIVATE safewalk::yaml safewalk::paths nlohmann_json::nlohmann_json Threads::Threads)

# The interpreter of scripts/*.py in tests: Debian's (a pyenv python3 on PATH
# may not see python3-matplotlib); the checker itself needs the stdlib only.
find_program(SAFEWALK_SIM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SAFEWALK_SIM_PYTHON)
  find_program(SAFEWALK_SIM_PYTHON NAMES python3 REQUIRED)
endif()

add_executable(safewalk-eval apps/eval_main.cpp)
target_link_libraries(safewalk-eval PRIVATE safewalk::sim safewalk::cli)

if(SAFEWALK_WITH_DDS)
  add_executable(safewalk-sim apps/sim_main.cpp apps/dds_driver.cpp)
  target_link_libraries(safewalk-sim PRIVATE safewalk::sim safewalk::client safewalk::cli)
endif()

if(SAFEWALK_INSTALL)
  install(TARGETS safewalk-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(SAFEWALK_WITH_DDS)
    install(TARGETS safewalk-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()

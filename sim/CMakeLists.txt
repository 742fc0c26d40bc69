# safewalk::sim — simulated robot + crowd world, scenarios, run logs;
# safewalk-eval (batch, in process) and safewalk-sim (over DDS).
#
# The world itself needs only the planner's header-only types and the
# obstacle library (static maps: wall contact, the map's footprint); the in-process
# driver, the evaluator and the executables need the planner library, and
# safewalk-sim the DDS client library. Those parts are built when the targets
# exist (they land one at a time).

add_library(safewalk_sim
  src/plant.cpp
  src/constraints.cpp
  src/crowd.cpp
  src/scenario.cpp
  src/stats.cpp
  src/world.cpp
  src/run_log.cpp)
add_library(safewalk::sim ALIAS safewalk_sim)
target_include_directories(safewalk_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_sim
  PUBLIC Eigen3::Eigen safewalk::obstacles
  PRIVATE safewalk::yaml nlohmann_json::nlohmann_json)
target_compile_definitions(safewalk_sim PUBLIC
  SAFEWALK_CONFIG_DIR="${SAFEWALK_SOURCE_CONFIG_DIR}")

# The interpreter of scripts/*.py in tests: Debian's (a pyenv python3 on PATH
# may not see python3-matplotlib); the checker itself needs the stdlib only.
find_program(SAFEWALK_SIM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SAFEWALK_SIM_PYTHON)
  find_program(SAFEWALK_SIM_PYTHON NAMES python3 REQUIRED)
endif()

if(TARGET safewalk_planner)
  target_sources(safewalk_sim PRIVATE src/in_process_driver.cpp src/evaluation.cpp)
  target_link_libraries(safewalk_sim PUBLIC safewalk::planner PRIVATE Threads::Threads)
  target_compile_definitions(safewalk_sim PUBLIC SAFEWALK_SIM_WITH_PLANNER=1)

  add_executable(safewalk-eval apps/eval_main.cpp)
  target_link_libraries(safewalk-eval PRIVATE safewalk::sim CLI11::CLI11)
else()
  # Planner not landed yet: its public headers only (types.hpp is header-only).
  target_include_directories(safewalk_sim PUBLIC
    ${PROJECT_SOURCE_DIR}/server/planner/include
    ${PROJECT_SOURCE_DIR}/server/solver/include)
  message(STATUS "safewalk_sim: safewalk_planner not found, building the world only")
endif()

if(TARGET safewalk_planner AND TARGET safewalk_client)
  add_executable(safewalk-sim apps/sim_main.cpp apps/dds_driver.cpp)
  target_link_libraries(safewalk-sim PRIVATE safewalk::sim safewalk::client CLI11::CLI11)
elseif(SAFEWALK_WITH_DDS)
  message(STATUS "safewalk-sim: needs safewalk_planner and safewalk_client, not built yet")
endif()

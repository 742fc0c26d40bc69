# safewalk::planner — the walking MPC (model, problem builder, strategies,
# receding horizon). No DDS in here.
add_library(safewalk_planner
  src/config.cpp
  src/model.cpp
  src/timing_model.cpp
  src/safe_rows.cpp
  src/problem.cpp
  src/sqp_problem.cpp
  src/sqp.cpp
  src/line_search_sqp.cpp
  src/crowd_prediction.cpp
  src/warm_start.cpp
  src/static_obstacles.cpp
  src/plan_output.cpp
  src/strategies.cpp
  src/planner.cpp
  src/stats.cpp)
add_library(safewalk::planner ALIAS safewalk_planner)
target_include_directories(safewalk_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(safewalk_planner PUBLIC safewalk::solver safewalk::obstacles Eigen3::Eigen PRIVATE safewalk::yaml)

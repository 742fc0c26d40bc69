add_executable(safewalk-bench-planner bench_planner.cpp)
target_link_libraries(safewalk-bench-planner PRIVATE safewalk::planner benchmark::benchmark)
target_compile_definitions(safewalk-bench-planner PRIVATE SAFEWALK_SOURCE_CONFIG_DIR="${SAFEWALK_SOURCE_CONFIG_DIR}"
  SAFEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# closed_loop.hpp (tests/planner) and the planner's private headers it uses
target_include_directories(safewalk-bench-planner PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner
  ${PROJECT_SOURCE_DIR}/server/planner/src)

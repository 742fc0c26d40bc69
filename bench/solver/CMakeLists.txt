# safewalk-bench-solver: Google Benchmark on walking-MPC-shaped problems,
# LexLsSolver cold / warm-started vs Ipopt (not a timed test).
if(NOT SAFEWALK_WITH_IPOPT)
  message(STATUS "safewalk-bench-solver needs SAFEWALK_WITH_IPOPT (its reference): skipped")
  return()
endif()
set(_support ${PROJECT_SOURCE_DIR}/tests/solver/support)
add_executable(safewalk-bench-solver bench_solver.cpp ${_support}/walking_mpc.cpp ${_support}/ipopt_cascade.cpp)
target_include_directories(safewalk-bench-solver PRIVATE ${PROJECT_SOURCE_DIR}/tests/solver)
target_link_libraries(safewalk-bench-solver PRIVATE safewalk::solver PkgConfig::IPOPT benchmark::benchmark)

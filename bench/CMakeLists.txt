# Google Benchmark programs (not tests): safewalk-bench-<component>.
add_subdirectory(solver)
add_subdirectory(obstacles)
add_subdirectory(planner)
add_subdirectory(dds)

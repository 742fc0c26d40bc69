# safewalk-bench-obstacles: one period's obstacle work vs the naive FCL loop.
add_executable(safewalk-bench-obstacles bench_obstacles.cpp)
target_link_libraries(safewalk-bench-obstacles PRIVATE safewalk::obstacles benchmark::benchmark)
add_dependencies(safewalk-bench-obstacles safewalk_maps)

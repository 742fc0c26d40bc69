add_executable(safewalk-bench-sim bench_crowd_models.cpp)
target_link_libraries(safewalk-bench-sim PRIVATE safewalk::sim benchmark::benchmark)

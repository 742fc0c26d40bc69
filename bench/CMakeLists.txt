# Google Benchmark programs (not tests): safewalk-bench-<component>.
add_subdirectory(solver)
add_subdirectory(obstacles)
add_subdirectory(planner)
add_subdirectory(sim)  # crowd models
if(SAFEWALK_WITH_DDS)
  add_subdirectory(dds)
endif()

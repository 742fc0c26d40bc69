# Dependencies point one way: service -> planner -> {solver, obstacles}.
add_subdirectory(solver)
add_subdirectory(obstacles)
add_subdirectory(planner)
if(SAFEWALK_WITH_DDS)
  add_subdirectory(service)
endif()

# Dependencies point one way: service -> planner -> {solver, obstacles -> yaml}.
add_subdirectory(cli)
add_subdirectory(solver)
add_subdirectory(yaml)
add_subdirectory(obstacles)
add_subdirectory(planner)
if(SAFEWALK_WITH_DDS)
  add_subdirectory(service)
endif()

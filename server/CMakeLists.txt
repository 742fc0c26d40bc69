# Dependencies point one way: service -> planner -> {solver, obstacles}.
safewalk_add_component(solver)
safewalk_add_component(obstacles)
safewalk_add_component(planner)
if(SAFEWALK_WITH_DDS)
  safewalk_add_component(service)
endif()

# One subfolder per component under test; each uses safewalk_add_test().
safewalk_add_component(solver)
safewalk_add_component(obstacles)
safewalk_add_component(planner)
safewalk_add_component(sim)
if(SAFEWALK_WITH_DDS)
  safewalk_add_component(dds)
endif()

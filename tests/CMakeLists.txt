# One subfolder per component under test; each uses safewalk_add_test().
add_subdirectory(solver)
add_subdirectory(obstacles)
add_subdirectory(planner)
add_subdirectory(sim)
add_subdirectory(config)
if(SAFEWALK_WITH_DDS)
  add_subdirectory(dds)
  add_subdirectory(robustness)
endif()
if(SAFEWALK_WITH_DDS AND SAFEWALK_INSTALL)
  add_subdirectory(install)  # the installed package, examples/, pkg-config, add_subdirectory
endif()

# The heap counter of the allocation tests (support/heap_counter.hpp): an
# object library, so that its operator new always replaces the standard
# library's, with the linker's --wrap of the C allocator for the binaries
# that link it.
add_library(safewalk_heap_counter OBJECT support/heap_counter.cpp)
target_link_options(safewalk_heap_counter INTERFACE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

# One subfolder per component under test; each uses safewalk_add_test().
add_subdirectory(solver)
add_subdirectory(obstacles)
add_subdirectory(planner)
add_subdirectory(sim)
add_subdirectory(config)
add_subdirectory(fuzz)
if(SAFEWALK_WITH_DDS)
  add_subdirectory(dds)
  add_subdirectory(robustness)
  add_subdirectory(security)
  add_subdirectory(liveness)
endif()
if(SAFEWALK_WITH_DDS AND SAFEWALK_INSTALL)
  add_subdirectory(install)  # the installed package, examples/, pkg-config, add_subdirectory
endif()
if(SAFEWALK_WITH_DDS)
  add_subdirectory(ros2)
endif()

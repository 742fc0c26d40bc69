safewalk_add_test(test_planner
  SOURCES test_model.cpp test_planner.cpp test_crowd.cpp test_obstacles.cpp
  LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(test_planner safewalk_maps)  # the corridor map is built from config/maps
# Separate binary: it replaces the global operator new to count allocations.
safewalk_add_test(test_planner_alloc SOURCES test_alloc.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

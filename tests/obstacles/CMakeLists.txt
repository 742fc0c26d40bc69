# Tests of safewalk::obstacles (ctest -R obstacles).
set(OBSTACLE_TEST_LIBS safewalk::obstacles)
safewalk_add_test(test_obstacles_distance SOURCES test_distance.cpp LIBS ${OBSTACLE_TEST_LIBS} LABELS obstacles)
safewalk_add_test(test_obstacles_map_io SOURCES test_map_io.cpp LIBS ${OBSTACLE_TEST_LIBS} LABELS obstacles)
safewalk_add_test(test_obstacles_mapgen SOURCES test_mapgen.cpp LIBS ${OBSTACLE_TEST_LIBS} LABELS obstacles)
safewalk_add_test(test_obstacles_alloc SOURCES test_alloc.cpp LIBS ${OBSTACLE_TEST_LIBS} safewalk_heap_counter LABELS obstacles)
target_compile_definitions(test_obstacles_mapgen PRIVATE SAFEWALK_MAPGEN="$<TARGET_FILE:safewalk-mapgen>")
# They read the shipped maps and run the tool.
foreach(t test_obstacles_distance test_obstacles_map_io test_obstacles_mapgen test_obstacles_alloc)
  add_dependencies(${t} safewalk_maps safewalk-mapgen)
endforeach()
# The 2D footprint (obstacle_footprint, write_footprint_json, mapgen --occupancy).
safewalk_add_test(test_obstacles_footprint SOURCES test_footprint.cpp
  LIBS ${OBSTACLE_TEST_LIBS} nlohmann_json::nlohmann_json LABELS obstacles)
target_compile_definitions(test_obstacles_footprint PRIVATE SAFEWALK_MAPGEN="$<TARGET_FILE:safewalk-mapgen>")
add_dependencies(test_obstacles_footprint safewalk_maps safewalk-mapgen)

# Tests of safewalk::obstacles (ctest -R obstacles).
set(OBSTACLE_TEST_LIBS safewalk::obstacles)
safewalk_add_test(obstacles_distance_test SOURCES test_distance.cpp LIBS ${OBSTACLE_TEST_LIBS} LABEL obstacles)
safewalk_add_test(obstacles_map_io_test SOURCES test_map_io.cpp LIBS ${OBSTACLE_TEST_LIBS} LABEL obstacles)
safewalk_add_test(obstacles_mapgen_test SOURCES test_mapgen.cpp LIBS ${OBSTACLE_TEST_LIBS} LABEL obstacles)
safewalk_add_test(obstacles_alloc_test SOURCES test_alloc.cpp LIBS ${OBSTACLE_TEST_LIBS} LABEL obstacles)
target_compile_definitions(obstacles_mapgen_test PRIVATE SAFEWALK_MAPGEN="$<TARGET_FILE:safewalk-mapgen>")
# They read the shipped maps and run the tool.
foreach(t obstacles_distance_test obstacles_map_io_test obstacles_mapgen_test obstacles_alloc_test)
  add_dependencies(${t} safewalk_maps safewalk-mapgen)
endforeach()
# The 2D footprint (obstacle_footprint, write_footprint_json, mapgen --occupancy).
safewalk_add_test(obstacles_footprint_test SOURCES test_footprint.cpp
  LIBS ${OBSTACLE_TEST_LIBS} nlohmann_json::nlohmann_json LABEL obstacles)
target_compile_definitions(obstacles_footprint_test PRIVATE SAFEWALK_MAPGEN="$<TARGET_FILE:safewalk-mapgen>")
add_dependencies(obstacles_footprint_test safewalk_maps safewalk-mapgen)

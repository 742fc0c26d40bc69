# safewalk::yaml — the strict configuration reader of server.yaml, the
# scenarios and the map descriptions (typed getters over yaml-cpp, unknown
# and repeated keys refused).
add_library(safewalk_yaml src/reader.cpp)
add_library(safewalk::yaml ALIAS safewalk_yaml)
target_include_directories(safewalk_yaml PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_yaml PUBLIC yaml-cpp)

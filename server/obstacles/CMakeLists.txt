# safewalk::obstacles — OctoMap loading, FCL distance, separating halfspaces,
# the map tool and the shipped maps built from config/maps/*.yaml.
# The repository root, independent of the top-level project that adds us.
get_filename_component(SAFEWALK_REPO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

# SHA-256 of map files (pinned maps): OpenSSL's libcrypto (libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(safewalk_obstacles
  src/obstacle_map.cpp
  src/map_io.cpp
  src/obstacle_query.cpp
  src/map_description.cpp
  src/footprint.cpp)
add_library(safewalk::obstacles ALIAS safewalk_obstacles)
target_include_directories(safewalk_obstacles
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(safewalk_obstacles SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(safewalk_obstacles
  PUBLIC Eigen3::Eigen fcl ${OCTOMAP_LIBRARIES}
  PRIVATE safewalk::yaml safewalk::paths OpenSSL::Crypto)
# The map search path: the data directory's maps/ (installed: the OctoMaps
# and their descriptions), in the build tree preceded by <build>/maps.
set(SAFEWALK_MAP_DIR ${PROJECT_BINARY_DIR}/maps CACHE INTERNAL "generated OctoMaps")
target_compile_definitions(safewalk_obstacles PRIVATE SAFEWALK_MAP_DIR="${SAFEWALK_MAP_DIR}")

add_executable(safewalk-mapgen tools/mapgen.cpp)
target_link_libraries(safewalk-mapgen PRIVATE safewalk::obstacles safewalk::cli)

# The shipped maps: config/maps/<name>.yaml -> <build>/maps/<name>.bt
file(GLOB SAFEWALK_MAP_DESCRIPTIONS CONFIGURE_DEPENDS ${SAFEWALK_REPO_DIR}/config/maps/*.yaml)
set(SAFEWALK_MAP_FILES)
foreach(desc ${SAFEWALK_MAP_DESCRIPTIONS})
  get_filename_component(name ${desc} NAME_WE)
  set(out ${SAFEWALK_MAP_DIR}/${name}.bt)
  add_custom_command(OUTPUT ${out}
    COMMAND safewalk-mapgen --in ${desc} --out ${out}
    DEPENDS ${desc} safewalk-mapgen
    COMMENT "safewalk-mapgen ${name}.yaml -> maps/${name}.bt"
    VERBATIM)
  list(APPEND SAFEWALK_MAP_FILES ${out})
endforeach()
add_custom_target(safewalk_maps ALL DEPENDS ${SAFEWALK_MAP_FILES})

if(SAFEWALK_INSTALL)
  install(TARGETS safewalk-mapgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # <prefix>/share/safewalk/maps: the built OctoMaps beside their descriptions.
  install(FILES ${SAFEWALK_MAP_FILES} ${SAFEWALK_MAP_DESCRIPTIONS} DESTINATION ${SAFEWALK_INSTALL_DATA_DIR}/maps)
endif()

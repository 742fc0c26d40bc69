# safewalk::paths — the data directory (qos.xml, server.yaml, maps/,
# scenarios/): installed beside the executable, else the source tree's
# config/ (rules in include/safewalk/paths/data_dir.hpp). Linked by the
# client library, the obstacle maps, the service and the simulator.
add_library(safewalk_paths STATIC src/data_dir.cpp)
add_library(safewalk::paths ALIAS safewalk_paths)
set_target_properties(safewalk_paths PROPERTIES EXPORT_NAME paths)
target_include_directories(safewalk_paths PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# <bindir> -> <datadir>/safewalk, relative, so an installed tree can be moved.
file(RELATIVE_PATH _bin_to_data ${CMAKE_INSTALL_FULL_BINDIR} ${SAFEWALK_INSTALL_FULL_DATA_DIR})
target_compile_definitions(safewalk_paths PRIVATE
  SAFEWALK_SOURCE_DATA_DIR="${SAFEWALK_SOURCE_CONFIG_DIR}"
  SAFEWALK_INSTALL_DATA_DIR="${SAFEWALK_INSTALL_FULL_DATA_DIR}"
  SAFEWALK_BIN_TO_DATA_DIR="${_bin_to_data}")
if(SAFEWALK_INSTALL)
  install(TARGETS safewalk_paths EXPORT safewalkTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

# Installed layout (cmake --install <build> --prefix P):
#   P/bin/safewalk-{server,sim,eval,listen,bridge,ros2-bridge,mapgen}
#   P/lib/libsafewalk_{client,idl,paths}.a
#   P/include/safewalk/{client,paths,planner/{types,step_end}.hpp,version.hpp}, P/include/safewalk/idl/safewalk*.h
#   P/share/safewalk/{qos.xml,server.yaml,scenarios/,maps/,idl/safewalk.idl}
#   P/lib/cmake/safewalk/safewalk{Config,ConfigVersion,Targets}.cmake
#   P/lib/pkgconfig/safewalk.pc
# The components install their targets (idl/, client/, server/paths/, server/,
# sim/ CMakeLists.txt); the data and the package files are installed here.
include(CMakePackageConfigHelpers)

# ---- the data directory (safewalk::paths finds it beside the executables) ----
install(FILES ${SAFEWALK_SOURCE_CONFIG_DIR}/qos.xml ${SAFEWALK_SOURCE_CONFIG_DIR}/server.yaml
  DESTINATION ${SAFEWALK_INSTALL_DATA_DIR})
install(DIRECTORY ${SAFEWALK_SOURCE_CONFIG_DIR}/scenarios DESTINATION ${SAFEWALK_INSTALL_DATA_DIR})

# ---- safewalk/version.hpp (safewalk::version, header only) -------------------
set_target_properties(safewalk_version PROPERTIES EXPORT_NAME version)
target_include_directories(safewalk_version INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS safewalk_version EXPORT safewalkTargets)
install(FILES ${PROJECT_BINARY_DIR}/generated/include/safewalk/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/safewalk)

# ---- CMake package: find_package(safewalk CONFIG) -> safewalk::client, safewalk::idl
if(SAFEWALK_WITH_DDS)
  install(EXPORT safewalkTargets NAMESPACE safewalk:: DESTINATION ${SAFEWALK_INSTALL_CMAKE_DIR})
  configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/safewalkConfig.cmake.in
    ${PROJECT_BINARY_DIR}/cmake/safewalkConfig.cmake
    INSTALL_DESTINATION ${SAFEWALK_INSTALL_CMAKE_DIR}
    PATH_VARS SAFEWALK_INSTALL_DATA_DIR)
  # 0.x: a minor version may change the API, so only the same major.minor
  # is compatible (SameMinorVersion); from 1.0 on, SameMajorVersion.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/safewalkConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/cmake/safewalkConfig.cmake
    ${PROJECT_BINARY_DIR}/cmake/safewalkConfigVersion.cmake
    DESTINATION ${SAFEWALK_INSTALL_CMAKE_DIR})

  # ---- pkg-config: safewalk.pc (static libraries: the dependencies' too) ----
  # The prefix is relative to the .pc file, so an install moved or made with
  # `cmake --install --prefix P` finds its own headers and libraries.
  file(RELATIVE_PATH SAFEWALK_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
  string(REGEX REPLACE "/$" "" SAFEWALK_PC_TO_PREFIX "${SAFEWALK_PC_TO_PREFIX}")
  configure_file(${CMAKE_CURRENT_LIST_DIR}/safewalk.pc.in ${PROJECT_BINARY_DIR}/cmake/safewalk.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/cmake/safewalk.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()

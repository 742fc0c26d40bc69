# safewalk::idl — C++ generated at build time from the wire contract
# (safewalk.idl) by fastddsgen, compiled once into a small static library.
# Generated files live in the build tree only; never commit them.
set(SAFEWALK_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/safewalk.idl)
set(SAFEWALK_IDL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(SAFEWALK_IDL_GEN_FILES
  ${SAFEWALK_IDL_GEN_DIR}/safewalk.h
  ${SAFEWALK_IDL_GEN_DIR}/safewalk.cxx
  ${SAFEWALK_IDL_GEN_DIR}/safewalkPubSubTypes.h
  ${SAFEWALK_IDL_GEN_DIR}/safewalkPubSubTypes.cxx)

# -cs: case-sensitive names; -replace: overwrite on every regeneration.
add_custom_command(
  OUTPUT ${SAFEWALK_IDL_GEN_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SAFEWALK_IDL_GEN_DIR}
  COMMAND ${FASTDDSGEN} -cs -replace -d ${SAFEWALK_IDL_GEN_DIR} ${SAFEWALK_IDL_FILE}
  DEPENDS ${SAFEWALK_IDL_FILE}
  COMMENT "fastddsgen: generating C++ from idl/safewalk.idl"
  VERBATIM)

add_library(safewalk_idl STATIC ${SAFEWALK_IDL_GEN_FILES})
add_library(safewalk::idl ALIAS safewalk_idl)
set_target_properties(safewalk_idl PROPERTIES EXPORT_NAME idl)
# Installed as <include>/safewalk/idl/safewalk.h (not at the include root),
# included as "safewalk.h" like in the build tree.
target_include_directories(safewalk_idl SYSTEM PUBLIC $<BUILD_INTERFACE:${SAFEWALK_IDL_GEN_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/safewalk/idl>)
target_link_libraries(safewalk_idl PUBLIC fastcdr fastrtps)
# Generated code is not ours to warn about.
target_compile_options(safewalk_idl PRIVATE -w)

# The IDL itself, for other vendors' code generators (interop test).
set(SAFEWALK_IDL_FILE ${SAFEWALK_IDL_FILE} CACHE INTERNAL "the wire contract")

if(SAFEWALK_INSTALL)
  install(TARGETS safewalk_idl EXPORT safewalkTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${SAFEWALK_IDL_GEN_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/safewalk/idl
    FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
  install(FILES ${SAFEWALK_IDL_FILE} DESTINATION ${SAFEWALK_INSTALL_DATA_DIR}/idl)
endif()

# Seeded mutations of the shipped maps, scenarios and server config, through
# their loaders and the executables (refused with one line, or the original).
safewalk_add_test(test_fuzz_files SOURCES test_fuzz_files.cpp
  LIBS safewalk::sim safewalk::planner safewalk::obstacles yaml-cpp LABELS config obstacles)
add_dependencies(test_fuzz_files safewalk_maps)
if(TARGET safewalk-server AND TARGET safewalk-sim)
  target_compile_definitions(test_fuzz_files PRIVATE
    SAFEWALK_SERVER_EXE="$<TARGET_FILE:safewalk-server>" SAFEWALK_SIM_EXE="$<TARGET_FILE:safewalk-sim>")
  add_dependencies(test_fuzz_files safewalk-server safewalk-sim)
endif()
# No case may hang: the whole test has a deadline (the loaders walk their input once).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_fuzz_files_timeout.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_fuzz_files_timeout.cmake
  "if(test_fuzz_files_cases)\n  set_tests_properties(\${test_fuzz_files_cases} PROPERTIES TIMEOUT 300)\nendif()\n")

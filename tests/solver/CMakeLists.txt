# Tests of safewalk::solver (ctest -R solver).
safewalk_add_test(safewalk_solver_random_test
  SOURCES test_lexls_random.cpp
  LIBS safewalk::solver LABELS solver)
target_include_directories(safewalk_solver_random_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

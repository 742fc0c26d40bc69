# safewalk::solver — dense lexicographic least squares (thesis ch. 5). No robotics.
add_library(safewalk_solver
  src/common.cpp
  src/workspace.cpp
  src/problem_layout.cpp
  src/working_set.cpp
  src/least_squares.cpp
  src/level_solve.cpp
  src/identification.cpp
  src/certification.cpp
  src/cone_test.cpp
  src/residuals.cpp
  src/lexls_solver.cpp
  src/cascade_solver.cpp)
add_library(safewalk::solver ALIAS safewalk_solver)
target_include_directories(safewalk_solver PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_solver PUBLIC Eigen3::Eigen)

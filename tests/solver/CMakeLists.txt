# Tests of safewalk::solver (ctest -R solver). The support/ folder holds test
# code shared with bench/solver: random problems, the walking-MPC-shaped
# generator, the KKT check and the Ipopt reference.
add_library(safewalk_solver_testsupport STATIC support/walking_mpc.cpp)
target_include_directories(safewalk_solver_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(safewalk_solver_testsupport PUBLIC safewalk::solver)

safewalk_add_test(test_solver_random SOURCES test_lexls_random.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
safewalk_add_test(test_solver_warm_start SOURCES test_lexls_warm_start.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
safewalk_add_test(test_solver_input SOURCES test_lexls_input.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
# The pivoted QR kernel itself (an internal header of server/solver/src).
safewalk_add_test(test_solver_dense_qr SOURCES test_dense_qr.cpp LIBS safewalk::solver LABELS solver)
target_include_directories(test_solver_dense_qr PRIVATE ${PROJECT_SOURCE_DIR}/server/solver/src)
safewalk_add_test(test_solver_alloc SOURCES test_lexls_alloc.cpp
  LIBS safewalk_solver_testsupport safewalk_heap_counter LABELS solver)
if(SAFEWALK_WITH_IPOPT)
  safewalk_add_test(test_solver_ipopt SOURCES test_lexls_ipopt.cpp support/ipopt_cascade.cpp
    LIBS safewalk_solver_testsupport PkgConfig::IPOPT LABELS solver)
endif()
# Certification of candidate active sets on problems of 10 to 30 levels.
safewalk_add_test(test_solver_certification SOURCES test_lexls_certification.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
# Degenerate many-level optima certified by the cone test.
safewalk_add_test(test_solver_cone_test SOURCES test_lexls_cone_test.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
# The identification phase's Cholesky factor updated by the rows entering and
# leaving S, and refactorized when a downdate loses it.
safewalk_add_test(test_solver_newton_factor SOURCES test_lexls_newton_factor.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
# The identification phase on problems of more than two levels
# (Settings::identification_levels): the answer is the cascade's from every start.
safewalk_add_test(test_solver_identification_levels SOURCES test_lexls_identification_levels.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
# Certified answers optimal level by level against cold cascades: degenerate
# hierarchies of small demands; the walking MPC's closed-loop families (slow:
# the cold references).
safewalk_add_test(test_solver_optimal_levels SOURCES test_lexls_optimal_levels.cpp
  LIBS safewalk_solver_testsupport LABELS solver)
safewalk_add_test(test_solver_optimal_levels_mpc SOURCES test_lexls_optimal_levels_mpc.cpp
  LIBS safewalk_solver_testsupport LABELS solver slow)

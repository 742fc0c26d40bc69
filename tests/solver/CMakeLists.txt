# Tests of safewalk::solver (ctest -R solver). The support/ folder holds test
# code shared with bench/solver: random problems, the walking-MPC-shaped
# generator, the KKT check and the Ipopt reference.
add_library(safewalk_solver_testsupport STATIC support/walking_mpc.cpp)
target_include_directories(safewalk_solver_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(safewalk_solver_testsupport PUBLIC safewalk::solver)

safewalk_add_test(safewalk_solver_random_test SOURCES test_lexls_random.cpp
  LIBS safewalk_solver_testsupport LABEL solver)
safewalk_add_test(safewalk_solver_warm_start_test SOURCES test_lexls_warm_start.cpp
  LIBS safewalk_solver_testsupport LABEL solver)
safewalk_add_test(safewalk_solver_input_test SOURCES test_lexls_input.cpp
  LIBS safewalk_solver_testsupport LABEL solver)
# The pivoted QR kernel itself (an internal header of server/solver/src).
safewalk_add_test(safewalk_solver_dense_qr_test SOURCES test_dense_qr.cpp LIBS safewalk::solver LABEL solver)
target_include_directories(safewalk_solver_dense_qr_test PRIVATE ${CMAKE_SOURCE_DIR}/server/solver/src)
safewalk_add_test(safewalk_solver_alloc_test SOURCES test_lexls_alloc.cpp
  LIBS safewalk_solver_testsupport LABEL solver)
if(SAFEWALK_WITH_IPOPT)
  safewalk_add_test(safewalk_solver_ipopt_test SOURCES test_lexls_ipopt.cpp support/ipopt_cascade.cpp
    LIBS safewalk_solver_testsupport PkgConfig::IPOPT LABEL solver)
endif()

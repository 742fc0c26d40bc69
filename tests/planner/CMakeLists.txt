# Unit tests: the model, the problem's rows, single plans.
safewalk_add_test(test_planner
  SOURCES test_model.cpp test_planner.cpp
  LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# The warm start of a hierarchy's solver (its memory, the guesses it makes).
safewalk_add_test(test_planner_warm_start SOURCES test_warm_start.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_warm_start PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/server/planner/src)
# Closed loop: whole walks, crowds, static obstacles.
safewalk_add_test(test_planner_closed_loop
  SOURCES test_walking.cpp test_crowd.cpp test_obstacles.cpp
  LIBS safewalk::planner LABELS planner slow)
target_include_directories(test_planner_closed_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/server/planner/src)
add_dependencies(test_planner_closed_loop safewalk_maps)  # the corridor map is built from config/maps
# Plans without their stopping continuations (PlannerConfig::stopping_continuation).
safewalk_add_test(test_planner_no_continuation SOURCES test_no_continuation.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_no_continuation PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/server/planner/src)
# The solver's work limits: plans of solves stopped at a limit.
safewalk_add_test(test_planner_limits SOURCES test_limits.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_limits PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# Separate binaries: they replace the global operator new and wrap malloc to count allocations.
safewalk_add_test(test_planner_alloc SOURCES test_alloc.cpp LIBS safewalk::planner safewalk_heap_counter LABELS planner)
target_include_directories(test_planner_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# The Safe SQP period (table 8.9's boxes) does not allocate either (its own binary, the same counter).
safewalk_add_test(test_planner_sqp_alloc SOURCES test_sqp_alloc.cpp LIBS safewalk::planner safewalk_heap_counter LABELS planner)
target_include_directories(test_planner_sqp_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# Crowd observations of another time than the state's: brought forward, grown radius, stale.
safewalk_add_test(test_planner_stale SOURCES test_stale.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_stale PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# Safe SQP foundations: the prediction polynomial in tau, Bernstein bounds, the safe rows.
safewalk_add_test(test_planner_timing SOURCES test_timing_model.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_timing PRIVATE ${PROJECT_SOURCE_DIR}/server/planner/src)
safewalk_add_test(test_planner_safe_rows SOURCES test_safe_rows.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_safe_rows PRIVATE ${PROJECT_SOURCE_DIR}/server/planner/src)
safewalk_add_test(test_planner_safe_rows_fixed SOURCES test_safe_rows_fixed.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_safe_rows_fixed PRIVATE ${PROJECT_SOURCE_DIR}/server/planner/src)
# scripts/worst_period.py: the largest periods in deterministic counts.
safewalk_add_test(test_planner_worst_period_py SOURCES test_worst_period_py.cpp LABELS planner)
target_compile_definitions(test_planner_worst_period_py PRIVATE SAFEWALK_PYTHON="${SAFEWALK_SIM_PYTHON}")
# The nonlinear MPC (Safe SQP): at zero width the fixed-timing plans.
safewalk_add_test(test_planner_sqp SOURCES test_sqp_fixed.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_sqp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
safewalk_add_test(test_planner_sqp_safe SOURCES test_sqp_safe.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_sqp_safe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# The line-search SQP baseline (Algorithm 2) and Algorithm 3's trust region with rho (6.42).
safewalk_add_test(test_planner_sqp_line_search SOURCES test_sqp_line_search.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_sqp_line_search PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# Safe SQP's warm start (the two-steps guess, the lower bound of factorizations) and its work budget.
safewalk_add_test(test_planner_sqp_warm SOURCES test_sqp_warm.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_sqp_warm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)
# The stopping continuation of a walk alone: its certified periodic guess, and its answer against a cold stop.
safewalk_add_test(test_planner_continuation_periodic SOURCES test_continuation_periodic.cpp LIBS safewalk::planner
  LABELS planner)
target_include_directories(test_planner_continuation_periodic PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/server/planner/src)
# Facing a wall of people: the two formulations' problems and their lexicographic optima compared.
safewalk_add_test(test_planner_sqp_wall SOURCES test_sqp_wall.cpp LIBS safewalk::planner LABELS planner)
target_include_directories(test_planner_sqp_wall PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/server/planner/src)

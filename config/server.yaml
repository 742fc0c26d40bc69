# safewalk-server configuration. Units: SI (m, s, m/s). Every key is optional:
# missing keys take the defaults of server/planner/include/safewalk/planner/config.hpp,
# which are the values below (tables 8.1-8.2 of the thesis, Bohórquez Dorante, 2018).
# The file is read strictly: an unknown or misspelt key, a repeated key, a value
# of the wrong type or outside its range (in [brackets] below: [a, b] closed,
# (a, b] open at a) is refused, naming the key, the value, the range and the line.

# Safe navigation strategy (chapter 4): emergency_stop | deferrable_stop |
# mitigation | mitigation_relaxed | collision_first. --strategy overrides.
---
strategy: mitigation

# OctoMap of static obstacles (.bt/.ot); empty = none. --map overrides.
# Relative paths are resolved against this file's folder, then the map search path.
# map_sha256: <64 hex digits> beside it pins that file (safewalk-mapgen prints it); another digest is refused.
map: ""

robot:                 # table 8.1 (HRP-2-like)
  com_height: 0.80     # c_z, m; omega = sqrt(gravity / com_height) [0.2, 3]
  gravity: 9.81        # m/s^2 [1, 30]
  foot_length: 0.24    # l, m, along the foot's x axis (7.11a); table 8.1 prints (w,l)=(0.24,0.14), read as a foot 0.24 m long and 0.14 m wide (0, 1]
  foot_width: 0.14     # w, m, across the foot (7.11a), lateral gap of (7.11c) (0, 1]
  stride_W: 0.30       # W, m, lateral size of the CoM kinematic region (7.11b) (0, 2]
  stride_L: 0.30       # L, m, forward size of the CoM kinematic region (7.11b) (0, 2]
  d0: 0.01             # m, feet separation (7.11c) [0, 1]
  robot_radius: 0.50   # D_robot, m (0, 5)
  person_radius: 0.50  # D_person, m (used when a Person's radius is 0) (0, 5)
  obstacle_radius: 0.50  # m, radius of the body cylinder against static obstacles (default D_robot) (0, 5)
  body_height: 1.50    # m, height of that cylinder (0, 5]

mpc:                   # table 8.2
  tau: 0.1             # s, sampling period = control period [0.01, 1]
  samples_per_step: 8  # N_s; step duration N_s * tau = 0.8 s (fixed step duration) [1, 100]
  horizon_samples: 18  # N; horizon H = N * tau = 1.8 s (table 8.4) [2, 200]
  min_horizon_samples: 8  # N_min of the deferrable stop (4.27) [1, horizon_samples]
  terminal_rest: true  # "stop at the end" (x_N in T_Omega) of Hierarchies 1, 3, 4, 5 while someone is in view: at rest (c_dot_N = c_ddot_N = 0) at the end of the horizon, not only capturable (7.54); with nobody in view, (7.54) only
  max_jerk: 0.0        # m/s^3 per axis, hard bounds of level 1 (7.58h); 0 = unbounded (section 8.2 gives no value) [0, 1e4]
  jerk_unit: 10.0      # m/s^3, unit of the jerk variables inside the solver (scaling only) [1e-3, 1e4]
  reach_speed: 2.0     # m/s, bound on the CoM speed (peaks seen: 0.9): rows of people out of reach are left out; 0 = keep all [0, 10]
  state_margin: 0.10   # m; states whose CoM is farther outside the support foot's region are refused [0, 1]
  # Safe SQP (docs/safe_sqp.md): widths of the trust-region box and bounds on tau.
  # A non-zero interval makes the period solve the nonlinear MPC (Algorithm 3).
  step_duration_interval: 0.0  # N_s dtau, s: width of the step-duration box; 0 = fixed steps [0, 1]
  step_rotation_interval: 0.0  # dtheta, degrees: width of each future foot's yaw box; 0 = fixed yaw [0, 60]
  tau_min: 0.1         # s, lowest sampling period; absent: tau [0.01, 1], at most tau
  tau_max: 0.1         # s, highest sampling period; absent: tau [0.01, 1], at least tau

weights:               # objectives (7.55), relative squared weights of the last level, each [0, 1e8]
  velocity: 1.0        # CoM velocity tracking (0, 1e8]
  cop_centre: 0.1      # CoP at the centre of the support foot
  jerk: 0.0001         # CoM jerk (smoothness, regularization)
  capture_point: 0.1   # p_N = xi_N (7.51) as an objective
  comfort: 1.0         # distance >= comfort_distance from every person in view (soft)
  duration: 1.0        # Safe SQP: (tau - tau_ref) / tau_ref per sample (the thesis gives no weight; with a duration interval)
  heading: 1.0         # Safe SQP: foot yaw along the CoM velocity (with a rotation interval)

crowd:
  fov: 4.0                   # D_fov, m (4.3): people whose body intersects this disc are considered (0, 100]
  position_uncertainty: 0.0  # D_p, m, used when an observation gives none (negative) [0, 5]
  velocity_uncertainty: 0.0  # D_v, m/s, idem (7.37) [0, 5]
  comfort_distance: 1.5      # d_ref, m, CoM to person centre (7.55) [0, 10]
  safety_margin: 0.01        # m added to the collision radius D(t) (7.37) against round-off at contact [0, 1]
  split_uncertainty: false   # Hierarchy 3 only, an extension: C_i with the real discs, then C'_1..C'_N with D_p + D_v t (docs/planner.md)
  max_people: 256            # larger observations are refused (PLAN_INVALID_INPUT) [0, 100000]
  max_age: 0.5               # s; a state this much after (or before) the observation's stamp: passive-safety stop, "crowd stale" (0, 3600]

goal:
  default_max_speed: 0.5     # m/s, GOAL_POSITION without max_speed (table 8.2 reference) (0, max_speed_limit]
  max_speed_limit: 2.0       # m/s; faster goals are impossible and refused (0, 5]
  max_goal_distance: 1000.0  # m; farther position goals are refused (0, 1e6]
  position_tolerance: 0.10   # m; a position goal is reached within this distance (0, 5]
  stop_speed: 0.05           # m/s; "at rest" (0, 1]
  settle_speed: 0.10         # m/s; a stopping robot slower than this settles on its support foot (no more steps) (0, 1]
  approach_time: 2.0         # s; reference speed = min(max_speed, distance / approach_time) (0, 60]

sqp:                           # Safe SQP (docs/safe_sqp.md); used when an interval of mpc is not 0
  tolerance: 1.0e-6            # eps of Algorithms 2 and 3 (feasibility, step size) (0, 1e-2]
  max_iterations: 10           # Newton iterations per problem (K) [1, 1000]
  method: safe                 # safe (Algorithm 3, trust region, feasible iterates); line_search (Algorithm 2, the baseline: infeasible iterates)
  warm_start: shifted          # shifted (the previous problem's answer) | two_steps (2 N_s problems back, (8.2)-(8.3))

solver:
  feasibility_tolerance: 1.0e-9  # (0, 1e-2]
  dual_tolerance: 1.0e-9     # (0, 1e-2]
  # Work limits of one solve (docs/planner.md, "The solver's work limit"): a
  # solve that reaches one is no plan; the planner follows the last safe plan
  # (PLAN_SOLVER_FAILURE, the limit in the message). The tables' 3600 runs:
  # at most 914 iterations and 1007 changes in one solve, but for one solve
  # that cycles.
  max_iterations: 3000       # [1, 1e7]
  max_active_set_changes: 3000  # [1, 1e7]
  # Work budget of a period (docs/planner.md, "The solver's work limit"): the
  # iterations and changes summed over the period's solves, each solve
  # limited to what is left; spent, the deferrable stop tries no shorter
  # horizon and the planner follows the last safe plan (PLAN_SOLVER_FAILURE).
  # The slowest setting of the tables' deferrable stop: at most 861
  # iterations and 1930 changes in a period without it.
  period_max_iterations: 600  # 0 = none [0, 1e7]
  period_max_active_set_changes: 1200  # 0 = none [0, 1e7]
  time_limit: 0.0            # s per solve; 0 = none (plans depend on the inputs only) [0, 60]
                             # a robot's real-time budget per solve, e.g. 0.005
  regularization: 0.0        # damping lambda of (5.17); 0 = none (the jerk objective regularizes) [0, 1]
  identification_weight: 1.0e-6  # two-level problems start with their weighted form (docs/solver.md); 0 = off [0, 1)
...

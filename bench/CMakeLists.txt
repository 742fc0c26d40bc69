# Google Benchmark programs (not tests): safewalk-bench-<component>.
safewalk_add_component(solver)
safewalk_add_component(obstacles)
safewalk_add_component(planner)
safewalk_add_component(dds)

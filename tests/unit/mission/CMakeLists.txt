samfov_add_test(test_mission_unit
  SOURCES test_scenario.cpp test_run_log.cpp test_run_metrics.cpp test_ee_trajectory.cpp
          test_mission_spec.cpp test_peg_in_hole.cpp
  DEPS samfov::mission samfov::core)

# Closed-loop runs of the shipped scenarios (datasets/scenarios) in the Bullet simulator.
samfov_add_test(test_mission_closed_loop
  SOURCES test_closed_loop.cpp
  DEPS samfov::mission samfov::control samfov::sim samfov::model
  LABELS integration TIMEOUT 300)
samfov_add_test(test_mission_cli
  SOURCES test_sim_cli.cpp
  DEPS samfov::core
  LABELS integration TIMEOUT 300)
# The CLI test runs build/bin/samfov.
add_dependencies(test_mission_cli samfov)

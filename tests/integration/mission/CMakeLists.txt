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
# CI's short sample of the campaigns (tools/sim_campaign.py): the Fig. 3 step stays stable with
# 1 and 2 periods of command latency, on the realistic truth and on the idealised loop.
add_test(NAME sim_campaign_margin_quick
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/sim_campaign.py margin --quick --check
    --samfov $<TARGET_FILE:samfov> --out ${PROJECT_BINARY_DIR}/campaign_margin_quick)
set_tests_properties(sim_campaign_margin_quick PROPERTIES LABELS integration TIMEOUT 300)
# The autonomous peg-in-hole mission (samfov run), end to end.
samfov_add_test(test_peg_in_hole_mission
  SOURCES test_peg_in_hole_mission.cpp
  DEPS samfov::mission
  LABELS integration TIMEOUT 900)
samfov_add_test(test_run_cli
  SOURCES test_run_cli.cpp
  DEPS samfov::core
  LABELS integration TIMEOUT 300)
add_dependencies(test_run_cli samfov)
# CI's short sample of tools/mission_campaign.py (the 10-seed campaign): seed 1 of each base mode
# with model error, noise and calibration error must succeed.
add_test(NAME mission_campaign_quick
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/mission_campaign.py --seeds 1 --jobs 1
    --check 1 --samfov $<TARGET_FILE:samfov> --out ${PROJECT_BINARY_DIR}/mission_campaign_quick)
set_tests_properties(mission_campaign_quick PROPERTIES LABELS integration TIMEOUT 900)
# Fault injection (scenario key `faults`): each fault's reaction, both base modes.
samfov_add_test(test_mission_faults
  SOURCES test_faults.cpp
  DEPS samfov::mission samfov::control samfov::sim samfov::model
  LABELS integration TIMEOUT 300)
# Camera faults in the mission (mission key camera_faults): 12 s of the default mission.
samfov_add_test(test_mission_camera_faults
  SOURCES test_camera_faults.cpp
  DEPS samfov::mission
  LABELS integration TIMEOUT 600)

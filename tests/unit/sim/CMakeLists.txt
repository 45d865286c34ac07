samfov_add_test(sim_bullet_simulator_test SOURCES bullet_simulator_test.cpp
  DEPS samfov::sim samfov::model)
samfov_add_test(sim_noise_test SOURCES noise_test.cpp DEPS samfov::sim samfov::model)
samfov_add_test(sim_perturb_model_test SOURCES perturb_model_test.cpp DEPS samfov::sim samfov::model)
samfov_add_test(sim_scene_contact_test SOURCES scene_contact_test.cpp DEPS samfov::sim samfov::model)
samfov_add_test(sim_joint_limit_test SOURCES joint_limit_test.cpp DEPS samfov::sim samfov::model)
samfov_add_test(sim_realistic_truth_test SOURCES realistic_truth_test.cpp DEPS samfov::sim samfov::model)
samfov_add_test(sim_peg_hole_contact_test SOURCES peg_hole_contact_test.cpp DEPS samfov::sim samfov::model)

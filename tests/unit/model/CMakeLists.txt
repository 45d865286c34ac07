find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)

samfov_add_test(model_kdl_peer_test SOURCES kdl_peer_test.cpp
  DEPS samfov::model orocos-kdl urdfdom::urdfdom_model)
samfov_add_test(model_identities_test SOURCES identities_test.cpp
  DEPS samfov::model urdfdom::urdfdom_model)
samfov_add_test(model_urdf_loader_test SOURCES urdf_loader_test.cpp DEPS samfov::model)
samfov_add_test(model_scene_test SOURCES scene_test.cpp DEPS samfov::model)
# Its own binary: it replaces the global operator new/delete to count allocations.
samfov_add_test(model_allocation_test SOURCES allocation_test.cpp DEPS samfov::model)
samfov_add_test(model_inverse_kinematics_test SOURCES inverse_kinematics_test.cpp DEPS samfov::model)
samfov_add_test(model_urdf_bad_input_test SOURCES urdf_bad_input_test.cpp DEPS samfov::model)

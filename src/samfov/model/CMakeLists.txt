find_package(urdfdom REQUIRED)
samfov_add_module(model
  SOURCES robot_model.cpp robot_data.cpp urdf_loader.cpp kinematics.cpp dynamics.cpp scene.cpp model_error.cpp inverse_kinematics.cpp
          platform_tilt.cpp robot_description.cpp
  DEPS samfov::core
  PRIVATE_DEPS urdfdom::urdfdom_model)

find_package(urdfdom REQUIRED)
samfov_add_module(model
  SOURCES robot_model.cpp robot_data.cpp urdf_loader.cpp kinematics.cpp dynamics.cpp scene.cpp model_error.cpp inverse_kinematics.cpp
          platform_tilt.cpp
  DEPS samfov::core
  PRIVATE_DEPS urdfdom::urdfdom_model)
# The source tree's models/ folder, so tools and tests find the default files from any directory.
target_compile_definitions(samfov_model PRIVATE SAMFOV_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
samfov_add_module(dataset
  SOURCES sensor_yaml.cpp dataset_writer.cpp dataset_reader.cpp frame_image.cpp
          joint_interpolation.cpp
  DEPS samfov::core samfov::perception
  PRIVATE_DEPS ${OpenCV_LIBS})

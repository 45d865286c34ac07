# `--record` of samfov sim and samfov run, read back by the dataset reader (needs EGL).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
samfov_add_test(test_dataset_recording
  SOURCES test_recording.cpp
  DEPS samfov::mission samfov::dataset samfov::perception samfov::sim samfov::model
  LABELS integration TIMEOUT 600)

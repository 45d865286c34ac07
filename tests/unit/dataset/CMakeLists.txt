# The dataset layout (src/samfov/dataset): writer -> reader round trip, calibration's dataset
# poses on the writer's files, every bad input with its reason, and the shipped recording.
samfov_add_test(test_dataset
  SOURCES test_dataset_roundtrip.cpp test_dataset_bad_input.cpp test_shipped_recording.cpp
  DEPS samfov::dataset samfov::calibration samfov::perception samfov::model yaml-cpp)

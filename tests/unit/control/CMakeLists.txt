samfov_add_test(test_control
  SOURCES decoupling_test.cpp closed_loop_test.cpp safety_test.cpp gains_and_shaper_test.cpp
    admittance_identity_test.cpp observer_test.cpp
  DEPS samfov::control samfov::model samfov::core
  TIMEOUT 300)
# The numeric envelope: its own binary, because it replaces operator new / malloc to count
# allocations (tests/common/counting_allocator.hpp).
samfov_add_test(test_control_envelope
  SOURCES numeric_envelope_test.cpp
  DEPS samfov::control samfov::model samfov::core
  TIMEOUT 300)

samfov_add_module(control
  SOURCES hierarchical_controller.cpp naive_controller.cpp setpoint_shaper.cpp controller_gains.cpp joint_state_monitor.cpp
          controller_gains_io.cpp task_references.cpp control_internal.cpp
          disturbance_observer.cpp
  DEPS samfov::model samfov::core)

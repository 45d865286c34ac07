#include "samfov/control/task_references.hpp"

#include "samfov/model/kinematics.hpp"

namespace samfov {

TaskReferences holdCurrentReferences(const RobotModel& model, RobotData& data, const VectorN& q) {
  forwardKinematics(model, data, q);
  TaskReferences references;
  references.T_W_Ed = framePose(model, data, model.ee_frame);
  references.yaw_d = q[0];
  return references;
}

}  // namespace samfov

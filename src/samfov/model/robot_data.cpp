#include "samfov/model/robot_data.hpp"

namespace samfov {

RobotData::RobotData() {
  for (int i = 0; i < kDof; ++i) {
    T_W_body[i].setIdentity();
    S[i].setZero();
    v[i].setZero();
    Sdot[i].setZero();
    I[i].setZero();
    a[i].setZero();
    f[i].setZero();
    Ic[i].setZero();
  }
}

}  // namespace samfov

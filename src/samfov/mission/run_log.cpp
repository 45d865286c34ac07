#include "samfov/mission/run_log.hpp"

#include <cstdio>

#include "samfov/core/error.hpp"

namespace samfov::mission {
namespace {

void append(std::string& line, double value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  if (!line.empty()) line.push_back(',');
  line.append(buffer, static_cast<std::size_t>(n));
}

}  // namespace

std::vector<std::string> RunLogWriter::columns() {
  std::vector<std::string> c{"t [s]"};
  for (int i = 0; i < kDof; ++i) c.push_back("q" + std::to_string(i) + " [rad]");
  for (int i = 0; i < kDof; ++i) c.push_back("qd" + std::to_string(i) + " [rad/s]");
  for (int i = 0; i < kDof; ++i) c.push_back("tau" + std::to_string(i) + " [Nm]");
  for (const char* a : {"x", "y", "z"}) c.push_back(std::string("ee_") + a + " [m]");
  for (const char* a : {"qw", "qx", "qy", "qz"}) c.push_back(std::string("ee_") + a + " [-]");
  for (const char* a : {"x", "y", "z"}) c.push_back(std::string("ee_des_") + a + " [m]");
  for (const char* a : {"qw", "qx", "qy", "qz"}) c.push_back(std::string("ee_des_") + a + " [-]");
  c.push_back("yaw_des [rad]");
  c.push_back("yaw_target [rad]");
  c.push_back("base_yaw_rate_ref [rad/s]");
  c.push_back("status [code]");
  c.push_back("lambda_offdiag_rel [-]");
  c.push_back("platform_roll [rad]");
  c.push_back("platform_pitch [rad]");
  return c;
}

RunLogWriter::RunLogWriter(const std::string& path, int decimation)
    : path_(path), out_(path), decimation_(decimation < 1 ? 1 : decimation) {
  if (!out_) throw Error(path, "cannot open log file for writing");
  std::string header;
  for (const std::string& name : columns()) header += (header.empty() ? "" : ",") + name;
  out_ << header << '\n';
}

void RunLogWriter::add(const StepSample& s) {
  if (calls_++ % decimation_ != 0) return;
  std::string line;
  line.reserve(1400);
  append(line, s.t);
  for (int i = 0; i < kDof; ++i) append(line, s.q[i]);
  for (int i = 0; i < kDof; ++i) append(line, s.qd[i]);
  for (int i = 0; i < kDof; ++i) append(line, s.tau[i]);
  for (int i = 0; i < 3; ++i) append(line, s.p_W_E[i]);
  for (double v : {s.q_W_E.w(), s.q_W_E.x(), s.q_W_E.y(), s.q_W_E.z()}) append(line, v);
  for (int i = 0; i < 3; ++i) append(line, s.p_W_Ed[i]);
  for (double v : {s.q_W_Ed.w(), s.q_W_Ed.x(), s.q_W_Ed.y(), s.q_W_Ed.z()}) append(line, v);
  append(line, s.yaw_des);
  append(line, s.yaw_target);
  append(line, s.base_yaw_rate_ref);
  append(line, static_cast<double>(s.status));
  append(line, s.lambda_offdiag_rel);
  append(line, s.platform_roll);
  append(line, s.platform_pitch);
  line.push_back('\n');
  out_ << line;
  ++rows_;
}

void RunLogWriter::close() {
  out_.flush();
  if (!out_) throw Error(path_, "write failed");
  out_.close();
}

}  // namespace samfov::mission

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "samfov/core/csv.hpp"
#include "samfov/core/error.hpp"
#include "samfov/mission/run_log.hpp"

namespace samfov::mission {
namespace {

TEST(RunLog, HeaderNamesEveryColumnWithAUnit) {
  const std::vector<std::string> columns = RunLogWriter::columns();
  for (const std::string& c : columns) {
    EXPECT_NE(c.find(" ["), std::string::npos) << c;
    EXPECT_EQ(c.back(), ']') << c;
  }
  auto has = [&](const std::string& name) {
    for (const std::string& c : columns) {
      if (c.rfind(name + " [", 0) == 0) return true;
    }
    return false;
  };
  for (const char* name :
       {"t", "q0", "q7", "qd0", "qd7", "tau0", "tau7", "ee_x", "ee_y", "ee_z", "ee_qw", "ee_qx",
        "ee_qy", "ee_qz", "ee_des_x", "ee_des_qz", "yaw_des", "status", "lambda_offdiag_rel"}) {
    EXPECT_TRUE(has(name)) << name;
  }
}

TEST(RunLog, DecimatesAndRoundTrips) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "samfov_test_run_log.csv").string();
  {
    RunLogWriter log(path, 3);
    for (int k = 0; k < 10; ++k) {
      StepSample s;
      s.t = 1e-3 * k;
      s.q = VectorN::LinSpaced(0.1 * k, 0.1 * k + 0.7);
      s.tau[7] = -k;
      s.p_W_E = Eigen::Vector3d(k, 2.0 * k, 1.0 / 3.0);
      s.q_W_E = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ()));
      s.status = k % 2;
      log.add(s);
    }
    EXPECT_EQ(log.rowsWritten(), 4);  // steps 0, 3, 6, 9
    log.close();
  }
  const csv::Table table = csv::readFile(path);
  ASSERT_EQ(table.rows.size(), 4u);
  EXPECT_EQ(table.header.size(), RunLogWriter::columns().size());
  const std::size_t t = table.column("t [s]");
  const std::size_t q7 = table.column("q7 [rad]");
  const std::size_t tau7 = table.column("tau7 [Nm]");
  const std::size_t ee_z = table.column("ee_z [m]");
  const std::size_t qz = table.column("ee_qz [-]");
  const std::size_t status = table.column("status [code]");
  for (std::size_t r = 0; r < 4; ++r) {
    const int k = static_cast<int>(3 * r);
    EXPECT_NEAR(table.number(r, t), 1e-3 * k, 1e-12);
    EXPECT_NEAR(table.number(r, q7), 0.1 * k + 0.7, 1e-9);
    EXPECT_DOUBLE_EQ(table.number(r, tau7), -k);
    EXPECT_NEAR(table.number(r, ee_z), 1.0 / 3.0, 1e-9);
    EXPECT_NEAR(table.number(r, qz), std::sin(0.005 * k), 1e-9);
    EXPECT_DOUBLE_EQ(table.number(r, status), k % 2);
  }
  std::remove(path.c_str());
}

TEST(RunLog, UnwritablePathIsAnError) {
  EXPECT_THROW(RunLogWriter("/nonexistent_dir/log.csv", 1), Error);
}

}  // namespace
}  // namespace samfov::mission

// The I/O-boundary helpers: errors name the file and the field; CSV round trip.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "samfov/core/csv.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

template <typename Fn>
std::string errorOf(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expectContains(const std::string& message, std::initializer_list<const char*> words) {
  ASSERT_FALSE(message.empty()) << "no samfov::Error";
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const char* w : words) EXPECT_NE(message.find(w), std::string::npos) << message;
}

TEST(ErrorTest, WhereAndWhat) {
  EXPECT_STREQ(Error("a.yaml", "b: expected c").what(), "a.yaml: b: expected c");
  EXPECT_STREQ(Error("plain").what(), "plain");
}

TEST(YamlTest, ValuesAndPaths) {
  const yaml::Node root = yaml::loadString(
      "a: 1.5\nb: {c: [1, 2, 3], d: true, e: text, n: 7}\npose: {xyz: [1, 2, 3], rpy_deg: [0, 0, "
      "90]}\n",
      "t.yaml");
  EXPECT_DOUBLE_EQ(root["a"].asDouble(), 1.5);
  EXPECT_EQ(root["b"]["c"].asVector3(), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(root["b"]["d"].asBool());
  EXPECT_EQ(root["b"]["e"].asString(), "text");
  EXPECT_EQ(root["b"].getInt("n", 0), 7);
  EXPECT_EQ(root.getDouble("absent", 4.0), 4.0);
  EXPECT_EQ(root["b"]["c"].at(2).path, "b.c[2]");
  const Eigen::Isometry3d T = yaml::asPoseXyzRpyDeg(root["pose"]);
  EXPECT_LT((T.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_LT((T.linear() - rotationFromRpy(0, 0, M_PI / 2)).norm(), 1e-15);
}

TEST(YamlTest, ErrorsNameFileAndField) {
  const yaml::Node root =
      yaml::loadString("a: x\nb: {c: [1, 2], d: .nan, e: [1, two, 3]}\n", "t.yaml");
  expectContains(errorOf([&] { root["a"].asDouble(); }), {"t.yaml", "a", "expected a number"});
  expectContains(errorOf([&] { root["b"]["c"].asVector3(); }), {"t.yaml", "b.c", "3 values"});
  expectContains(errorOf([&] { root["b"]["d"].asDouble(); }), {"t.yaml", "b.d", "finite"});
  expectContains(errorOf([&] { root["b"]["e"].asDoubles(); }), {"t.yaml", "b.e[1]", "number"});
  expectContains(errorOf([&] { root["b"]["missing"]; }), {"t.yaml", "b.missing", "missing"});
  expectContains(errorOf([&] {
                   root["b"].requireOnlyKeys({"c", "d"});
                 }),
                 {"t.yaml", "b.e", "unknown key"});
  expectContains(errorOf([&] { root["a"].asInt(); }), {"t.yaml", "a", "integer"});
  expectContains(errorOf([&] { yaml::loadString("a: [1, 2", "bad.yaml"); }),
                 {"bad.yaml", "syntax"});
  expectContains(errorOf([&] { yaml::loadFile("/nonexistent/x.yaml"); }),
                 {"/nonexistent/x.yaml", "cannot open"});
}

TEST(CsvTest, RoundTripAndErrors) {
  const std::string path = ::testing::TempDir() + "samfov_core_io_test.csv";
  const std::vector<double> row = {1.0 / 3.0, -2.5e-17, 12345678901234.5};
  {
    std::ofstream out(path);
    out << "#timestamp [ns], x ,y\n\n";
    csv::writeRow(out, row);
    out << "1,abc,3\n";
    out << "1,2,inf\n";
  }
  const csv::Table t = csv::readFile(path);
  ASSERT_EQ(t.header.size(), 3u);
  EXPECT_EQ(t.header[0], "timestamp [ns]");
  EXPECT_EQ(t.column("x"), 1u);
  ASSERT_EQ(t.rows.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(t.number(0, c), row[c]);  // exact round trip
  EXPECT_EQ(t.line_numbers[0], 3);
  expectContains(errorOf([&] { t.number(1, 1); }), {path.c_str(), ":4", "'x'", "abc"});
  expectContains(errorOf([&] { t.number(2, 2); }), {":5", "'y'", "finite"});
  expectContains(errorOf([&] { t.column("z"); }), {path.c_str(), "'z'"});
  {
    std::ofstream out(path);
    out << "a,b\n1,2\n1,2,3\n";
  }
  expectContains(errorOf([&] { csv::readFile(path); }), {":3", "expected 2 cells, got 3"});
  { std::ofstream out(path); }
  expectContains(errorOf([&] { csv::readFile(path); }), {path.c_str(), "header"});
  std::remove(path.c_str());
  expectContains(errorOf([&] { csv::readFile(path); }), {path.c_str(), "cannot open"});
}

}  // namespace
}  // namespace samfov

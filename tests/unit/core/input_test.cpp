// Issue 14, the classes of bad input at the core's readers: one check for input files
// (requireReadableFile, used by yaml::loadFile and csv::readFile and every other reader), and
// duplicate YAML keys refused at load time.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "samfov/core/csv.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

template <typename Fn>
std::string errorOf(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expectOneLine(const std::string& message, std::initializer_list<std::string> words) {
  ASSERT_FALSE(message.empty()) << "no samfov::Error";
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const std::string& w : words) EXPECT_NE(message.find(w), std::string::npos) << message;
}

class InputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("samfov_input_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "a folder.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  fs::path dir_;
};

TEST_F(InputFileTest, ReasonForEachKindOfPath) {
  EXPECT_EQ(unreadableFileReason(write("ok.yaml", "a: 1\n")), "");
  EXPECT_EQ(unreadableFileReason(write("empty.csv", "")), "");  // empty is the parser's business
  EXPECT_EQ(unreadableFileReason((dir_ / "missing.yaml").string()), "no such file");
  EXPECT_EQ(unreadableFileReason((dir_ / "a folder.yaml").string()),
            "is a directory, expected a file");
  EXPECT_EQ(unreadableFileReason(""), "empty path");
  EXPECT_EQ(unreadableFileReason("/dev/null"), "not a regular file");
}

TEST_F(InputFileTest, RequireNamesThePathAndTheRole) {
  const std::string folder = (dir_ / "a folder.yaml").string();
  expectOneLine(errorOf([&] { requireReadableFile(folder, "URDF file"); }),
                {folder, "cannot open URDF file", "is a directory"});
  EXPECT_NO_THROW(requireReadableFile(write("ok.txt", "x"), "text file"));
}

// Before the check a directory "opened" as an empty stream (an empty YAML document, a CSV with
// no header) and the error, if any, came later and named the wrong thing.
TEST_F(InputFileTest, ReadersRefuseADirectory) {
  const std::string folder = (dir_ / "a folder.yaml").string();
  expectOneLine(errorOf([&] { yaml::loadFile(folder); }), {folder, "is a directory"});
  expectOneLine(errorOf([&] { csv::readFile(folder); }), {folder, "is a directory"});
  expectOneLine(errorOf([&] { yaml::loadFile((dir_ / "nope.yaml").string()); }),
                {"nope.yaml", "cannot open", "no such file"});
}

TEST(YamlDuplicateKeysTest, RefusedAtEveryLevelWithBothLines) {
  expectOneLine(errorOf([] { yaml::loadString("a: 1\nb: 2\na: 3\n", "t.yaml"); }),
                {"t.yaml: a", "duplicate key", "line 3", "first at line 1"});
  expectOneLine(errorOf([] { yaml::loadString("box:\n  size: 1\n  size: 2\n", "t.yaml"); }),
                {"t.yaml: box.size", "duplicate key"});
  expectOneLine(errorOf([] { yaml::loadString("tags:\n  - {id: 1, id: 2}\n", "t.yaml"); }),
                {"t.yaml: tags[0].id", "duplicate key"});
  expectOneLine(errorOf([] { yaml::loadString("{a: 1, a: 1}", "flow.yaml"); }),
                {"flow.yaml: a", "duplicate key"});
  // The same key in two different maps is fine.
  EXPECT_NO_THROW(yaml::loadString("a: {x: 1}\nb: {x: 2}\n", "t.yaml"));
}

TEST_F(InputFileTest, DuplicateKeyInAFile) {
  const std::string path = write("dup.yaml", "gain: 1\nother: 2\ngain: 5\n");
  expectOneLine(errorOf([&] { yaml::loadFile(path); }), {path, "gain", "duplicate key"});
}

TEST(YamlDuplicateKeysTest, MapOrListKeyIsRefused) {
  // A map used as a key (`? {a: 1}`) or a list as a key: not a field name.
  expectOneLine(errorOf([] { yaml::loadString("? {a: 1}\n: 2\n", "t.yaml"); }),
                {"t.yaml", "expected a plain key"});
  expectOneLine(errorOf([] { yaml::loadString("[1, 2]: 3\n", "t.yaml"); }),
                {"t.yaml", "expected a plain key"});
}

TEST(YamlDuplicateKeysTest, DeepNestingIsAnErrorNotAStackOverflow) {
  std::string text;
  for (int i = 0; i < 300; ++i) text += "[";
  for (int i = 0; i < 300; ++i) text += "]";
  // yaml-cpp itself may refuse the depth; either way it is a samfov::Error.
  EXPECT_THROW(yaml::loadString(text, "deep.yaml"), Error);
}

}  // namespace
}  // namespace samfov

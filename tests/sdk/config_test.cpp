#include <pntfuse/config.hpp>

#include <gtest/gtest.h>

using pntfuse::ConfigError;
using pntfuse::parse_config;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigNode, ReadsValuesAndBroadcastsScalars) {
  const auto root = parse_config("a: 2.5\nv: 3\nw: [1, 2, 3]\ns: hello\nb: true\n", "x.yaml");
  EXPECT_DOUBLE_EQ(root.number("a"), 2.5);
  EXPECT_EQ(root.vector("v", 3), Eigen::Vector3d(3, 3, 3));
  EXPECT_EQ(root.vector("w", 3), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(root.string("s"), "hello");
  EXPECT_TRUE(root.boolean("b"));
  EXPECT_DOUBLE_EQ(root.number("missing", 7.0), 7.0);
}

TEST(ConfigNode, ErrorsNameFileLineColumnAndKey) {
  const auto root = parse_config("blocks:\n  - sigma: -1\n    tau: abc\n    list: [1, 2]\n", "s.yaml");
  const auto block = root.child("blocks").element(0);
  EXPECT_EQ(error_of([&] { block.non_negative("sigma"); }),
            "s.yaml:2:5: blocks[0].sigma: expected a number >= 0, got -1");
  EXPECT_EQ(error_of([&] { block.positive("tau"); }),
            "s.yaml:3:5: blocks[0].tau: expected a number, got 'abc'");
  EXPECT_EQ(error_of([&] { block.vector("list", 3); }),
            "s.yaml:4:5: blocks[0].list: expected a number or a list of 3 numbers, got 2");
  EXPECT_NE(error_of([&] { block.number("nope"); }).find("blocks[0].nope: missing required key"),
            std::string::npos);
}

TEST(ConfigNode, SyntaxErrorsCarryTheParserPosition) {
  const std::string e = error_of([] { parse_config("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_EQ(e.rfind("bad.yaml:", 0), 0u) << e;
}

TEST(ConfigNode, RejectsNonFiniteNumbers) {
  const auto root = parse_config("a: .nan\n", "n.yaml");
  EXPECT_NE(error_of([&] { root.number("a"); }).find("expected a finite number"), std::string::npos);
}

TEST(ConfigNode, ResolvesPathsRelativeToTheFile) {
  const auto root = parse_config("file: ../data/t.csv\n", "/tmp/configs/s.yaml");
  EXPECT_EQ(root.path("file"), std::filesystem::path("/tmp/data/t.csv"));
}

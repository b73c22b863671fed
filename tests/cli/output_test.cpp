// Output plumbing and progress indicator (unit): atomic files appear only on commit, CSV values
// round-trip at the requested precision, JSON is well-formed and escaped, progress lines.
#include "../loader/test_util.hpp"

#include <pntfuse/runtime/output.hpp>
#include <pntfuse/runtime/progress.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace {

using namespace pntfuse::runtime;
namespace fs = std::filesystem;

TEST(AtomicFile, AppearsUnderItsFinalNameOnlyOnCommit) {
  pntfuse::test::TempDir dir;
  const fs::path final_path = dir.path() / "sub" / "covariance.csv";
  {
    AtomicFile file(final_path);
    file.stream() << "t\n1\n";
    EXPECT_TRUE(fs::exists(file.temp_path()));
    EXPECT_EQ(file.temp_path().parent_path(), final_path.parent_path());
    EXPECT_NE(file.temp_path().filename().string().find("covariance.csv.tmp-"), std::string::npos);
    EXPECT_FALSE(fs::exists(final_path));
    file.commit();
    EXPECT_FALSE(fs::exists(file.temp_path()));
  }
  EXPECT_EQ(pntfuse::test::read_text(final_path), "t\n1\n");
}

TEST(AtomicFile, IsRemovedWhenNotCommittedAndLeavesThePreviousFileAlone) {
  pntfuse::test::TempDir dir;
  const fs::path final_path = dir.write("summary.json", "old");
  fs::path temp;
  {
    AtomicFile file(final_path);
    temp = file.temp_path();
    file.stream() << "half-written";
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(pntfuse::test::read_text(final_path), "old");
}

TEST(CsvWriter, WritesHeaderAndRowsThatRoundTrip) {
  std::ostringstream out;
  CsvWriter csv(out, {"t", "ins.pos_n", "odd,name"});
  csv.row({0.0, 1.0 / 3.0, -2.5e-12});
  Eigen::VectorXd rest(2);
  rest << 123456789.123, std::numeric_limits<double>::quiet_NaN();
  csv.row(1.5, rest);
  EXPECT_EQ(out.str(), "t,ins.pos_n,\"odd,name\"\n0,0.333333333,-2.5e-12\n1.5,123456789,nan\n");
  EXPECT_THROW(csv.row({1.0, 2.0}), std::invalid_argument);

  std::ostringstream exact;
  CsvWriter shortest(exact, {"x"}, 0);
  shortest.row({0.1 + 0.2});
  EXPECT_EQ(std::stod(exact.str().substr(2)), 0.1 + 0.2);  // shortest round-trip form
}

TEST(JsonWriter, WritesNestedEscapedJson) {
  std::ostringstream out;
  JsonWriter json(out);
  json.begin_object()
      .field("name", "a \"quoted\"\nname")
      .field("runs", 3)
      .field("ok", true)
      .field("nan", std::nan(""))
      .key("sigma")
      .begin_array()
      .value(0.5)
      .value(1e-9)
      .end_array()
      .key("empty")
      .begin_object()
      .end_object()
      .end_object();
  EXPECT_TRUE(json.complete());
  EXPECT_EQ(out.str(),
            "{\n  \"name\": \"a \\\"quoted\\\"\\nname\",\n  \"runs\": 3,\n  \"ok\": true,\n  \"nan\": null,\n"
            "  \"sigma\": [\n    0.5,\n    1e-09\n  ],\n  \"empty\": {}\n}\n");
  EXPECT_EQ(JsonWriter::quote(std::string("\x01", 1)), "\"\\u0001\"");
}

TEST(JsonWriter, RejectsMisuse) {
  std::ostringstream out;
  JsonWriter json(out);
  json.begin_object();
  EXPECT_THROW(json.value(1.0), std::logic_error);  // no key
  EXPECT_THROW(json.end_array(), std::logic_error);
  json.end_object();
  EXPECT_THROW(json.begin_object(), std::logic_error);  // second top-level value
}

TEST(Progress, RendersPercentRateAndEta) {
  EXPECT_EQ(Progress::render("monte carlo", 450, 1000, 36.6), "monte carlo  45%  450/1000  12.3/s  ETA 0:45");
  EXPECT_EQ(Progress::render("runs", 1000, 1000, 3725.0), "runs 100%  1000/1000  0.268/s  done in 1:02:05");
}

TEST(Progress, DrawsOnlyWhenEnabledAndAfterASecond) {
  set_progress_policy(ProgressPolicy::always);
  std::ostringstream quick;
  {
    Progress p(10, "quick", true, &quick);
    p.advance(10);
  }
  EXPECT_EQ(quick.str(), "");  // finished within a second: nothing drawn

  std::ostringstream slow;
  {
    Progress p(4, "slow", true, &slow);
    p.advance(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    p.advance(1);
  }
  // Not a terminal: plain lines, no '\r' or escape sequences, and the final state once.
  EXPECT_EQ(slow.str().rfind("slow  50%  2/4", 0), 0u) << slow.str();
  EXPECT_EQ(slow.str().back(), '\n');
  const std::string slow_log = slow.str();
  EXPECT_EQ(slow_log.find_first_of("\r\x1b"), std::string::npos) << slow_log;
  EXPECT_EQ(std::count(slow_log.begin(), slow_log.end(), '\n'), 1) << slow_log;

  std::ostringstream done;
  {
    Progress p(4, "done", true, &done);
    p.advance(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    p.advance(1);  // drawn: 2/4
    p.advance(2);  // within 10 s of that line: not drawn until finish
  }
  const std::string log = done.str();
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 2) << log;
  EXPECT_NE(log.find("done 100%  4/4"), std::string::npos) << log;
  EXPECT_EQ(log.find_first_of("\r\x1b"), std::string::npos) << log;

  set_progress_policy(ProgressPolicy::never);
  std::ostringstream off;
  {
    Progress p(4, "off", true, &off);
    std::this_thread::sleep_for(std::chrono::milliseconds(1050));
    p.advance(1);
  }
  EXPECT_EQ(off.str(), "");
  set_progress_policy(ProgressPolicy::when_tty);
}

}  // namespace

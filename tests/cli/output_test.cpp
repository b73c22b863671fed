// Output plumbing and progress indicator (unit): atomic files appear only on commit, output
// directories change only as a whole, CSV values round-trip at the requested precision, JSON is
// well-formed and escaped, progress lines.
#include "../loader/test_util.hpp"

#include <pntfuse/runtime/columns.hpp>
#include <pntfuse/runtime/output.hpp>
#include <pntfuse/runtime/progress.hpp>

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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

// Every entry under `dir` (recursive, relative), so whole directory states compare.
std::set<std::string> tree(const fs::path& dir) {
  std::set<std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    entries.insert(fs::relative(entry.path(), dir).string());
  return entries;
}

// Files written into `dir` as a run would (through AtomicFile).
void write_result(const fs::path& dir, const std::string& summary, int saved_runs) {
  for (int run = 0; run < saved_runs; ++run) {
    AtomicFile file(dir / kRunsDir / run_file_name(run));
    file.stream() << "t\n";
    file.commit();
  }
  AtomicFile file(dir / kSummaryJson);
  file.stream() << summary;
  file.commit();
}

// Entries beside `dir` that are staging directories of it.
std::size_t staging_dirs_beside(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir.parent_path()))
    n += entry.path().filename().string().rfind("." + dir.filename().string() + ".pntfuse-staging-", 0) == 0;
  return n;
}

TEST(OutputTransaction, ReplacesTheRunEntriesAtCommitLeavingNoStaleFilesAndKeepingTheUsers) {
  pntfuse::test::TempDir dir;
  const fs::path target = dir.path() / "result";
  {
    OutputTransaction first(target, false);
    write_result(first.staging(), "first", 5);
    EXPECT_FALSE(fs::exists(target / kSummaryJson));  // nothing under the target before commit
    first.commit(false);
  }
  EXPECT_EQ(pntfuse::test::read_text(target / kSummaryJson), "first");
  EXPECT_EQ(pntfuse::test::read_text(target / kManifestFile).rfind("pntfuse output directory, complete", 0), 0u);
  EXPECT_TRUE(fs::exists(target / kRunsDir / "run_0004.csv"));
  std::ofstream(target / "notes.txt") << "the user's";
  {
    OutputTransaction second(target, false);  // pntfuse's directory: no --force needed
    write_result(second.staging(), "second", 2);
    second.commit(true);
  }
  EXPECT_EQ(tree(target), (std::set<std::string>{kManifestFile, kSummaryJson, "notes.txt", kRunsDir,
                                                 "runs/run_0000.csv", "runs/run_0001.csv"}));
  EXPECT_EQ(pntfuse::test::read_text(target / kSummaryJson), "second");
  EXPECT_EQ(pntfuse::test::read_text(target / "notes.txt"), "the user's");
  const std::string manifest = pntfuse::test::read_text(target / kManifestFile);
  EXPECT_NE(manifest.find("partial"), std::string::npos) << manifest;
  EXPECT_EQ(manifest.substr(manifest.find('\n')), "\nruns\nsummary.json\n") << manifest;  // exactly the entries
  EXPECT_EQ(staging_dirs_beside(target), 0u);
}

TEST(OutputTransaction, WithoutCommitLeavesThePreviousResultWhole) {
  pntfuse::test::TempDir dir;
  const fs::path target = dir.path() / "result";
  {
    OutputTransaction first(target, false);
    write_result(first.staging(), "first", 3);
    first.commit(false);
  }
  const std::set<std::string> before = tree(target);
  {
    OutputTransaction failed(target, false);
    write_result(failed.staging(), "second", 1);
    EXPECT_EQ(staging_dirs_beside(target), 1u);
  }  // e.g. the run threw after writing part of its outputs
  EXPECT_EQ(tree(target), before);
  EXPECT_EQ(pntfuse::test::read_text(target / kSummaryJson), "first");
  EXPECT_EQ(staging_dirs_beside(target), 0u);
  // A run refused before writing anything removes the directory it created.
  { OutputTransaction refused(dir.path() / "new" / "deeper", false); }
  EXPECT_FALSE(fs::exists(dir.path() / "new"));
}

TEST(OutputTransaction, RefusesADirectoryPntfuseDidNotWriteUnlessForced) {
  pntfuse::test::TempDir dir;
  const fs::path target = dir.path() / "mine";
  fs::create_directories(target / kRunsDir);
  std::ofstream(target / "thesis.tex") << "keep";
  std::ofstream(target / kSummaryJson) << "someone else's";
  std::ofstream(target / kRunsDir / "run_0009.csv") << "stale";
  try {
    OutputTransaction refused(target, false);
    FAIL() << "not refused";
  } catch (const OutputPathError& e) {
    EXPECT_NE(std::string(e.what()).find("is not empty and was not written by pntfuse"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  EXPECT_EQ(staging_dirs_beside(target), 0u);
  {
    OutputTransaction forced(target, true);
    write_result(forced.staging(), "ours", 1);
    forced.commit(false);
  }
  EXPECT_EQ(tree(target), (std::set<std::string>{kManifestFile, kSummaryJson, "thesis.tex", kRunsDir, "runs/run_0000.csv"}));
  EXPECT_EQ(pntfuse::test::read_text(target / "thesis.tex"), "keep");
  // An empty directory is anybody's, and one holding only pntfuse's names an older pntfuse's.
  fs::create_directory(dir.path() / "empty");
  EXPECT_NO_THROW(OutputTransaction(dir.path() / "empty", false));
  fs::create_directories(dir.path() / "legacy" / kRunsDir);
  std::ofstream(dir.path() / "legacy" / kSummaryJson) << "{}";
  EXPECT_NO_THROW(OutputTransaction(dir.path() / "legacy", false));
}

TEST(OutputTransaction, ALinkToTheDirectoryStaysALink) {
  pntfuse::test::TempDir dir;
  fs::create_directory(dir.path() / "real");
  fs::create_directory_symlink("real", dir.path() / "link");
  OutputTransaction t(dir.path() / "link", false);
  write_result(t.staging(), "via link", 0);
  t.commit(false);
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link"));
  EXPECT_EQ(pntfuse::test::read_text(dir.path() / "real" / kSummaryJson), "via link");
}

// The working directory cannot be swapped under the user's shell: its entries are replaced one by
// one, the manifest last.
TEST(OutputTransaction, TheWorkingDirectoryIsReplacedInPlace) {
  pntfuse::test::TempDir dir;
  const fs::path target = dir.path() / "cwd";
  fs::create_directory(target);
  const fs::path previous = fs::current_path();
  fs::current_path(target);
  {
    OutputTransaction first(".", false);
    write_result(first.staging(), "first", 3);
    first.commit(false);
  }
  std::ofstream("notes.txt") << "kept";
  {
    OutputTransaction second(".", false);
    write_result(second.staging(), "second", 1);
    second.commit(false);
  }
  fs::current_path(previous);
  EXPECT_EQ(tree(target), (std::set<std::string>{kManifestFile, kSummaryJson, "notes.txt", kRunsDir, "runs/run_0000.csv"}));
  EXPECT_EQ(pntfuse::test::read_text(target / kSummaryJson), "second");
  EXPECT_EQ(staging_dirs_beside(target), 0u);
}

// FIPS 180-4 test vectors, including the two-block and the million-'a' messages.
TEST(Sha256, MatchesTheStandardTestVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("a.bin", std::string(1000000, 'a'));
  EXPECT_EQ(sha256_hex_of_file(file), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_THROW(sha256_hex_of_file(dir.path() / "missing"), std::runtime_error);
}

// Both compressions agree on every length around the block and padding boundaries and on
// unaligned input; the SHA-extension one is checked where the CPU has it.
TEST(Sha256, PortableAndCpuExtensionImplementationsAgree) {
  std::string bytes(1000, '\0');
  std::uint32_t lcg = 12345;
  for (char& c : bytes) c = static_cast<char>((lcg = lcg * 1664525u + 1013904223u) >> 24);
  const bool has_extensions = sha256_implementation() == Sha256Implementation::x86_sha_extensions;
  std::cout << "[ info     ] sha256 uses " << (has_extensions ? "the x86 SHA extensions" : "portable C++") << "\n";
  EXPECT_EQ(sha256_hex("abc", Sha256Implementation::portable),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  for (std::size_t length : {0, 1, 55, 56, 57, 63, 64, 65, 119, 120, 128, 999}) {
    const std::string_view part(bytes.data() + 1, length);  // unaligned start
    const std::string portable = sha256_hex(part, Sha256Implementation::portable);
    EXPECT_EQ(sha256_hex(part), portable) << length;
    if (has_extensions) {
      EXPECT_EQ(sha256_hex(part, Sha256Implementation::x86_sha_extensions), portable) << length;
    }
  }
  if (!has_extensions) {
    EXPECT_THROW(sha256_hex("abc", Sha256Implementation::x86_sha_extensions), std::invalid_argument);
  }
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
  EXPECT_THROW(CsvWriter(exact, {"x"}, 18), std::invalid_argument);
  EXPECT_THROW(CsvWriter(exact, {"x"}, -1), std::invalid_argument);
}

// A row of a column-major matrix (strided) as the writers pass it, and rows of the longest
// values each precision gives: every value whole, in order.
TEST(CsvWriter, WritesMatrixRowsAndLongestValues) {
  Eigen::MatrixXd sigma(2, 3);
  sigma << 1.0, 2.5e-7, 3.0, 4.0, 5.0, -6.125;
  std::ostringstream out;
  CsvWriter csv(out, {"t", "a", "b", "c"});
  for (Eigen::Index r = 0; r < sigma.rows(); ++r) csv.row(10.0 * static_cast<double>(r), sigma.row(r).transpose());
  EXPECT_EQ(out.str(), "t,a,b,c\n0,1,2.5e-07,3\n10,4,5,-6.125\n");

  const std::vector<double> longest(40, -2.2250738585072014e-308);  // 24 chars in the shortest form
  for (int precision : {0, 9, 17}) {
    std::ostringstream text;
    CsvWriter wide(text, std::vector<std::string>(longest.size(), "x"), precision);
    wide.row(longest);
    wide.row(longest);
    char value[40];
    const std::string one = precision == 0
                                ? std::string(value, std::to_chars(value, value + sizeof value, longest[0]).ptr)
                                : std::string(value, std::to_chars(value, value + sizeof value, longest[0],
                                                                   std::chars_format::general, precision).ptr);
    std::string row;
    for (std::size_t i = 0; i < longest.size(); ++i) row += (i ? "," : "") + one;
    std::string header;
    for (std::size_t i = 0; i < longest.size(); ++i) header += i ? ",x" : "x";
    EXPECT_EQ(text.str(), header + "\n" + row + "\n" + row + "\n") << "precision " << precision;
  }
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

// Strings from the command line or a path need not be UTF-8; the JSON must stay valid.
TEST(JsonWriter, ReplacesBytesThatAreNotUtf8) {
  const std::string fffd = "\xef\xbf\xbd";
  EXPECT_EQ(JsonWriter::quote("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9b\xb0"), "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9b\xb0\"");
  EXPECT_EQ(JsonWriter::quote("a\xff" "b"), "\"a" + fffd + "b\"");
  EXPECT_EQ(JsonWriter::quote("\xc3"), "\"" + fffd + "\"");                   // truncated sequence
  EXPECT_EQ(JsonWriter::quote("\xc0\xaf"), "\"" + fffd + fffd + "\"");       // overlong '/'
  EXPECT_EQ(JsonWriter::quote("\xed\xa0\x80"), "\"" + fffd + fffd + fffd + "\"");  // a surrogate
  EXPECT_EQ(JsonWriter::quote("\xf4\x90\x80\x80"), "\"" + fffd + fffd + fffd + fffd + "\"");  // > U+10FFFF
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

// The real pntfuse binary (e2e): --version, --help, plugins, validate and run exit codes and
// messages per SPEC (0 ok, 2 bad input with one `error:` line naming file:line:col and key).
#include "../loader/test_util.hpp"

#include <regex>

namespace {

namespace fs = std::filesystem;
using pntfuse::test::run_command;

const std::string kBinary = PNTFUSE_BINARY;
const fs::path kTestPlugins = PNTFUSE_TEST_PLUGIN_DIR;
const fs::path kBuiltinPlugins = PNTFUSE_BUILTIN_PLUGIN_DIR;

std::string scenario(const std::string& extra_block_line = "    tau: 10") {
  return "name: cli\n"                                              // 1
         "plugin_paths: [" + kTestPlugins.string() + "]\n"          // 2
         "trajectory:\n"                                            // 3
         "  file: truth.csv\n"                                      // 4
         "  duration: 50\n"                                         // 5
         "propagation: {dt: 1}\n"                                   // 6
         "fusion: {strategy: test_filter}\n"                        // 7
         "state_blocks:\n"                                          // 8
         "  - plugin: test_block\n"                                 // 9
         "    label: blk\n"                                         // 10
         "    initial_sigma: 2\n"                                   // 11
         + extra_block_line + "\n"                                  // 12
         "measurements:\n"                                          // 13
         "  - plugin: test_sensor\n"                                // 14
         "    label: sens\n"                                        // 15
         "    sigma: 0.5\n"                                         // 16
         "    interval: 10\n";                                      // 17
}

TEST(Cli, Version) {
  pntfuse::test::TempDir dir;
  const auto r = run_command(kBinary, "--version", dir.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("pntfuse 0.1.0 (plugin API 2, gcc-", 0), 0u) << r.out;
}

TEST(Cli, HelpListsEveryCommandAndHelpCommandShowsOptions) {
  pntfuse::test::TempDir dir;
  const auto r = run_command(kBinary, "--help", dir.path());
  EXPECT_EQ(r.exit_code, 0);
  for (const char* line : {"pntfuse run SCENARIO.yaml [-o OUTDIR] [--set key.path=value ...] [-j N] [-v|-q]",
                           "pntfuse validate SCENARIO.yaml", "pntfuse plugins [--path DIR ...]",
                           "pntfuse --version | --help"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  const auto h = run_command(kBinary, "help run", dir.path());
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("-o, --output DIR"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("-j, --jobs N"), std::string::npos) << h.out;
  const auto none = run_command(kBinary, "", dir.path());
  EXPECT_EQ(none.exit_code, 2);
}

TEST(Cli, UsageErrorsExit2WithOneErrorLine) {
  pntfuse::test::TempDir dir;
  for (const std::string args : {"run", "validate a.yaml b.yaml", "run s.yaml -j x", "frobnicate", "run s.yaml --bogus",
                                 "validate s.yaml -v -q"}) {
    const auto r = run_command(kBinary, args, dir.path());
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err_lines_starting("error: ").size(), 1u) << args << ": " << r.err;
  }
}

TEST(Cli, PluginsListsBuiltInPluginsWithKindsAndVersions) {
  pntfuse::test::TempDir dir;
  const auto r = run_command(kBinary, "plugins", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("  " + kBuiltinPlugins.string() + "\n"), std::string::npos) << r.out;
  std::size_t builtins = 0;
  std::error_code ec;
  for (fs::directory_iterator it(kBuiltinPlugins, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() != ".so") continue;
    ++builtins;
    const std::string name = it->path().stem().string();
    const std::regex row("(^|\\n)" + name +
                         " +(state_block|measurement_processor|fusion_strategy) +[0-9]+\\.[0-9]+\\.[0-9]+ +" +
                         it->path().string());
    EXPECT_TRUE(std::regex_search(r.out, row)) << name << "\n" << r.out << r.err;
  }
  if (builtins == 0) {
    EXPECT_NE(r.out.find("no plugins found"), std::string::npos) << r.out;
  }
  std::cout << "[ info     ] built-in plugins listed: " << builtins << "\n";
}

TEST(Cli, PluginsWithPathListsTestPluginsAndBrokenOnesWithTheirError) {
  pntfuse::test::TempDir dir;
  const auto r = run_command(kBinary, "plugins --path " + kTestPlugins.string(), dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\\ntest_block +state_block +1\\.2\\.3 +" +
                                                  (kTestPlugins / "test_block.so").string())))
      << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\\ntest_filter +fusion_strategy +2\\.0\\.0 ")));
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\\nbad_api_version +BROKEN ")));
  std::size_t test_errors = 0;
  for (const std::string& e : r.err_lines_starting("error: "))
    test_errors += e.find(kTestPlugins.string()) != std::string::npos;
  EXPECT_EQ(test_errors, 5u) << r.err;  // api version, layout, no factory, no destroy, missing symbol
  EXPECT_NE(r.err.find("error: plugin 'bad_api_version' (" + (kTestPlugins / "bad_api_version.so").string()),
            std::string::npos)
      << r.err;
}

// Out-of-tree plugin directories given relative (--path, plugin_paths) are reported absolute,
// like the built-in directory: in `pntfuse plugins` and in summary.json.
TEST(Cli, RelativePluginDirectoriesAreReportedAbsolute) {
  pntfuse::test::TempDir dir;
  const std::string relative = fs::relative(kTestPlugins, dir.path()).string();
  const auto listing = run_command(kBinary, "plugins --path " + relative, dir.path());
  EXPECT_EQ(listing.exit_code, 0) << listing.err;
  EXPECT_NE(listing.out.find("  " + kTestPlugins.string() + "\n"), std::string::npos) << listing.out;
  EXPECT_TRUE(std::regex_search(listing.out, std::regex("\\ntest_block +state_block +1\\.2\\.3 +" +
                                                        (kTestPlugins / "test_block.so").string() + "\\n")))
      << listing.out;

  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  std::string text = scenario();
  text.replace(text.find(kTestPlugins.string()), kTestPlugins.string().size(), relative);
  dir.write("s.yaml", text);
  const auto r = run_command(kBinary, "run -q s.yaml -o results", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string summary = pntfuse::test::read_text(dir.path() / "results" / "summary.json");
  for (const char* plugin : {"test_block", "test_sensor", "test_filter"})
    EXPECT_NE(summary.find("\"file\": \"" + (kTestPlugins / (std::string(plugin) + ".so")).string() + "\""),
              std::string::npos)
        << plugin << "\n" << summary;
}

TEST(Cli, ValidateAcceptsAGoodScenario) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  const auto r = run_command(kBinary, "validate s.yaml", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok: cli (covariance), 1 blocks, 1 measurements, 2 states\n");
  EXPECT_NE(r.err.find("info: scenario 'cli' (covariance)"), std::string::npos) << r.err;
  const auto quiet = run_command(kBinary, "validate -q s.yaml", dir.path());
  EXPECT_EQ(quiet.err, "");
}

TEST(Cli, ValidateRejectsAMisspelledKeyWithFileLineColumn) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario().replace(scenario().find("  duration: 50"), 14, "  duraton: 50"));
  const auto r = run_command(kBinary, "validate s.yaml", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines_starting("error"),
            std::vector<std::string>{"error: s.yaml:5:3: trajectory.duraton: unknown key (did you mean 'duration'?)"});
  // A typo in a plugin's own keys.
  dir.write("p.yaml", scenario("    tua: 10"));
  const auto p = run_command(kBinary, "validate p.yaml", dir.path());
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(p.err_lines_starting("error"),
            std::vector<std::string>{"error: p.yaml:12:5: state_blocks[0].tua: unknown key"});
}

TEST(Cli, ValidateRejectsAnUnknownPluginListingTheSearchPath) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  const auto r = run_command(kBinary, "validate s.yaml --set state_blocks[0].plugin=no_such_block", dir.path(),
                             "PNTFUSE_PLUGIN_PATH=/nonexistent-pntfuse-env-dir");
  EXPECT_EQ(r.exit_code, 2);
  const auto errors = r.err_lines_starting("error: ");
  ASSERT_EQ(errors.size(), 1u) << r.err;
  const std::string& e = errors[0];
  EXPECT_EQ(e.rfind("error: s.yaml:9:5: state_blocks[0].plugin: plugin 'no_such_block' not found; searched: " +
                        kTestPlugins.string() + " (bad_api_version, bad_configure_throws,",
                    0),
            0u)
      << e;
  EXPECT_NE(e.find("test_sensor); /nonexistent-pntfuse-env-dir (no such directory); " + kBuiltinPlugins.string()),
            std::string::npos)
      << e;
}

TEST(Cli, ValidateChecksTheTruthFile) {
  pntfuse::test::TempDir dir;
  dir.write("s.yaml", scenario());
  const auto missing = run_command(kBinary, "validate s.yaml", dir.path());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err_lines_starting("error: truth.csv").size(), 1u) << missing.err;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  const auto too_long = run_command(kBinary, "validate s.yaml --set trajectory.duration=500", dir.path());
  EXPECT_EQ(too_long.exit_code, 2);
  EXPECT_EQ(too_long.err_lines_starting("error: s.yaml:5:3: trajectory.duration: start + duration").size(), 1u)
      << too_long.err;
}

TEST(Cli, RunWritesOutputsAtomically) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  const auto r = run_command(kBinary, "run -q s.yaml -o results", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string csv = pntfuse::test::read_text(dir.path() / "results" / "covariance.csv");
  EXPECT_EQ(csv.rfind("t,blk.a,blk.b\n", 0), 0u) << csv.substr(0, 200);
  for (const auto& entry : fs::directory_iterator(dir.path() / "results"))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  // Without -o: output.dir, default out/<name> beside the scenario.
  const auto d = run_command(kBinary, "run -q s.yaml", dir.path());
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "cli" / "covariance.csv"));
}

}  // namespace

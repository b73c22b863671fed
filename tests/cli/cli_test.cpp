// The real pntfuse binary (e2e): --version, --help, plugins, validate and run exit codes and
// messages per docs/cli.md "Exit codes" (0 ok, 2 bad input with one `error:` line naming
// file:line:col and key).
#include "../loader/test_util.hpp"

#include <regex>
#include <set>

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
  EXPECT_EQ(r.out.rfind("pntfuse 0.1.0 (plugin API 3, gcc-", 0), 0u) << r.out;
}

TEST(Cli, HelpListsEveryCommandAndHelpCommandShowsOptions) {
  pntfuse::test::TempDir dir;
  const auto r = run_command(kBinary, "--help", dir.path());
  EXPECT_EQ(r.exit_code, 0);
  for (const char* line : {"pntfuse run SCENARIO.yaml [-o OUTDIR] [--force] [--set key.path=value ...] [-j N] [-v|-q]",
                           "pntfuse validate SCENARIO.yaml|STUDY.yaml ...", "pntfuse study STUDY.yaml [-o OUTDIR]",
                           "pntfuse plugins [NAME] [--path DIR ...]",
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
  for (const std::string args : {"run", "validate", "run a.yaml b.yaml", "run s.yaml -j x", "frobnicate",
                                 "run s.yaml --bogus", "validate s.yaml -v -q"}) {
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
  EXPECT_EQ(r.exit_code, 1) << r.err;  // broken files listed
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
  EXPECT_EQ(listing.exit_code, 1) << listing.err;  // the directory holds the broken test plugins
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

// Several files: each checked and reported on its own line; exit 2 when any is bad.
TEST(Cli, ValidateChecksEveryFileGivenAndReportsEach) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("good.yaml", scenario());
  dir.write("bad.yaml", scenario("    tua: 10"));
  const auto r = run_command(kBinary, "validate good.yaml bad.yaml missing.yaml good.yaml", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::vector<std::string> errors = r.err_lines_starting("error: ");
  ASSERT_EQ(errors.size(), 2u) << r.err;
  EXPECT_EQ(errors[0].rfind("error: bad.yaml:12:5: state_blocks[0].tua: unknown key", 0), 0u) << errors[0];
  EXPECT_NE(errors[1].find("missing.yaml"), std::string::npos) << errors[1];
  std::size_t oks = 0;
  for (std::size_t at = 0; (at = r.out.find("ok: cli (covariance)", at)) != std::string::npos; ++at) ++oks;
  EXPECT_EQ(oks, 2u) << r.out;
  const auto all_good = run_command(kBinary, "validate good.yaml good.yaml", dir.path());
  EXPECT_EQ(all_good.exit_code, 0) << all_good.err;
}

// One plugin's details; a name not found is bad input with a suggestion.
TEST(Cli, PluginsNameShowsOnePlugin) {
  pntfuse::test::TempDir dir;
  const auto r = run_command(kBinary, "plugins test_block --path " + kTestPlugins.string(), dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const fs::path file = kTestPlugins / "test_block.so";
  const auto sum = run_command("sha256sum", "'" + file.string() + "'", dir.path());
  for (const std::string& line : std::vector<std::string>{"name:     test_block\n", "file:     " + file.string() + "\n", "kind:     state_block\n",
                                 "version:  1.2.3\n", "sha256:   " + sum.out.substr(0, 64) + "\n",
                                 "configuration keys (read by configure()):\n",
                                 "  initial_sigma  number >= 0                        required\n",
                                 "  sigma          number >= 0                        default 0\n",
                                 "  tau            number > 0                         default 100\n"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  const auto typo = run_command(kBinary, "plugins test_blok --path " + kTestPlugins.string(), dir.path());
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.err_lines_starting("error: no plugin 'test_blok' in the search path (did you mean 'test_block'?)").size(), 1u)
      << typo.err;
  const auto broken = run_command(kBinary, "plugins bad_api_version --path " + kTestPlugins.string(), dir.path());
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_NE(broken.out.find("status:   BROKEN"), std::string::npos) << broken.out;
  EXPECT_EQ(broken.err_lines_starting("error: plugin 'bad_api_version'").size(), 1u) << broken.err;
}

// The keys of built-in plugins as their configure() reads them, nested maps included; a processor
// is described beside an inertial block, and where a placeholder value stops configure() it says so.
TEST(Cli, PluginsNameListsConfigurationKeysWithDefaults) {
  pntfuse::test::TempDir dir;
  const auto ins = run_command(kBinary, "plugins pinson15_ned", dir.path());
  EXPECT_EQ(ins.exit_code, 0) << ins.err;
  for (const char* line : {"  imu                          map                                required\n",
                           "  imu.accel_random_walk_sigma  3 numbers >= 0 (or one for all)    required\n",
                           "  imu.gyro_bias_tau            3 numbers > 0 (or one for all)     required\n",
                           "  initial_sigma                -                                  optional\n"})
    EXPECT_NE(ins.out.find(line), std::string::npos) << line << "\n" << ins.out;
  EXPECT_EQ(ins.out.find("stopped"), std::string::npos) << ins.out;
  const auto mag = run_command(kBinary, "plugins magnetic_anomaly", dir.path());
  EXPECT_EQ(mag.exit_code, 0) << mag.err;
  for (const char* line : {"  sigma          number > 0                         required\n",
                           "  interpolation  string                             default bicubic\n",
                           "  ins_block      -                                  optional\n",
                           "  bias_block     -                                  optional\n",
                           "  map            path (relative to the scenario file) required\n",
                           "(configure() stopped at 'map'",
                           "and the host's keys of every entry: plugin, label, interval, active, gate, faults"})
    EXPECT_NE(mag.out.find(line), std::string::npos) << line << "\n" << mag.out;
  const auto ukf = run_command(kBinary, "plugins ukf", dir.path());
  EXPECT_EQ(ukf.exit_code, 0) << ukf.err;
  EXPECT_NE(ukf.out.find("default "), std::string::npos) << ukf.out;
  EXPECT_NE(ukf.out.find("under fusion.options"), std::string::npos) << ukf.out;
}

// Valid but probably not meant: warnings, not errors (exit 0).
TEST(Cli, WarnsAboutAWindowOutsideTheRunAndMissingPluginDirectories) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  std::string text = scenario() + "    active: [{from: 0, to: 20}, {from: 60, to: 90}]\n";  // the run is [0, 50] s
  text.replace(text.find("plugin_paths: ["), 15, "plugin_paths: [nowhere, ");
  dir.write("s.yaml", text);
  for (const char* command : {"validate s.yaml", "run s.yaml -o o --set output.plots=false"}) {
    const auto r = run_command(kBinary, command, dir.path());
    EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.err;
    EXPECT_EQ(r.err_lines_starting("warning: s.yaml:18:5: measurements[0].active[1]: window [60, 90] s lies entirely "
                                   "outside the run [0, 50] s").size(),
              1u)
        << command << "\n" << r.err;
    EXPECT_EQ(r.err_lines_starting("warning: s.yaml:18:5: measurements[0].active[0]").size(), 0u) << r.err;
    EXPECT_EQ(r.err_lines_starting("warning: plugin_paths: nowhere: no such directory").size(), 1u)
        << command << "\n" << r.err;
  }
  const auto listing = run_command(kBinary, "plugins --path /nonexistent-pntfuse", dir.path());
  EXPECT_EQ(listing.err_lines_starting("warning: --path /nonexistent-pntfuse: no such directory").size(), 1u)
      << listing.err;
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
  // The scenario's line and key, and the resolved path.
  EXPECT_EQ(missing.err_lines_starting("error: s.yaml:4:3: trajectory.file: cannot open truth trajectory file '" +
                                       (dir.path() / "truth.csv").string() + "': No such file or directory")
                .size(),
            1u)
      << missing.err;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  const auto too_long = run_command(kBinary, "validate s.yaml --set trajectory.duration=500", dir.path());
  EXPECT_EQ(too_long.exit_code, 2);
  EXPECT_EQ(too_long.err_lines_starting("error: s.yaml:5:3: trajectory.duration: start + duration").size(), 1u)
      << too_long.err;
}

// validate and run share one validation pass (docs/cli.md): every scenario error `run` can
// raise, `validate` raises first, with the same file:line:col and key, and `run` never clamps.
TEST(Cli, ValidateCatchesEveryScenarioErrorRunWouldRaise) {
  pntfuse::test::TempDir dir;
  const std::string mc = (fs::path(PNTFUSE_SOURCE_DIR) / "configs" / "figure8_doppler_lidar_mc.yaml").string();
  struct Case {
    std::string overrides;
    std::string key;     // of the one error line
    std::string expect;  // part of its message
  };
  const std::vector<Case> cases = {
      {"--set propagation.dt=0.015", "propagation.dt", "multiple of the IMU interval"},
      {"--set measurements[1].interval=0.125", "measurements[1].interval", "multiple of the IMU interval"},
      {"--set trajectory.duration=20.005", "trajectory.duration", "run length that is a multiple"},
      {"--set 'measurements[1].active=[{from: 10.005, to: 20}]'", "measurements[1].active", "IMU grid"},
      {"--set trajectory.duration=5000", "trajectory.duration", "start + duration"},
      {"--set trajectory.start=5000", "trajectory.start", "expected a start before the end"},
      {"--set 'state_blocks=[{plugin: fogm, label: b, sigma: 1, tau: 10}]' --set 'measurements=[]'",
       "state_blocks", "exactly one inertial"},
  };
  for (const Case& c : cases) {
    for (const char* command : {"validate", "run -o out"}) {
      const auto r = run_command(kBinary, std::string(command) + " -q " + mc + " " + c.overrides, dir.path());
      EXPECT_EQ(r.exit_code, 2) << command << " " << c.overrides << "\n" << r.err;
      const auto lines = r.err_lines_starting("error: " + mc + ":");
      ASSERT_EQ(lines.size(), 1u) << command << " " << c.overrides << "\n" << r.err;
      EXPECT_NE(lines[0].find(": " + c.key + ": "), std::string::npos) << lines[0];
      EXPECT_NE(lines[0].find(c.expect), std::string::npos) << lines[0];
    }
    EXPECT_FALSE(fs::exists(dir.path() / "out")) << c.overrides;
  }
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

// A run fails after writing all its outputs (here: its figures, refused by the file system as a
// full disk would: a file size limit above every CSV and below a figure's size, with SIGXFSZ
// ignored so that write(2) fails with EFBIG): the previous result stays whole and nothing of the
// new one appears.
TEST(Cli, ALateFailureLeavesThePreviousResultWhole) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  const auto first = run_command(kBinary, "run -q s.yaml -o results --set name=first --set output.plots=false", dir.path());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string summary = pntfuse::test::read_text(dir.path() / "results" / "summary.json");
  std::uintmax_t largest_csv = 0;
  for (const auto& entry : fs::directory_iterator(dir.path() / "results"))
    largest_csv = std::max(largest_csv, fs::file_size(entry.path()));
  const std::string limit = std::to_string(largest_csv + 4096);
  const auto late = run_command(kBinary, "run -q s.yaml -o results --set name=second --set measurements[0].sigma=0.1",
                                dir.path(), "trap '' XFSZ; prlimit --fsize=" + limit);
  EXPECT_EQ(late.exit_code, 1) << late.err;
  EXPECT_NE(late.err.find("figure '"), std::string::npos) << late.err;
  EXPECT_NE(late.err.find("File too large"), std::string::npos) << late.err;
  EXPECT_EQ(pntfuse::test::read_text(dir.path() / "results" / "summary.json"), summary);
  std::set<std::string> entries;
  for (const auto& entry : fs::directory_iterator(dir.path() / "results")) entries.insert(entry.path().filename());
  EXPECT_EQ(entries, (std::set<std::string>{".pntfuse-output", "covariance.csv", "summary.json"}));
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find("pntfuse-staging"), std::string::npos) << entry.path();
}

// Only a directory pntfuse wrote (its .pntfuse-output manifest) or an empty one is replaced
// without --force; --force replaces the pntfuse output names and keeps everything else.
TEST(Cli, ADirectoryPntfuseDidNotWriteIsRefusedWithoutForce) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  fs::create_directory(dir.path() / "thesis");
  dir.write("thesis/chapter1.tex", "keep me");
  const auto refused = run_command(kBinary, "run s.yaml -o thesis", dir.path());
  EXPECT_EQ(refused.exit_code, 2);
  const auto lines = refused.err_lines_starting("error: option -o: output directory thesis is not empty and was not "
                                                "written by pntfuse");
  ASSERT_EQ(lines.size(), 1u) << refused.err;
  EXPECT_NE(lines[0].find("--force"), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(dir.path() / "thesis" / "summary.json"));
  const auto key = run_command(kBinary, "run s.yaml --set output.dir=thesis", dir.path());
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_EQ(key.err_lines_starting("error: --set: output.dir: output directory").size(), 1u) << key.err;
  const auto forced = run_command(kBinary, "run -q s.yaml -o thesis --force --set output.plots=false", dir.path());
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_TRUE(fs::exists(dir.path() / "thesis" / "summary.json"));
  EXPECT_EQ(pntfuse::test::read_text(dir.path() / "thesis" / "chapter1.tex"), "keep me");
  // Marked now: the next run needs no --force.
  const auto again = run_command(kBinary, "run -q s.yaml -o thesis --set output.plots=false", dir.path());
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

// summary.json "provenance": enough to rerun the result exactly.
TEST(Cli, SummaryRecordsTheProvenanceOfTheResult) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  const auto r = run_command(kBinary, "run -q s.yaml -o p -j 3 --set measurements[0].sigma=0.25 --set output.plots=false",
                             dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string summary = pntfuse::test::read_text(dir.path() / "p" / "summary.json");
  const std::size_t at = summary.find("\"provenance\": {");
  ASSERT_NE(at, std::string::npos) << summary;
  const std::string p = summary.substr(at);
  EXPECT_NE(p.find("\"pntfuse_version\": \"0.1.0\""), std::string::npos) << p;
  EXPECT_TRUE(std::regex_search(p, std::regex("\"git\": \"(unknown|[^\"]*[0-9a-f]{7}[^\"]*)\""))) << p;
  EXPECT_NE(p.find("\"command_line\": [\n      \"pntfuse\",\n      \"run\",\n      \"-q\",\n      \"s.yaml\""),
            std::string::npos) << p;
  EXPECT_NE(p.find("\"working_directory\": \"" + fs::canonical(dir.path()).string() + "\""), std::string::npos) << p;
  EXPECT_NE(p.find("\"set\": [\n      \"measurements[0].sigma=0.25\",\n      \"output.plots=false\"\n    ]"),
            std::string::npos) << p;
  EXPECT_TRUE(std::regex_search(p, std::regex("\"start_time_utc\": \"[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z\"")))
      << p;
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  EXPECT_NE(p.find("\"host\": \"" + std::string(host) + "\""), std::string::npos) << p;
  EXPECT_NE(p.find("\"threads\": 3,"), std::string::npos) << p;
  // The document as read (--set applied) and the options with their defaults.
  EXPECT_NE(p.find("\"sigma\": 0.25"), std::string::npos) << p;
  EXPECT_NE(p.find("\"saved_runs\": 20"), std::string::npos) << p;
  EXPECT_NE(p.find("\"half_window\": 2"), std::string::npos) << p;
  // Every plugin file with the digest sha256sum prints.
  for (const char* plugin : {"test_block", "test_sensor", "test_filter"}) {
    const fs::path file = kTestPlugins / (std::string(plugin) + ".so");
    const auto sum = run_command("sha256sum", "'" + file.string() + "'", dir.path());
    ASSERT_EQ(sum.exit_code, 0);
    EXPECT_NE(summary.find("\"file\": \"" + file.string() + "\",\n      \"sha256\": \"" + sum.out.substr(0, 64) + "\""),
              std::string::npos) << plugin << "\n" << summary;
  }
  const auto truth_sum = run_command("sha256sum", "truth.csv", dir.path());
  EXPECT_NE(p.find("\"trajectory_sha256\": \"" + truth_sum.out.substr(0, 64) + "\""), std::string::npos) << p;
}

TEST(Cli, CommandSuggestionsAndOptionRangesSayTheRealRule) {
  pntfuse::test::TempDir dir;
  const auto plto = run_command(kBinary, "plto", dir.path());
  EXPECT_EQ(plto.exit_code, 2);
  EXPECT_NE(plto.err.find("unknown command 'plto' (did you mean 'plot'?)"), std::string::npos) << plto.err;
  const auto width = run_command(kBinary, "plot . --width 20000", dir.path());
  EXPECT_EQ(width.exit_code, 2);
  EXPECT_NE(width.err.find("option --width expects an integer from 200 to 10000, got '20000'"), std::string::npos)
      << width.err;
}

TEST(Cli, UnusableOutputLocationIsBadInputBeforeAnyComputation) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  dir.write("file", "not a directory\n");
  const auto empty = run_command(kBinary, "run s.yaml -o ''", dir.path());
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_EQ(empty.err_lines_starting("error: option -o expects an output directory").size(), 1u) << empty.err;
  const auto below = run_command(kBinary, "run s.yaml -o file/out", dir.path());
  EXPECT_EQ(below.exit_code, 2);
  EXPECT_EQ(below.err_lines_starting("error: option -o: cannot use output directory file/out (file): not a directory")
                .size(),
            1u)
      << below.err;
  const auto key = run_command(kBinary, "run s.yaml --set output.dir=file/x", dir.path());
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_EQ(key.err_lines_starting("error: --set: output.dir: cannot use output directory").size(), 1u) << key.err;
  // A name is not a path: the default directory stays under out/ beside the scenario.
  const auto escape = run_command(kBinary, "run -q s.yaml --set name=../../escape --set output.plots=false", dir.path());
  EXPECT_EQ(escape.exit_code, 0) << escape.err;
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "___.._escape" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir.path().parent_path().parent_path() / "escape"));
  // A label quoted on the command line stays a string in summary.json.
  const auto quoted = run_command(kBinary, "run -q s.yaml -o q --set 'measurements[0].label=\"1e3\"' --set output.plots=false",
                                  dir.path());
  EXPECT_EQ(quoted.exit_code, 0) << quoted.err;
  const std::string summary = pntfuse::test::read_text(dir.path() / "q" / "summary.json");
  EXPECT_NE(summary.find("\"label\": \"1e3\""), std::string::npos) << summary;
}

TEST(Cli, ForcedProgressToAFileHasNoControlCharacters) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", scenario());
  const auto r = run_command(kBinary, "run s.yaml -o o --set output.plots=false", dir.path(), "PNTFUSE_PROGRESS=1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find_first_of("\r\x1b"), std::string::npos) << r.err;
}

}  // namespace

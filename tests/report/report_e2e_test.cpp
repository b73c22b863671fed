// End-to-end tests of plotting: a 3-hour Monte Carlo output (the size of the Ottawa run) drawn
// completely; the `pntfuse plot` / `pntfuse compare` commands and their exit codes; the report
// opened by a headless Chromium when one is installed.
#include "fixtures.hpp"

#include <pntfuse/runtime/report.hpp>

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>

using namespace pntfuse::runtime;
using namespace report_test;

namespace {

struct Result {
  int exit_code;
  std::string out, err;
};

// Runs a shell command line; stdout and stderr captured separately.
Result shell(const std::string& command, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const int status =
      std::system((command + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
}

#if defined(PNTFUSE_BINARY) && defined(PNTFUSE_SOURCE_DIR)
const std::string kPntfuse = PNTFUSE_BINARY;
const fs::path kSourceDir = PNTFUSE_SOURCE_DIR;
#else
const std::string kPntfuse;
const fs::path kSourceDir;
#endif

#define REQUIRE_CLI() \
  if (kPntfuse.empty()) GTEST_SKIP() << "the pntfuse host is not part of this build"

}  // namespace

// The size of the Ottawa run in Monte Carlo mode. How fast it is drawn is measured by
// bench/report (bench_report), not asserted here.
TEST(ReportLarge, ThreeHourMonteCarloRunDrawsEveryFigureAndTheReport) {
  TempDir tmp;
  FixtureOptions o;
  o.rows = 10801;  // 3 h at 1 s
  o.gps_off_from_s = 7200;
  o.monte_carlo = true;
  o.saved_runs = 20;
  o.error_budget = true;
  write_run(tmp.path(), o);
  const PlotResult r = plot_run(tmp.path(), PlotOptions{});
  EXPECT_EQ(r.figures.size(), 8u);
  for (const auto& f : r.figures) {
    const PngInfo png = png_info(f);
    EXPECT_TRUE(png.signature_ok && png.iend) << f;
    EXPECT_EQ(png.width, 1200u) << f;
    EXPECT_EQ(png.height, 900u) << f;
  }
  const std::string html = read_text(r.html);
  std::size_t images = 0;
  for (std::size_t p = html.find("<img"); p != std::string::npos; p = html.find("<img", p + 1))
    ++images;
  EXPECT_EQ(images, r.figures.size());
  EXPECT_NE(html.find("Monte Carlo: 20 runs stored, 20 drawn."), std::string::npos);
}

TEST(ReportCli, PlotAndCompareExitCodes) {
  REQUIRE_CLI();
  TempDir nav, tac, other, out, scratch;
  FixtureOptions o;
  o.name = "nav-grade";
  write_run(nav.path(), o);
  o.name = "tactical";
  o.scale = 8.0;
  write_run(tac.path(), o);
  o.map_bias = false;
  write_run(other.path(), o);

  Result r = shell(kPntfuse + " plot '" + nav.path().string() + "' --format svg -q", scratch.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(nav.path() / "plots/ins_pos.svg"));
  EXPECT_TRUE(fs::exists(nav.path() / "report.html"));

  r = shell(kPntfuse + " plot '" + (nav.path() / "missing").string() + "'", scratch.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.err;

  // The figures are drawn in-process: no program on PATH is needed.
  fs::remove_all(nav.path() / "plots");
  r = shell("PATH=/nonexistent " + kPntfuse + " plot '" + nav.path().string() + "' -q",
            scratch.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(nav.path() / "plots/ins_pos.png"));

  r = shell(kPntfuse + " compare '" + nav.path().string() + "' '" + tac.path().string() +
                "' -o '" + out.path().string() + "' -q",
            scratch.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out.path() / "plots/compare_ins_pos.png"));
  EXPECT_TRUE(fs::exists(out.path() / "report.html"));

  r = shell(kPntfuse + " compare '" + nav.path().string() + "' '" + other.path().string() +
                "' -o '" + out.path().string() + "'",
            scratch.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: cannot compare: the runs have different state sets: run 'tactical' (" +
                       other.path().string() +
                       ") lacks map_bias.value (select states present in every run with "
                       "--states)\n");

  r = shell(kPntfuse + " compare '" + nav.path().string() + "' '" + other.path().string() +
                "' -o '" + out.path().string() + "' --states 'ins.pos_*,ins.vel_*' -q",
            scratch.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out.path() / "plots/compare_ins_vel.png"));

  r = shell(kPntfuse + " compare '" + nav.path().string() + "'", scratch.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("at least two"), std::string::npos) << r.err;
  r = shell(kPntfuse + " plot '" + nav.path().string() + "' --format jpeg", scratch.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("expected png or svg, found 'jpeg'"), std::string::npos) << r.err;
}

// Real runs (thesis Figure 9: navigation- vs tactical-grade IMU alone on the figure-eight):
// `pntfuse run` draws the figures itself (with nothing on PATH too), `output.plots=false` draws
// none, and the report's key numbers agree with summary.json, which the run modes compute
// independently of the CSV this library reads.
TEST(ReportCli, RealRunsNavGradeVersusTactical) {
  REQUIRE_CLI();
  const fs::path configs = kSourceDir / "configs";
  const fs::path plugins = fs::path(kPntfuse).parent_path().parent_path() / "lib/pntfuse/plugins";
  if (!fs::exists(plugins / "pinson15_ned.so") || !fs::exists(plugins / "ekf.so"))
    GTEST_SKIP() << "pinson15_ned/ekf plugins not built";
  TempDir out, scratch;
  const fs::path nav = out.path() / "nav", tac = out.path() / "tac", off = out.path() / "off",
                 bare = out.path() / "bare", cmp = out.path() / "cmp";
  Result r = shell(kPntfuse + " run '" + (configs / "figure8_imu_only_hg9900.yaml").string() +
                       "' -o '" + nav.string() + "'",
                   scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("plots: 5 figures"), std::string::npos) << r.err;
  for (const char* f : {"ins_pos", "ins_vel", "ins_tilt", "ins_accel_bias", "ins_gyro_bias"}) {
    const PngInfo png = png_info(nav / "plots" / (std::string(f) + ".png"));
    EXPECT_TRUE(png.signature_ok && png.iend) << f;
    EXPECT_EQ(png.width, 1200u);
    EXPECT_EQ(png.height, 900u);
  }
  r = shell(kPntfuse + " run '" + (configs / "figure8_imu_only_hg1700.yaml").string() +
                "' -o '" + tac.string() + "' --set output.plot_format=svg -q",
            scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tac / "plots/ins_pos.svg"));
  r = shell(kPntfuse + " run '" + (configs / "figure8_imu_only_hg9900.yaml").string() +
                "' -o '" + off.string() + "' --set output.plots=false -q",
            scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(off / "covariance.csv"));
  EXPECT_FALSE(fs::exists(off / "plots"));
  EXPECT_FALSE(fs::exists(off / "report.html"));
  r = shell("PATH=/nonexistent " + kPntfuse + " run '" +
                (configs / "figure8_imu_only_hg9900.yaml").string() + "' -o '" + bare.string() +
                "'",
            scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warn"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(bare / "summary.json"));
  EXPECT_TRUE(fs::exists(bare / "plots/ins_pos.png"));

  // Key numbers: 3 x final 1-sigma of summary.json, printed with 4 significant digits.
  const std::string summary = read_text(nav / "summary.json");
  const std::size_t final_at = summary.find("\"final_sigma\"");
  ASSERT_NE(final_at, std::string::npos);
  const std::size_t pos_n_at = summary.find("\"ins.pos_n\":", final_at);
  ASSERT_NE(pos_n_at, std::string::npos);
  const double final_pos_n = std::stod(summary.substr(pos_n_at + 12));
  char cell[64];
  std::snprintf(cell, sizeof cell, "<td>ins.pos_n [m]</td><td class=\"num\">%.4g</td>",
                3.0 * final_pos_n);
  EXPECT_NE(read_text(nav / "report.html").find(cell), std::string::npos) << cell;

  r = shell(kPntfuse + " compare '" + nav.string() + "' '" + tac.string() + "' -o '" +
                cmp.string() + "' --format svg -q",
            scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read_text(cmp / "plots/compare_ins_pos.svg");
  EXPECT_NE(svg.find("figure8-imu-only-hg9900 ±3σ"), std::string::npos);
  EXPECT_NE(svg.find("figure8-imu-only-hg1700 ±3σ"), std::string::npos);
  const std::string html = read_text(cmp / "report.html");
  EXPECT_NE(html.find("final 3σ — figure8-imu-only-hg1700"), std::string::npos);
}

// Width and height from a PNG's IHDR chunk (0 x 0 when it is not a PNG).
std::pair<unsigned, unsigned> png_size(const std::string& png) {
  if (png.size() < 24 || png.compare(1, 3, "PNG") != 0) return {0, 0};
  auto be32 = [&](std::size_t at) {
    unsigned v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(png[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

// Debian's chromium, installed by the test setup (PNTFUSE_BROWSER=1 bash cmake/setup-deps.sh, as
// cmake/run-tests.sh does); skipped where it is missing.
TEST(ReportBrowser, HeadlessChromiumOpensReportWithoutErrors) {
  std::string browser;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const Result which = shell(std::string("command -v ") + name, ".");
    if (which.exit_code == 0 && browser.empty()) browser = which.out.substr(0, which.out.find('\n'));
  }
  if (browser.empty()) GTEST_SKIP() << "no chromium on PATH (apt-get install chromium)";
  TempDir run, profile, scratch;
  write_run(run.path(), FixtureOptions{});
  const PlotResult r = plot_run(run.path(), PlotOptions{});
  const Result b = shell(browser +
                             " --headless --no-sandbox --disable-gpu "
                             "--disable-background-networking --disable-component-update "
                             "--disable-sync --no-first-run --enable-logging=stderr --v=0 "
                             "--user-data-dir='" + profile.path().string() +
                             "' --dump-dom 'file://" + r.html.string() + "'",
                         scratch.path());
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("<h1>fixture-nav</h1>"), std::string::npos) << b.out.substr(0, 500);
  std::size_t images = 0;
  for (std::size_t p = b.out.find("<img"); p != std::string::npos; p = b.out.find("<img", p + 1))
    ++images;
  EXPECT_EQ(images, r.figures.size());
  EXPECT_EQ(b.err.find("CONSOLE"), std::string::npos) << b.err;
  EXPECT_EQ(b.err.find("Uncaught"), std::string::npos) << b.err;
  EXPECT_EQ(b.err.find("net::ERR"), std::string::npos) << b.err;
  EXPECT_NE(b.out.find("<table"), std::string::npos) << "no table rendered";

  // A screenshot at the requested size, with content: the rendered report compresses far worse
  // than an empty page of the same size.
  auto screenshot = [&](const std::string& url, const std::string& name) {
    const Result shot = shell(browser + " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
                                        "--user-data-dir='" + profile.path().string() + "' --window-size=1200,900 "
                                        "--screenshot='" + (scratch.path() / name).string() + "' '" + url + "'",
                              scratch.path());
    EXPECT_EQ(shot.exit_code, 0) << shot.err;
    return read_text(scratch.path() / name);
  };
  const std::string report = screenshot("file://" + r.html.string(), "report.png");
  const std::string blank = screenshot("about:blank", "blank.png");
  EXPECT_EQ(png_size(report), (std::pair<unsigned, unsigned>{1200, 900}));
  EXPECT_EQ(png_size(blank), (std::pair<unsigned, unsigned>{1200, 900}));
  EXPECT_GT(report.size(), 5 * blank.size()) << "report " << report.size() << " B, blank page " << blank.size() << " B";
}

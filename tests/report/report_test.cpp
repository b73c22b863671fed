// Unit tests of the report library: CSV/JSON input, the min/max envelope, units, the figure model
// (numbers checked against the fixture's closed-form sigmas), the renderer (PNG decoded by an
// independent inflater, pixels of the raster primitives, tics and labels of the SVG), the files
// drawn (PNG header/size, well-formed SVG with the requested size and the expected labels), the
// HTML report (self-contained), compare, and the failure paths.
#include "fixtures.hpp"
#include "internal.hpp"

#include <pntfuse/runtime/report.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <regex>

using namespace pntfuse::runtime;
using namespace pntfuse::runtime::report_detail;
using namespace report_test;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct CapturingLogger : pntfuse::Logger {
  mutable std::vector<std::pair<pntfuse::LogLevel, std::string>> messages;
  void log(pntfuse::LogLevel level, const std::string& m) const override {
    messages.emplace_back(level, m);
  }
  bool enabled(pntfuse::LogLevel) const override { return true; }
  std::vector<std::string> at(pntfuse::LogLevel level) const {
    std::vector<std::string> out;
    for (const auto& [l, m] : messages)
      if (l == level) out.push_back(m);
    return out;
  }
};

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ReportInputError& e) {
    return e.what();
  }
  return "<no ReportInputError>";
}

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos)
      out.push_back(e.path().string());
  return out;
}

// Numbers written as <text> in an SVG (tick labels among them).
std::vector<double> svg_numbers(const std::string& svg) {
  std::vector<double> out;
  static const std::regex re(R"(<text[^>]*>\s*(-?[0-9.]+(?:e[-+]?[0-9]+)?)\s*</text>)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back(std::stod((*it)[1]));
  return out;
}

const Panel& panel_named(const std::vector<Figure>& figs, const std::string& title) {
  for (const auto& f : figs)
    for (const auto& p : f.panels)
      if (p.title == title) return p;
  throw std::runtime_error("no panel " + title);
}

double max_of(const std::vector<double>& v) {
  double m = -INFINITY;
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
}

}  // namespace

// ---------------------------------------------------------------- inputs

TEST(ReportCsv, ReadsHeaderAndNumbers) {
  TempDir tmp;
  write_text(tmp.path() / "a.csv", "t,ins.pos_n, b\r\n0,1.5,-2e-3\n\n1, nan ,4\n");
  const Table t = read_numeric_csv(tmp.path() / "a.csv");
  ASSERT_EQ(t.columns, (std::vector<std::string>{"t", "ins.pos_n", "b"}));
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.at("b")[0], -2e-3);
  EXPECT_TRUE(std::isnan(t.at("ins.pos_n")[1]));
  EXPECT_EQ(t.column("missing"), -1);
}

// Every value is the correctly rounded double of its text (what strtod gives), whichever way
// it is written; `keep` reads the first and the named columns and only counts the others.
TEST(ReportCsv, NumbersAreExactAndSelectedColumnsAreRead) {
  TempDir tmp;
  const fs::path f = tmp.path() / "n.csv";
  std::vector<std::string> texts = {
      "0", "-0", "1", "+2.5", "0.00211177804", "5.41346e-05", "-1.5E+3", "1e22", "1e23",
      "123456789012345", "1234567890123456", "0.1", "0.30000000000000004", "9007199254740993",
      "1e-320", "4.9e-324", "1.7976931348623157e308", "2.2250738585072014e-308", ".5", "5.",
      "1e-22", "3.14159265358979323846", "-7e0"};
  std::uint64_t state = 12345;
  for (int i = 0; i < 2000; ++i) {  // %.9g and %.17g of values over many decades
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double mantissa = static_cast<double>(state >> 11) / 9007199254740992.0;
    const double v = (i % 2 ? -1.0 : 1.0) * mantissa * std::pow(10.0, (i % 61) - 30);
    char buf[64];
    std::snprintf(buf, sizeof buf, i % 3 ? "%.9g" : "%.17g", v);
    texts.push_back(buf);
  }
  std::string csv = "t,x,skipped\n";
  for (std::size_t i = 0; i < texts.size(); ++i)
    csv += std::to_string(i) + "," + texts[i] + ",not a number\n";
  write_text(f, csv);
  const Table t = read_numeric_csv(f, {"x"});
  ASSERT_EQ(t.columns, (std::vector<std::string>{"t", "x"}));
  ASSERT_EQ(t.rows(), texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const double expected = std::strtod(texts[i].c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&t.at("x")[i], &expected, sizeof expected), 0)
        << texts[i] << ": " << t.at("x")[i] << " vs " << expected;
  }
  EXPECT_THROW(t.at("skipped"), ReportInputError);
  // Without `keep` every column is read, so the text column is an error.
  EXPECT_EQ(error_of([&] { read_numeric_csv(f); }),
            f.string() + ":2:5: expected a number in column 'skipped', found 'not a number'");
  // A skipped column still counts.
  write_text(f, "t,x,skipped\n0,1,2\n1,2\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f, {"x"}); }),
            f.string() + ":3: expected 3 columns, found 2");
  write_text(f, "t,x,skipped\n0,1,2,3\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f, {"x"}); }),
            f.string() + ":2: expected 3 columns, found 4");
  // Long unread tails (their commas are counted eight bytes at a time): 20 columns, one kept.
  std::string header = "t,x", row = "0,1", wide_row = "1,2", short_row = "2,3";
  for (int c = 2; c < 20; ++c) {
    header += ",c" + std::to_string(c);
    row += ",-1.23456789e-07";
    wide_row += ",,9";  // an empty field and a number: one column too many per two
    if (c < 19) short_row += ",12345678901";
  }
  write_text(f, header + "\n" + row + "\n" + row + "\n");
  EXPECT_EQ(read_numeric_csv(f, {"x"}).rows(), 2u);
  write_text(f, header + "\n" + row + "\n" + short_row + "\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f, {"x"}); }), f.string() + ":3: expected 20 columns, found 19");
  write_text(f, header + "\n" + wide_row + "\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f, {"x"}); }), f.string() + ":2: expected 20 columns, found 38");
}

TEST(ReportCsv, ErrorsNameFileLineAndColumn) {
  TempDir tmp;
  const fs::path f = tmp.path() / "c.csv";
  write_text(f, "t,a,b\n0,1,2\n1,x1,2\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f); }),
            f.string() + ":3:3: expected a number in column 'a', found 'x1'");
  write_text(f, "t,a,b\n0,1\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f); }), f.string() + ":2: expected 3 columns, found 2");
  write_text(f, "t,a\n0,1,2\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f); }), f.string() + ":2: expected 2 columns, found 3");
  write_text(f, "t,a,a\n");
  EXPECT_EQ(error_of([&] { read_numeric_csv(f); }), f.string() + ":1: duplicate column 'a'");
}

TEST(ReportJson, SummaryParsesAndBadJsonNamesLine) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  const RunData run = load_run(tmp.path(), 0);
  EXPECT_EQ(run.name, "fixture-nav");
  EXPECT_EQ(run.mode, "covariance");
  EXPECT_EQ(run.states.size(), 16u);
  write_text(tmp.path() / "summary.json", "{\n  \"a\": [1, 2,\n  \"b\": }\n");
  const std::string e = error_of([&] { load_run(tmp.path(), 0); });
  EXPECT_NE(e.find((tmp.path() / "summary.json").string() + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
}

TEST(ReportJson, OutagesAreTheComplementOfActiveWindowsAndExplicitOutages) {
  TempDir tmp;
  FixtureOptions o;  // gps active [0, 300], run [0, 600]
  write_run(tmp.path(), o);
  RunData run = load_run(tmp.path(), 0);
  ASSERT_EQ(run.shades.size(), 1u);
  EXPECT_EQ(run.shades[0].label, "gps");
  EXPECT_DOUBLE_EQ(run.shades[0].from_s, 300.0);
  EXPECT_DOUBLE_EQ(run.shades[0].to_s, 600.0);

  // Both sources of the same outage give one shade.
  write_text(tmp.path() / "summary.json",
             R"({"sensors": [{"label": "gps", "active": [{"from": 0, "to": 300}]}],
                 "outages": [{"label": "gps", "active": [{"from": 0, "to": 300}]}]})");
  run = load_run(tmp.path(), 0);
  ASSERT_EQ(run.shades.size(), 1u);
  EXPECT_DOUBLE_EQ(run.shades[0].from_s, 300.0);

  write_text(tmp.path() / "summary.json",
             R"({"sensors": [{"label": "gps", "active": [{"from": 100, "to": 200}, [400, 450]]}],
                 "outages": [{"sensor": "dvl", "from": 50, "to": 70}, {"from": 9, "to": 1}]})");
  run = load_run(tmp.path(), 0);
  ASSERT_EQ(run.shades.size(), 4u);
  EXPECT_EQ(run.shades[0].label, "dvl");
  EXPECT_DOUBLE_EQ(run.shades[0].from_s, 50.0);
  EXPECT_DOUBLE_EQ(run.shades[1].to_s, 100.0);   // gps [0, 100]
  EXPECT_DOUBLE_EQ(run.shades[2].from_s, 200.0); // gps [200, 400]
  EXPECT_DOUBLE_EQ(run.shades[3].from_s, 450.0); // gps [450, 600]
  EXPECT_DOUBLE_EQ(run.shades[3].to_s, 600.0);

  write_text(tmp.path() / "summary.json", R"({"outages": {"gps": [{"from": 10, "to": 20}]}})");
  run = load_run(tmp.path(), 0);
  ASSERT_EQ(run.shades.size(), 1u);
  EXPECT_DOUBLE_EQ(run.shades[0].to_s, 20.0);
}

TEST(ReportInput, BadOutputDirectories) {
  TempDir tmp;
  EXPECT_NE(error_of([&] { load_run(tmp.path() / "nope", 0); }).find("not a directory"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_run(tmp.path(), 0); }).find("no covariance.csv or monte_carlo.csv"),
            std::string::npos);
  write_text(tmp.path() / "monte_carlo.csv", "t,ins.pos_n.mean,ins.pos_n.sd\n0,1,2\n");
  EXPECT_EQ(error_of([&] { load_run(tmp.path(), 0); }),
            (tmp.path() / "monte_carlo.csv").string() +
                ":1: column 'ins.pos_n.sd': expected <label>.<state>.mean|std|sigma");
  write_text(tmp.path() / "monte_carlo.csv", "time,a.b.mean\n0,1\n");
  EXPECT_EQ(error_of([&] { load_run(tmp.path(), 0); }),
            (tmp.path() / "monte_carlo.csv").string() + ":1: expected first column 't', found 'time'");
}

// ---------------------------------------------------------------- helpers

TEST(ReportHelpers, EnvelopeKeepsExtremesAndBound) {
  const std::size_t n = 100000;
  std::vector<double> t(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = 0.01 * static_cast<double>(i);
    y[i] = std::fmod(static_cast<double>(i), 97.0);  // saw-tooth
  }
  y[54321] = 500.0;
  y[12345] = -7.0;
  std::vector<double> td, yd;
  envelope_min_max(t, y, t.front(), t.back(), 1000, td, yd);
  EXPECT_LE(td.size(), 2000u);
  EXPECT_GE(td.size(), 1900u);
  EXPECT_DOUBLE_EQ(max_of(yd), 500.0);
  EXPECT_DOUBLE_EQ(*std::min_element(yd.begin(), yd.end()), -7.0);
  for (std::size_t i = 1; i < td.size(); ++i) ASSERT_GT(td[i], td[i - 1]);
  // The spike sits at its own time.
  const auto k = static_cast<std::size_t>(std::max_element(yd.begin(), yd.end()) - yd.begin());
  EXPECT_DOUBLE_EQ(td[k], t[54321]);
  // Every column keeps its saw-tooth peak (96) and trough (0).
  EXPECT_GT(std::count(yd.begin(), yd.end(), 96.0), 900);
  std::vector<double> ts(t.begin(), t.begin() + 50), ys(y.begin(), y.begin() + 50);
  envelope_min_max(ts, ys, ts.front(), ts.back(), 1000, td, yd);
  EXPECT_EQ(yd, ys);
}

// The envelope per pixel column: a peak or trough of a single sample survives wherever it is
// (first, middle or last sample of a column, first or last column); within a column the kept
// samples stay in time order; a series no longer than the pixel width passes unchanged.
TEST(ReportHelpers, EnvelopeKeepsEverySingleSamplePeakAndTroughInTimeOrder) {
  const std::size_t n = 10801, columns = 500;  // 3 h at 1 s on a 500 px plot area
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i);
  // Positions: both ends, a column's first/last sample (column width 21.6 s), arbitrary ones.
  for (std::size_t at : {std::size_t{0}, std::size_t{1}, std::size_t{21}, std::size_t{22},
                         std::size_t{43}, std::size_t{5000}, std::size_t{7777}, n - 2, n - 1}) {
    for (double spike : {1000.0, -1000.0}) {
      std::vector<double> y(n);
      for (std::size_t i = 0; i < n; ++i) y[i] = std::sin(0.003 * static_cast<double>(i));
      y[at] = spike;
      const auto kept = envelope_indices(t, {&y}, t.front(), t.back(), columns);
      EXPECT_LE(kept.size(), 2 * columns);
      EXPECT_NE(std::find(kept.begin(), kept.end(), at), kept.end())
          << "spike " << spike << " at sample " << at << " lost";
      ASSERT_TRUE(std::is_sorted(kept.begin(), kept.end()));
      EXPECT_EQ(std::adjacent_find(kept.begin(), kept.end()), kept.end());
    }
  }
  // Time order within one column: the maximum comes before the minimum here.
  std::vector<double> x{0, 1, 2, 3, 4, 5, 6, 7}, y{0, 9, 1, 2, -9, 3, 0, 0};
  std::vector<double> xo, yo;
  envelope_min_max(x, y, 0.0, 8.0, 1, xo, yo);
  EXPECT_EQ(xo, (std::vector<double>{1, 4}));
  EXPECT_EQ(yo, (std::vector<double>{9, -9}));
  // Two columns of four samples: each keeps its own extremes, the second column after the first.
  y = {5, 1, 7, 3, -2, 0, 4, 8};
  envelope_min_max(x, y, 0.0, 8.0, 2, xo, yo);
  EXPECT_EQ(xo, (std::vector<double>{1, 2, 4, 7}));
  EXPECT_EQ(yo, (std::vector<double>{1, 7, -2, 8}));
  // A band: the extremes of both edges, in time order (up to four samples per column).
  const std::vector<double> hi{5, 6, 9, 6, 5, 6, 5, 6}, lo{0, 1, 0, 1, -3, 1, 0, 1};
  const auto band = envelope_indices(x, {&hi, &lo}, 0.0, 8.0, 1);
  EXPECT_EQ(band, (std::vector<std::size_t>{0, 1, 2, 4}));
  // NaN points are not extremes (a line skips them); a column of NaN only keeps nothing.
  y = {NAN, 2, NAN, 1, NAN, NAN, NAN, NAN};
  envelope_min_max(x, y, 0.0, 8.0, 2, xo, yo);
  EXPECT_EQ(xo, (std::vector<double>{1, 3}));
  // No longer than the pixel width: unchanged, NaN and uneven spacing included.
  const std::vector<double> xs{0.0, 0.1, 0.2, 5.0, 5.01, 9.0}, ys{3, NAN, -1, 4, 4, 2};
  envelope_min_max(xs, ys, 0.0, 9.0, 6, xo, yo);
  EXPECT_EQ(xo, xs);
  ASSERT_EQ(yo.size(), ys.size());
  for (std::size_t i = 0; i < ys.size(); ++i)
    EXPECT_TRUE(yo[i] == ys[i] || (std::isnan(yo[i]) && std::isnan(ys[i]))) << i;
  envelope_min_max(xs, ys, 0.0, 9.0, 1000, xo, yo);
  EXPECT_EQ(xo, xs);
}

TEST(ReportHelpers, EnvelopeColumnsCoverThePlotAreaOfAPanel) {
  PlotOptions opt;  // 1200 px wide; 11 + 3 characters of margin at 8 px in the PNGs
  EXPECT_GE(envelope_columns(opt, 1), 1200u - 14u * 8u);
  EXPECT_LE(envelope_columns(opt, 1), 1200u);
  EXPECT_GE(envelope_columns(opt, 2), 600u - 14u * 8u);
  EXPECT_LE(envelope_columns(opt, 2), 600u);
  opt.width_px = 500;
  EXPECT_LE(envelope_columns(opt, 2), 250u);
}

TEST(ReportHelpers, UnitsAndGroups) {
  const double deg_per_hour_rad_s = kPi / 180.0 / 3600.0;
  EXPECT_NEAR(unit_for_state("gyro_bias_x").per_si * deg_per_hour_rad_s, 1.0, 1e-12);
  EXPECT_EQ(unit_for_state("gyro_bias_z").symbol, "°/h");
  EXPECT_NEAR(unit_for_state("accel_bias_y").per_si * 1e-3 * 9.80665, 1000.0, 1e-9);  // 1 mg
  EXPECT_EQ(unit_for_state("accel_bias_y").symbol, "µg");
  EXPECT_NEAR(unit_for_state("tilt_d").per_si * 1e-3, 1.0, 1e-15);
  EXPECT_EQ(unit_for_state("tilt_d").symbol, "mrad");
  EXPECT_EQ(unit_for_state("pos_n").symbol, "m");
  EXPECT_EQ(unit_for_state("vel_e").symbol, "m/s");
  EXPECT_EQ(unit_for_state("value").per_si, 1.0);
  EXPECT_EQ(state_group("pos_n"), "pos");
  EXPECT_EQ(state_group("value_3"), "value");
  EXPECT_EQ(state_group("gyro_bias_z"), "gyro_bias");
  EXPECT_EQ(state_group("scale_factor_x"), "scale_factor");
  EXPECT_EQ(state_group("clock_bias"), "clock_bias");
  EXPECT_EQ(split_state("a.b.pos_n"), std::make_pair(std::string("a.b"), std::string("pos_n")));
  EXPECT_EQ(base64("Man"), "TWFu");
  EXPECT_EQ(base64("Ma"), "TWE=");
  EXPECT_EQ(base64("M"), "TQ==");
  EXPECT_EQ(html_escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
  EXPECT_EQ(parse_plot_format("svg"), PlotFormat::svg);
  EXPECT_THROW(parse_plot_format("jpeg"), std::invalid_argument);
}

// ---------------------------------------------------------------- figure model

TEST(ReportFigures, CovarianceEnvelopesInDisplayUnits) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  const RunData run = load_run(tmp.path(), 0);
  const auto figs = run_figures(run, PlotOptions{});
  std::vector<std::string> names;
  for (const auto& f : figs) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"ins_pos", "ins_vel", "ins_tilt", "ins_accel_bias",
                                             "ins_gyro_bias", "map_bias_value"}));
  EXPECT_EQ(figs[0].rows, 3);
  EXPECT_EQ(figs[0].xlabel, "time [s]");
  ASSERT_EQ(figs[0].shades.size(), 1u);
  EXPECT_DOUBLE_EQ(figs[0].shades[0].from_s, 300.0);
  // ±3σ in display units: position m, tilt mrad, gyro bias °/h, accel bias µg.
  const double t_end = 600.0;
  const auto& pn = panel_named(figs, "ins.pos_n");
  ASSERT_EQ(pn.lines.size(), 2u);
  EXPECT_NEAR(max_of(pn.lines[0].y), 3.0 * fixture_sigma(o, "ins.pos_n", t_end), 1e-9);
  EXPECT_NEAR(*std::min_element(pn.lines[1].y.begin(), pn.lines[1].y.end()),
              -3.0 * fixture_sigma(o, "ins.pos_n", t_end), 1e-9);
  EXPECT_EQ(pn.ylabel, "pos_n [m]");
  const auto& tilt = panel_named(figs, "ins.tilt_e");
  EXPECT_NEAR(max_of(tilt.lines[0].y), 3e3 * fixture_sigma(o, "ins.tilt_e", 0.0), 1e-9);
  EXPECT_EQ(tilt.ylabel, "tilt_e [mrad]");
  const auto& gyro = panel_named(figs, "ins.gyro_bias_z");
  EXPECT_NEAR(max_of(gyro.lines[0].y),
              3.0 * fixture_sigma(o, "ins.gyro_bias_z", 0.0) * 180.0 / kPi * 3600.0, 1e-12);
  EXPECT_NEAR(max_of(gyro.lines[0].y), 3 * 0.00299, 1e-4);  // HG9900: 0.003 °/h
  const auto& acc = panel_named(figs, "ins.accel_bias_x");
  EXPECT_NEAR(max_of(acc.lines[0].y), 3.0 * 25.0, 0.1);  // 25 µg
}

TEST(ReportFigures, LongSeriesAreDecimatedAndTimeInHours) {
  TempDir tmp;
  FixtureOptions o;
  o.rows = 40001;  // 40000 s
  o.gps_off_from_s = 20000;
  o.map_bias = false;
  write_run(tmp.path(), o);
  const auto figs = run_figures(load_run(tmp.path(), 0), PlotOptions{});
  EXPECT_EQ(figs[0].xlabel, "time [h]");
  EXPECT_NEAR(figs[0].xrange->second, 40000.0 / 3600.0, 1e-12);
  for (const auto& f : figs)
    for (const auto& p : f.panels)
      for (const auto& l : p.lines)  // at most two samples per pixel column
        ASSERT_LE(l.x.size(), 2 * envelope_columns(PlotOptions{}, f.cols)) << p.title;
  // The envelope's peak survives decimation.
  EXPECT_NEAR(max_of(panel_named(figs, "ins.pos_e").lines[0].y),
              3.0 * fixture_sigma(o, "ins.pos_e", 40000.0), 1e-9);
}

// Every kind of figure draws the envelope: a peak or trough of one sample out of 20001 reaches
// the renderer at its own time in ±3σ (covariance, compare), the Monte Carlo lines (grey runs, mean,
// mean ± 3 std, filter ±3σ) and the error budget's stacked shares.
TEST(ReportFigures, SingleSampleSpikesReachEveryFigure) {
  const std::size_t n = 20001;  // 20000 s: time axis in min
  const std::size_t peak = 12345, trough = 777, budget_spike = 4321;
  auto sigma_n = [&](std::size_t i) { return i == peak ? 50.0 : 1.0 + 0.1 * std::sin(0.01 * i); };
  auto sigma_e = [&](std::size_t i) {
    return i == trough ? 0.001 : 2.0 + 0.1 * std::cos(0.01 * i);
  };
  TempDir cov, mc;
  std::string c = "t,ins.pos_n,ins.pos_e\n", m = "t", r = "t,ins.pos_n,ins.pos_e\n";
  for (const char* st : {"ins.pos_n", "ins.pos_e"})
    for (const char* suffix : {".mean", ".std", ".sigma"}) m += std::string(",") + st + suffix;
  m += "\n";
  std::string a = "t,ins.pos_n,ins.pos_e\n", b = a;
  char buf[256];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%zu,%.9g,%.9g\n", i, sigma_n(i), sigma_e(i));
    c += buf;
    std::snprintf(buf, sizeof buf, "%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", i, sigma_n(i) - 1.0,
                  sigma_n(i), sigma_n(i), sigma_e(i) - 2.0, sigma_e(i), sigma_e(i));
    m += buf;
    std::snprintf(buf, sizeof buf, "%zu,%.9g,%.9g\n", i, i == peak ? 40.0 : std::sin(0.3 * i),
                  i == trough ? -40.0 : std::cos(0.3 * i));
    r += buf;
    a += std::to_string(i) + ",1,1\n";
    b += std::to_string(i) + (i == budget_spike ? ",10,10\n" : ",0.01,0.01\n");
  }
  write_text(cov.path() / "covariance.csv", c);
  write_text(cov.path() / "error_budget.csv",
             "source,state,final_variance,final_share,peak_variance,peak_share\n"
             "a,ins.pos_n,1,0.9999,1,1\na,ins.pos_e,1,0.9999,1,1\n"
             "b,ins.pos_n,1e-4,1e-4,100,0.99\nb,ins.pos_e,1e-4,1e-4,100,0.99\n");
  write_text(cov.path() / "error_budget" / "a.csv", a);
  write_text(cov.path() / "error_budget" / "b.csv", b);
  write_text(mc.path() / "monte_carlo.csv", m);
  write_text(mc.path() / "runs" / "run_0000.csv", r);

  // Has `line` a sample (x, y) (y_low with `low`) at the spike's time?
  auto has = [](const Line& line, std::size_t i, double y, bool low = false) {
    const double x = static_cast<double>(i) / 60.0;
    for (std::size_t k = 0; k < line.x.size(); ++k)
      if (std::abs(line.x[k] - x) < 1e-9 && std::abs((low ? line.y_low[k] : line.y[k]) - y) < 1e-6)
        return true;
    return false;
  };
  const RunData run = load_run(cov.path(), 0);
  const auto figs = run_figures(run, PlotOptions{});
  const auto& pn = panel_named(figs, "ins.pos_n");
  const auto& pe = panel_named(figs, "ins.pos_e");
  EXPECT_TRUE(has(pn.lines[0], peak, 150.0));
  EXPECT_TRUE(has(pn.lines[1], peak, -150.0));
  EXPECT_TRUE(has(pe.lines[0], trough, 0.003));
  EXPECT_TRUE(has(pe.lines[1], trough, -0.003));
  for (const auto& l : pn.lines) EXPECT_LT(l.x.size(), n / 8);  // and it is an envelope
  // Error budget: source b takes 99 % of the variance for one sample.
  const Figure* budget = nullptr;
  for (const auto& f : figs)
    if (f.name == "error_budget_ins") budget = &f;
  ASSERT_NE(budget, nullptr);
  for (const auto& p : budget->panels) {
    ASSERT_EQ(p.lines.size(), 2u) << p.title;
    EXPECT_TRUE(has(p.lines[0], budget_spike, 100.0 / 101.0)) << p.title;        // a: top edge
    EXPECT_TRUE(has(p.lines[1], budget_spike, 100.0 / 101.0, true)) << p.title;  // b: bottom
    EXPECT_LT(p.lines[1].x.size(), n / 8);
  }
  // Compare overlays.
  const std::vector<RunData> two{run, load_run(cov.path(), 0)};
  const auto cmp = compare_figures(two, run.states, PlotOptions{});
  const auto& cn = panel_named(cmp, "ins.pos_n");
  ASSERT_EQ(cn.lines.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(has(cn.lines[k], peak, k % 2 ? -150.0 : 150.0));
  // Monte Carlo: grey run, mean, mean ± 3 std, ±3σ.
  const auto mfigs = run_figures(load_run(mc.path(), 10), PlotOptions{});
  const auto& mn = panel_named(mfigs, "ins.pos_n");
  const auto& me = panel_named(mfigs, "ins.pos_e");
  ASSERT_EQ(mn.lines.size(), 6u);
  EXPECT_TRUE(has(mn.lines[0], peak, 40.0));
  EXPECT_TRUE(has(me.lines[0], trough, -40.0));
  EXPECT_TRUE(has(mn.lines[1], peak, 49.0));
  EXPECT_TRUE(has(mn.lines[2], peak, 49.0 + 150.0));
  EXPECT_TRUE(has(mn.lines[3], peak, 49.0 - 150.0));
  EXPECT_TRUE(has(mn.lines[4], peak, 150.0));
  EXPECT_TRUE(has(mn.lines[5], peak, -150.0));
  EXPECT_TRUE(has(me.lines[4], trough, 0.003));
  for (const auto& l : mn.lines) EXPECT_LT(l.x.size(), n / 8);
}

TEST(ReportFigures, MonteCarloLinesAndErrorBudgetShares) {
  TempDir tmp;
  FixtureOptions o;
  o.monte_carlo = true;
  o.error_budget = true;
  o.map_bias = false;
  write_run(tmp.path(), o);
  PlotOptions opt;
  opt.max_runs_drawn = 3;
  const RunData run = load_run(tmp.path(), opt.max_runs_drawn);
  EXPECT_EQ(run.runs_available, 5u);
  ASSERT_EQ(run.runs.size(), 3u);
  const auto figs = run_figures(run, opt);
  const auto& pn = panel_named(figs, "ins.pos_n");
  // 3 grey runs, mean, mean ± 3 std, ± 3 sigma.
  ASSERT_EQ(pn.lines.size(), 3u + 5u);
  EXPECT_EQ(pn.lines[0].title, "runs (3 of 5 stored)");
  const auto& mc = run.monte_carlo->at("ins.pos_n.std");
  EXPECT_NEAR(max_of(pn.lines[4].y) - max_of(pn.lines[3].y), 3.0 * max_of(mc), 0.05 * max_of(mc));
  EXPECT_NEAR(max_of(pn.lines[6].y), 3.0 * fixture_sigma(o, "ins.pos_n", 600.0), 1e-9);

  // Error budget: final shares 60/30/10 % drawn as cumulative bars, tallest first.
  const Figure* bars = nullptr;
  const Figure* stacked = nullptr;
  for (const auto& f : figs) {
    if (f.name == "error_budget_final") bars = &f;
    if (f.name == "error_budget_ins") stacked = &f;
  }
  ASSERT_TRUE(bars && stacked);
  const auto& bar_lines = bars->panels.at(0).lines;
  ASSERT_EQ(bar_lines.size(), 3u);
  EXPECT_EQ(bar_lines[0].title, "gps.noise");
  EXPECT_EQ(bars->panels[0].xtics.size(), 6u);  // pos and vel states only
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(bar_lines[0].y[i], 100.0, 1e-9);
    EXPECT_NEAR(bar_lines[1].y[i], 90.0, 1e-9);
    EXPECT_NEAR(bar_lines[2].y[i], 60.0, 1e-9);
  }
  // Stacked shares vs time: thirds at t = 0, 60/30/10 at the end.
  ASSERT_EQ(stacked->panels.size(), 6u);
  const auto& bands = stacked->panels[0].lines;
  ASSERT_EQ(bands.size(), 3u);
  EXPECT_NEAR(bands[0].y.front(), 100.0 / 3.0, 1e-6);
  EXPECT_NEAR(bands[0].y.back(), 60.0, 1e-6);
  EXPECT_NEAR(bands[1].y_low.back(), 60.0, 1e-6);
  EXPECT_NEAR(bands[1].y.back(), 90.0, 1e-6);
  EXPECT_NEAR(bands[2].y.back(), 100.0, 1e-6);
}

// derived.csv as a covariance run with output.derived writes it: t, then the 1-σ of each quantity.
void write_derived_csv(const fs::path& dir) {
  std::string csv = "t,horizontal_position,along_track_velocity,heading\n";
  for (int t = 0; t <= 600; ++t)
    csv += std::to_string(t) + "," + std::to_string(1.0 + 0.01 * t) + ",0.1,1e-3\n";
  write_text(dir / "derived.csv", csv);
}

TEST(ReportFigures, DerivedQuantitiesAsThreeSigmaPerUnit) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  write_derived_csv(tmp.path());
  const auto figs = run_figures(load_run(tmp.path(), 0), PlotOptions{});
  std::vector<std::string> names;
  for (const auto& f : figs) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"ins_pos", "ins_vel", "ins_tilt", "ins_accel_bias", "ins_gyro_bias",
                                             "map_bias_value", "derived_position_error", "derived_velocity_error",
                                             "derived_heading"}));
  const auto& horizontal = panel_named(figs, "derived.horizontal_position");
  ASSERT_EQ(horizontal.lines.size(), 2u);
  EXPECT_NEAR(max_of(horizontal.lines[0].y), 3.0 * 7.0, 1e-9);
  EXPECT_NEAR(*std::min_element(horizontal.lines[1].y.begin(), horizontal.lines[1].y.end()), -3.0 * 7.0, 1e-9);
  EXPECT_EQ(horizontal.ylabel, "horizontal_position [m]");
  EXPECT_EQ(panel_named(figs, "derived.along_track_velocity").ylabel, "along_track_velocity [m/s]");
  const auto& heading = panel_named(figs, "derived.heading");
  EXPECT_NEAR(max_of(heading.lines[0].y), 3.0, 1e-9);  // 3 mrad
  EXPECT_EQ(heading.ylabel, "heading [mrad]");
  EXPECT_EQ(figs[6].shades.size(), 1u);  // the GPS outage, as in the states' figures
}

// A study directory by hand: study.json's vary entries and study.csv rows (case, keys, metric,
// pass_m, pass, status, error).
std::vector<Figure> figures_of_study(const fs::path& dir, const std::string& combine, const std::string& vary,
                                     const std::string& key_columns, const std::vector<std::string>& rows) {
  write_text(dir / "study.json", "{\"name\": \"s\", \"combine\": \"" + combine + "\", \"vary\": [" + vary +
                                     "], \"metrics\": [{\"name\": \"m\"}], \"requirements\": [{\"metric\": \"m\", \"max\": 50}]}\n");
  std::string csv = "case," + key_columns + ",m,pass_m,pass,status,error\n";
  for (std::size_t i = 0; i < rows.size(); ++i) csv += std::to_string(i + 1) + "," + rows[i] + "\n";
  write_text(dir / "study.csv", csv);
  return study_figures(dir, parse_json_file(dir / "study.json"));
}

TEST(ReportFigures, StudyHeatmapCellsOnTheGridWithHolesAndFailures) {
  TempDir tmp;
  const auto figs = figures_of_study(
      tmp.path(), "grid",
      R"({"key": "a", "numeric": true, "log": true, "values": ["0.1", "1", "10"]},
         {"key": "b", "numeric": true, "log": false, "values": ["1", "2"]},
         {"key": "imu", "numeric": false, "log": false, "values": ["x"]})",
      "a,b,imu",
      {"0.1,1,x,10,pass,pass,ok,", "1,1,x,20,pass,pass,ok,", "10,1,x,60,fail,fail,ok,",
       "0.1,2,x,11,pass,pass,ok,", "1,2,x,,,,failed,breakdown", "10,2,x,never,fail,fail,ok,"});
  const auto heatmap = std::find_if(figs.begin(), figs.end(), [](const Figure& f) { return f.name == "study_m_over_a_and_b"; });
  ASSERT_NE(heatmap, figs.end());
  ASSERT_EQ(heatmap->panels.size(), 1u);  // one combination of the other key
  const Panel& p = heatmap->panels.front();
  EXPECT_EQ(p.title, "m: imu=x");
  ASSERT_EQ(p.lines.size(), 2u);
  // Scan order, x fastest; the failed case and `never` are holes.
  EXPECT_EQ(p.lines[0].x, (std::vector<double>{0, 1, 2, 0, 1, 2}));
  EXPECT_EQ(p.lines[0].y, (std::vector<double>{0, 0, 0, 1, 1, 1}));
  const auto& z = p.lines[0].y_low;
  ASSERT_EQ(z.size(), 6u);
  EXPECT_EQ(z[0], 10.0);
  EXPECT_EQ(z[3], 11.0);
  EXPECT_TRUE(std::isnan(z[4]) && std::isnan(z[5]));
  EXPECT_EQ(p.lines[0].style.kind, Style::Kind::image);
  EXPECT_EQ(p.lines[1].x, (std::vector<double>{2}));  // the failing case with a value
  EXPECT_EQ(p.xtics.back().second, "10");
  EXPECT_EQ(figs.size(), 3u);  // with m vs a and m vs b; no bars without a sensors key

  TempDir zipped;
  const auto none = figures_of_study(
      zipped.path(), "zip",
      R"({"key": "a", "numeric": true, "log": false, "values": ["1", "2"]},
         {"key": "b", "numeric": true, "log": false, "values": ["1", "2"]})",
      "a,b", {"1,1,10,pass,pass,ok,", "2,2,20,pass,pass,ok,"});
  EXPECT_TRUE(std::none_of(none.begin(), none.end(), [](const Figure& f) { return f.name.find("_over_") != std::string::npos; }));
}

TEST(ReportFigures, StudyBarsPerPairingOnALogAxisWhenFarApart) {
  TempDir tmp;
  // The zipped LiDAR σ is one value twice: not a varied key, so bars rather than a line.
  const auto figs = figures_of_study(
      tmp.path(), "zip",
      R"({"sensors": "sensors", "numeric": false, "log": false, "values": ["gps_only", "both"]},
         {"key": "lidar", "numeric": true, "log": false, "values": ["0.2", "0.2"]})",
      "sensors,lidar", {"gps_only,0.2,1846,fail,fail,ok,", "both,0.2,13.9,pass,pass,ok,"});
  ASSERT_EQ(figs.size(), 1u);
  const Figure& bars = figs.front();
  EXPECT_EQ(bars.name, "study_m_by_sensors");
  EXPECT_TRUE(bars.log_y);
  const Panel& p = bars.panels.front();
  ASSERT_EQ(p.lines.size(), 2u);  // one combination of the other key, the requirement
  EXPECT_EQ(p.lines[0].title, "lidar=0.2");
  EXPECT_EQ(p.lines[0].y, (std::vector<double>{1846, 13.9}));
  EXPECT_EQ(p.lines[0].x, (std::vector<double>{0, 1}));
  EXPECT_EQ(p.lines[1].y, (std::vector<double>{50, 50}));
  EXPECT_EQ(p.xtics[1].second, "both");
  ASSERT_TRUE(p.yrange);
  EXPECT_LT(p.yrange->first, 13.9);
  EXPECT_GT(p.yrange->second, 1846.0);
}

// ---------------------------------------------------------------- files drawn

TEST(ReportPlot, DerivedQuantityFiguresAreDrawnAndInTheReport) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  write_derived_csv(tmp.path());
  PlotOptions opt;
  opt.width_px = 900;
  opt.height_px = 700;
  const PlotResult r = plot_run(tmp.path(), opt);
  ASSERT_EQ(r.figures.size(), 9u);
  const std::string html = read_text(r.html);
  for (const char* name : {"derived_position_error", "derived_velocity_error", "derived_heading"}) {
    const fs::path f = tmp.path() / "plots" / (std::string(name) + ".png");
    ASSERT_TRUE(fs::exists(f)) << f;
    const PngInfo png = png_info(f);
    EXPECT_TRUE(png.signature_ok && png.iend) << f;
    EXPECT_EQ(png.width, 900u) << f;
    EXPECT_EQ(png.height, 700u) << f;
    EXPECT_GT(png.ink, 0.05) << f;  // axes, labels and the ±3σ lines
    EXPECT_NE(html.find("<figure id=\"" + std::string(name) + "\"><img alt=\""), std::string::npos) << name;
  }
}

TEST(ReportPlot, PngFiguresHaveRequestedSizeAndContent) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  PlotOptions opt;
  opt.width_px = 900;
  opt.height_px = 700;
  CapturingLogger log;
  const PlotResult r = plot_run(tmp.path(), opt, log);
  ASSERT_EQ(r.figures.size(), 6u);
  for (const auto& f : r.figures) {
    ASSERT_TRUE(fs::exists(f)) << f;
    EXPECT_EQ(f.parent_path(), tmp.path() / "plots");
    const PngInfo png = png_info(f);
    EXPECT_TRUE(png.signature_ok) << f;
    EXPECT_TRUE(png.iend) << f;
    EXPECT_EQ(png.width, 900u) << f;
    EXPECT_EQ(png.height, 700u) << f;
    EXPECT_GT(png.ink, 0.05) << f;  // axes, labels, the ±3σ lines and the outage shades
  }
  EXPECT_TRUE(leftovers(tmp.path()).empty());
  EXPECT_TRUE(log.at(pntfuse::LogLevel::warn).empty()) << log.at(pntfuse::LogLevel::warn).front();
  ASSERT_EQ(log.at(pntfuse::LogLevel::info).size(), 1u);
  EXPECT_NE(log.at(pntfuse::LogLevel::info)[0].find("plots: 6 figures"), std::string::npos);
}

TEST(ReportPlot, DifferentInputsGiveDifferentImagesSameInputsTheSame) {
  TempDir a, b, c;
  FixtureOptions o;
  write_run(a.path(), o);
  write_run(c.path(), o);
  o.scale = 2.0;
  o.gps_off_from_s = 200.0;
  write_run(b.path(), o);
  PlotOptions opt;
  opt.write_html = false;
  opt.width_px = 500;  // small figures: faster
  opt.height_px = 400;
  plot_run(a.path(), opt);
  plot_run(b.path(), opt);
  plot_run(c.path(), opt);
  EXPECT_FALSE(fs::exists(a.path() / "report.html"));
  const std::string pa = read_text(a.path() / "plots/ins_pos.png");
  EXPECT_NE(pa, read_text(b.path() / "plots/ins_pos.png"));
  EXPECT_EQ(pa, read_text(c.path() / "plots/ins_pos.png"));
}

TEST(ReportPlot, SvgFiguresAreWellFormedWithSizeUnitsAndOutages) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  PlotOptions opt;
  opt.format = PlotFormat::svg;
  opt.width_px = 1000;
  opt.height_px = 800;
  const PlotResult r = plot_run(tmp.path(), opt);
  ASSERT_EQ(r.figures.size(), 6u);
  for (const auto& f : r.figures) {
    EXPECT_EQ(f.extension(), ".svg");
    const std::string svg = read_text(f);
    std::string why;
    EXPECT_TRUE(xml_well_formed(svg, &why)) << f << ": " << why;
    const auto root = svg.find("<svg");
    ASSERT_NE(root, std::string::npos);
    const std::string root_tag = svg.substr(root, svg.find('>', root) - root);
    EXPECT_NE(root_tag.find("width=\"1000\""), std::string::npos) << root_tag;
    EXPECT_NE(root_tag.find("height=\"800\""), std::string::npos) << root_tag;
    EXPECT_NE(svg.find("gps outage"), std::string::npos) << f;
    EXPECT_GT(svg.size(), 20000u);
  }
  const std::string pos = read_text(tmp.path() / "plots/ins_pos.svg");
  EXPECT_NE(pos.find("pos_n [m]"), std::string::npos);
  EXPECT_NE(pos.find("ins.pos_d"), std::string::npos);
  // Tick labels are in display units: gyro ±3σ peaks at 0.009 °/h (not 4.4e-8 rad/s), tilt at
  // 0.66 mrad (not 6.6e-4 rad).
  const auto ticks_in = [](const std::vector<double>& v, double lo, double hi) {
    return std::count_if(v.begin(), v.end(), [&](double x) {
      return std::abs(x) >= lo && std::abs(x) <= hi;
    });
  };
  const auto gyro = svg_numbers(read_text(tmp.path() / "plots/ins_gyro_bias.svg"));
  EXPECT_NE(read_text(tmp.path() / "plots/ins_gyro_bias.svg").find("gyro_bias_x [°/h]"),
            std::string::npos);
  EXPECT_GT(ticks_in(gyro, 0.004, 0.012), 0);
  EXPECT_EQ(ticks_in(gyro, 1e-12, 1e-4), 0);
  const auto tilt = svg_numbers(read_text(tmp.path() / "plots/ins_tilt.svg"));
  EXPECT_GT(ticks_in(tilt, 0.3, 0.8), 0);
  EXPECT_EQ(ticks_in(tilt, 1e-12, 1e-2), 0);
  EXPECT_NE(read_text(tmp.path() / "plots/ins_accel_bias.svg").find("accel_bias_y [µg]"),
            std::string::npos);
}

TEST(ReportPlot, MonteCarloSvgHasGreyRunsAndBothEnvelopes) {
  TempDir tmp;
  FixtureOptions o;
  o.monte_carlo = true;
  o.error_budget = true;
  write_run(tmp.path(), o);
  PlotOptions opt;
  opt.format = PlotFormat::svg;
  const PlotResult r = plot_run(tmp.path(), opt);
  EXPECT_EQ(r.figures.size(), 6u + 2u);
  const std::string svg = read_text(tmp.path() / "plots/ins_vel.svg");
  EXPECT_NE(svg.find("stroke=\"#a8a8a8\""), std::string::npos);  // grey runs
  EXPECT_NE(svg.find("runs (5 of 5 stored)"), std::string::npos);
  EXPECT_NE(svg.find("ensemble mean ±3σ"), std::string::npos);
  EXPECT_NE(svg.find("filter ±3σ"), std::string::npos);
  const std::string bars = read_text(tmp.path() / "plots/error_budget_final.svg");
  for (const char* s : {"ins.velocity_random_walk", "ins.initial_tilt", "gps.noise", "ins.vel_d"})
    EXPECT_NE(bars.find(s), std::string::npos) << s;
  EXPECT_TRUE(fs::exists(tmp.path() / "plots/error_budget_ins.svg"));
  const std::string html = read_text(tmp.path() / "report.html");
  EXPECT_NE(html.find("Monte Carlo: 5 runs stored, 5 drawn."), std::string::npos);
  EXPECT_NE(html.find("data:image/svg+xml;base64,"), std::string::npos);
}

TEST(ReportHtml, SelfContainedWithSummaryAndKeyNumbers) {
  TempDir tmp;
  FixtureOptions o;
  write_run(tmp.path(), o);
  PlotOptions opt;
  opt.width_px = 600;
  opt.height_px = 450;
  const PlotResult r = plot_run(tmp.path(), opt);
  ASSERT_EQ(r.html, tmp.path() / "report.html");
  const std::string html = read_text(r.html);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  std::size_t images = 0;
  for (std::size_t p = html.find("src=\""); p != std::string::npos; p = html.find("src=\"", p + 1)) {
    EXPECT_EQ(html.compare(p, 38, "src=\"data:image/png;base64,iVBORw0KGgo"), 0)
        << html.substr(p, 60);
    ++images;
  }
  EXPECT_EQ(images, r.figures.size());
  std::string why;
  EXPECT_TRUE(xml_well_formed(html.substr(html.find("<html")), &why)) << why;
  for (const char* s : {"<h1>fixture-nav</h1>", "<h2>Sensors</h2>", "wall_time_s", "hg9900",
                        "<h2>IMU (ins)</h2>", "<h2>Outages</h2>", "<summary>updates</summary>"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // Sensor rows: label, plugin, sigma (from the sensor's config), interval, windows, updates.
  EXPECT_NE(html.find("<tr><td>gps</td><td>position</td><td>[10, 10, 10]</td><td>1</td>"
                      "<td>[{from: 0, to: 300}]</td><td>301</td><td>0</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>baro</td><td>altitude</td><td>1.5</td><td>1</td><td>[]</td>"
                      "<td>601</td><td></td></tr>"),
            std::string::npos);
  // IMU in SI and datasheet units: HG9900 ARW 0.002 °/√h, gyro bias 0.003 °/h, 25 µg, VRW.
  EXPECT_NE(html.find("<td>0.002, 0.002, 0.002 °/√h</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.003 °/h</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>25 µg</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.01177 m/s/√h</td>"), std::string::npos);
  // Key numbers: final and max 3σ of position (m) and, in "all states", gyro bias in °/h.
  char buf[64];
  std::snprintf(buf, sizeof buf, "<td>ins.pos_n [m]</td><td class=\"num\">%.4g</td>",
                3.0 * fixture_sigma(o, "ins.pos_n", 600.0));
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  std::snprintf(buf, sizeof buf, "<td>ins.gyro_bias_x [°/h]</td><td class=\"num\">%.4g</td>",
                3.0 * fixture_sigma(o, "ins.gyro_bias_x", 600.0) * 180.0 / kPi * 3600.0);
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
}

// ---------------------------------------------------------------- disabled or failing

TEST(ReportPlot, DisabledDrawsNothing) {
  TempDir tmp;
  write_run(tmp.path(), FixtureOptions{});
  PlotOptions opt;
  opt.enabled = false;
  CapturingLogger log;
  EXPECT_FALSE(plot_run_if_enabled(tmp.path(), opt, log).has_value());
  EXPECT_TRUE(log.messages.empty());
  EXPECT_FALSE(fs::exists(tmp.path() / "plots"));
}

// A figure that cannot be written (a directory stands where its file goes) is named; the others
// are drawn, nothing half-written is left, and no report refers to the missing figure.
TEST(ReportPlot, AFigureThatCannotBeWrittenIsNamedAndLeavesNoPartialFile) {
  TempDir tmp;
  write_run(tmp.path(), FixtureOptions{});
  fs::create_directories(tmp.path() / "plots/ins_vel.png/occupied");
  try {
    plot_run(tmp.path(), PlotOptions{});
    FAIL() << "no PlotError";
  } catch (const PlotError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("figure 'ins_vel'"), std::string::npos) << m;
    EXPECT_NE(m.find((tmp.path() / "plots/ins_vel.png").string()), std::string::npos) << m;
    EXPECT_EQ(m.find("also failed"), std::string::npos) << m;
  }
  EXPECT_TRUE(fs::exists(tmp.path() / "plots/ins_pos.png"));
  EXPECT_TRUE(leftovers(tmp.path()).empty()) << leftovers(tmp.path()).front();
  EXPECT_FALSE(fs::exists(tmp.path() / "report.html"));
}

TEST(ReportPlot, PlotsDirectoryThatIsAFileIsAnError) {
  TempDir tmp;
  write_run(tmp.path(), FixtureOptions{});
  write_text(tmp.path() / "plots", "not a directory\n");
  try {
    plot_run(tmp.path(), PlotOptions{});
    FAIL() << "no PlotError";
  } catch (const PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create " + (tmp.path() / "plots").string()), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "report.html"));
}

// ---------------------------------------------------------------- compare

TEST(ReportCompare, OverlaysRunsWithScenarioNames) {
  TempDir nav, tac, out;
  FixtureOptions o;
  o.name = "nav-grade";
  write_run(nav.path(), o);
  o.name = "tactical";
  o.scale = 10.0;
  write_run(tac.path(), o);
  CompareOptions opt;
  opt.plot.format = PlotFormat::svg;
  const PlotResult r = compare_runs({nav.path(), tac.path()}, out.path(), opt);
  ASSERT_EQ(r.figures.size(), 6u);
  EXPECT_EQ(r.figures[0], out.path() / "plots/compare_ins_pos.svg");
  const std::string svg = read_text(r.figures[0]);
  EXPECT_NE(svg.find("nav-grade ±3σ"), std::string::npos);
  EXPECT_NE(svg.find("tactical ±3σ"), std::string::npos);
  EXPECT_NE(svg.find("gps outage"), std::string::npos);  // same outages in both runs
  const std::string html = read_text(out.path() / "report.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);
  char buf[96];
  std::snprintf(buf, sizeof buf, "<td class=\"num\">%.4g</td>",
                3.0 * fixture_sigma(o, "ins.pos_n", 600.0));  // tactical final 3σ
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  EXPECT_NE(html.find("final 3σ — nav-grade"), std::string::npos);
}

TEST(ReportCompare, DifferentStateSetsFailNamingRunsAndStates) {
  TempDir nav, tac, out;
  FixtureOptions o;
  o.name = "nav-grade";
  write_run(nav.path(), o);
  o.name = "tactical";
  o.map_bias = false;
  write_run(tac.path(), o);
  CompareOptions opt;
  const std::string e = error_of([&] { compare_runs({nav.path(), tac.path()}, out.path(), opt); });
  EXPECT_EQ(e, "cannot compare: the runs have different state sets: run 'tactical' (" +
                   tac.path().string() +
                   ") lacks map_bias.value (select states present in every run with --states)");
  EXPECT_FALSE(fs::exists(out.path() / "plots"));
  opt.states = {"map_*"};
  EXPECT_NE(error_of([&] { compare_runs({nav.path(), tac.path()}, out.path(), opt); })
                .find("run 'tactical'"),
            std::string::npos);
  opt.states = {"nothing.*"};
  EXPECT_EQ(error_of([&] { compare_runs({nav.path(), tac.path()}, out.path(), opt); }),
            "cannot compare: no state matches --states nothing.*");
  EXPECT_NE(error_of([&] { compare_runs({nav.path()}, out.path(), opt); }).find("at least two"),
            std::string::npos);
}

TEST(ReportCompare, StateSelectionComparesCommonStates) {
  TempDir nav, tac, out;
  FixtureOptions o;
  write_run(nav.path(), o);  // same scenario name twice: the legend adds the directory
  o.map_bias = false;
  o.gps_off_from_s = 100.0;
  write_run(tac.path(), o);
  CompareOptions opt;
  opt.states = {"ins.pos_*", "ins.vel_?"};  // '?' is literal: matches nothing
  opt.plot.format = PlotFormat::svg;
  const PlotResult r = compare_runs({nav.path(), tac.path()}, out.path(), opt);
  ASSERT_EQ(r.figures.size(), 1u);
  const std::string svg = read_text(r.figures[0]);
  EXPECT_NE(svg.find("fixture-nav [" + tac.path().string() + "] ±3σ"), std::string::npos);
  EXPECT_EQ(svg.find("outage"), std::string::npos);  // outages differ: not shaded
}

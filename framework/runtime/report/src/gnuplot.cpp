#include "internal.hpp"

#include <pntfuse/runtime/output.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

extern char** environ;

namespace pntfuse::runtime {

GnuplotMissing::GnuplotMissing()
    : std::runtime_error("gnuplot not found; install gnuplot-nox") {}

std::optional<std::filesystem::path> find_gnuplot(const std::string& program) {
  namespace fs = std::filesystem;
  auto executable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (program.find('/') != std::string::npos) {
    if (executable(program)) return fs::absolute(program);
    return std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t pos = 0;
  while (pos <= dirs.size()) {
    std::size_t colon = dirs.find(':', pos);
    if (colon == std::string::npos) colon = dirs.size();
    const std::string dir = dirs.substr(pos, colon - pos);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (executable(candidate)) return candidate;
    pos = colon + 1;
  }
  return std::nullopt;
}

}  // namespace pntfuse::runtime

namespace pntfuse::runtime::report_detail {

fs::path require_gnuplot(const std::string& program) {
  auto found = find_gnuplot(program);
  if (!found) throw GnuplotMissing();
  return *found;
}

namespace {

// A gnuplot single-quoted string ('' is an embedded quote).
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::size_t utf8_length(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);  // beyond what a figure resolves
  return buf;
}

// Outages of up to six sensors: pastel fills behind lines, dark hatching over filled areas.
const char* shade_colour(std::size_t i, bool in_front) {
  static const char* pastel[] = {"#f6c6c6", "#c6dcf6", "#d9f0c6", "#f6e6c6", "#e3c6f6",
                                 "#c6f0ec"};
  static const char* dark[] = {"#202020", "#404080", "#206020", "#806020", "#602080",
                               "#208080"};
  return in_front ? dark[i % 6] : pastel[i % 6];
}

const char* shade_fill(bool in_front) {
  return in_front ? "transparent pattern 5" : "solid 0.6";
}

// A scratch file of the private work directory (no rename needed: nobody else looks there).
void write_scratch(const fs::path& file, const void* data, std::size_t bytes) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr)
    throw PlotError("cannot write " + file.string() + ": " + std::strerror(errno));
  const bool ok = std::fwrite(data, 1, bytes, f) == bytes;
  if (std::fclose(f) != 0 || !ok)
    throw PlotError("cannot write " + file.string() + ": " + std::strerror(errno));
}

// The environment of the gnuplot processes: ours, plus glibc malloc settings (unless set) that
// keep cairo's canvas-sized buffers in the heap instead of a fresh mmap (and page faults) for
// every filled area.
std::vector<std::string> gnuplot_environment() {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
  for (const char* tunable :
       {"MALLOC_MMAP_THRESHOLD_=67108864", "MALLOC_TRIM_THRESHOLD_=268435456"}) {
    const std::string name(tunable, std::strchr(tunable, '=') + 1);
    if (std::none_of(env.begin(), env.end(),
                     [&](const std::string& e) { return e.rfind(name, 0) == 0; }))
      env.emplace_back(tunable);
  }
  return env;
}

std::pair<double, double> auto_range(const Panel& panel) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& line : panel.lines) {
    for (double v : line.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    for (double v : line.y_low)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) return {-1.0, 1.0};
  if (hi - lo <= 1e-300 * std::max(1.0, std::abs(hi))) {
    const double half = hi == 0.0 ? 1.0 : std::abs(hi) * 0.1;
    return {lo - half, hi + half};
  }
  const double margin = 0.05 * (hi - lo);
  return {lo - margin, hi + margin};
}

}  // namespace

Gnuplot::Gnuplot(fs::path program, const PlotOptions& options)
    : program_(std::move(program)), options_(options), environment_(gnuplot_environment()) {
  std::string tmpl = (fs::temp_directory_path() / "pntfuse-plot-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    throw PlotError("cannot create a temporary directory: " + std::string(std::strerror(errno)));
  work_dir_ = tmpl;
}

Gnuplot::~Gnuplot() {
  std::error_code ec;
  fs::remove_all(work_dir_, ec);
}

Gnuplot::Rendered Gnuplot::render(const Figure& figure, const fs::path& out_dir,
                                  std::size_t id) const {
  const std::string data_stem = (work_dir_ / ("fig" + std::to_string(id) + "_")).string();
  const fs::path script_file = work_dir_ / ("fig" + std::to_string(id) + ".gp");
  const fs::path stderr_file = work_dir_ / ("fig" + std::to_string(id) + ".err");
  const fs::path final_file = out_dir / (figure.name + "." + extension(options_.format));
  const fs::path tmp_file = out_dir / ("." + final_file.filename().string() + ".tmp" +
                                       std::to_string(::getpid()));

  // One binary file of doubles per line (x y, or x y y_low for a band): gnuplot reads them
  // without parsing text, and each plot clause opens its own file instead of scanning one
  // file for its `index` block.
  std::vector<double> data;
  std::ostringstream script;
  script << "set encoding utf8\n";
  if (options_.format == PlotFormat::png)
    script << "set terminal pngcairo noenhanced size " << options_.width_px << ","
           << options_.height_px << " font 'DejaVu Sans," << kFontPt
           << "' background rgb 'white'\n";
  else
    script << "set terminal svg noenhanced size " << options_.width_px << ","
           << options_.height_px << " font 'DejaVu Sans," << kFontPt
           << "' background rgb 'white'\n";
  script << "set output " << quoted(tmp_file.string()) << "\n"
         << "set datafile missing 'NaN'\n"
         << "set grid lc rgb '#d8d8d8'\n"
         << "set lmargin " << kLeftMarginChars << "\n"
         << "set format y '%g'\n"
         << "set boxwidth 0.7 absolute\n"
         << "set multiplot layout " << figure.rows << "," << figure.cols << " title "
         << quoted(figure.title) << " font ',11'\n";
  // Right margin wide enough for the longest key entry (in characters of the 9 pt font; keys
  // use 8 pt plus a line sample).
  std::size_t longest = 0;
  for (const auto& panel : figure.panels)
    for (const auto& line : panel.lines) longest = std::max(longest, utf8_length(line.title));
  for (const auto& shade : figure.shades)
    longest = std::max(longest, utf8_length(shade.label + " outage"));
  const int key_margin = std::min(60, static_cast<int>(0.85 * static_cast<double>(longest)) + 9);
  int block = 0;
  for (std::size_t index = 0; index < figure.panels.size(); ++index) {
    const Panel& panel = figure.panels[index];
    // Fixed margins keep the axes of all panels aligned; keys sit in the right margin of the
    // right-hand column only (the left column repeats the same legend).
    const bool right_column = index % static_cast<std::size_t>(figure.cols) ==
                              static_cast<std::size_t>(figure.cols - 1);
    const bool keyed = right_column && std::any_of(panel.lines.begin(), panel.lines.end(),
                                                   [](const Line& l) { return !l.title.empty(); });
    script << "set rmargin " << (right_column ? key_margin : kRightMarginMinChars) << "\n"
           << (keyed ? "set key outside right top box font ',8' spacing 1.1\n" : "unset key\n");
    script << "set title " << quoted(panel.title) << "\n"
           << "set ylabel " << quoted(panel.ylabel) << "\n"
           << "set xlabel " << quoted(figure.xlabel) << "\n";
    script << (figure.log_x ? "set logscale x\n" : "unset logscale x\n");
    script << (figure.log_y ? "set logscale y\n" : "unset logscale y\n");
    if (figure.xrange)
      script << "set xrange [" << num(figure.xrange->first) << ":" << num(figure.xrange->second)
             << "]\n";
    else
      script << "set autoscale x\n";
    const auto yr = panel.yrange ? *panel.yrange : auto_range(panel);
    script << "set yrange [" << num(yr.first) << ":" << num(yr.second) << "]\n";
    if (panel.xtics.empty()) {
      script << "set xtics norotate autofreq\n";
    } else {
      script << "set xtics (";
      for (std::size_t i = 0; i < panel.xtics.size(); ++i)
        script << (i ? ", " : "") << quoted(panel.xtics[i].second) << " "
               << num(panel.xtics[i].first);
      script << ") rotate by -30\n";
    }
    if (panel.ytics.empty()) {
      script << "set ytics autofreq\n";
    } else {
      script << "set ytics (";
      for (std::size_t i = 0; i < panel.ytics.size(); ++i)
        script << (i ? ", " : "") << quoted(panel.ytics[i].second) << " " << num(panel.ytics[i].first);
      script << ")\n";
    }
    // A skipped point would shift an image's remaining cells off its grid.
    if (panel.nan_is_hole) script << "unset datafile missing\n";
    std::vector<std::string> shade_labels;
    std::vector<std::string> plots;
    if (panel.shaded) {
      int object = 1;
      for (const auto& shade : figure.shades) {
        auto it = std::find(shade_labels.begin(), shade_labels.end(), shade.label);
        const std::size_t k = static_cast<std::size_t>(it - shade_labels.begin());
        if (it == shade_labels.end()) shade_labels.push_back(shade.label);
        script << "set object " << object++ << " rect from first " << num(shade.from_s)
               << ", graph 0 to first " << num(shade.to_s) << ", graph 1 "
               << (panel.shades_in_front ? "front" : "behind") << " fc rgb '"
               << shade_colour(k, panel.shades_in_front) << "' fs "
               << shade_fill(panel.shades_in_front) << " noborder\n";
      }
      for (std::size_t k = 0; keyed && k < shade_labels.size(); ++k)
        plots.push_back(std::string("keyentry with boxes fs ") +
                        shade_fill(panel.shades_in_front) + " noborder fc rgb '" +
                        shade_colour(k, panel.shades_in_front) + "' title " +
                        quoted(shade_labels[k] + " outage"));
    }
    for (const auto& line : panel.lines) {
      const bool band = !line.y_low.empty();
      const std::size_t fields = band ? 3 : 2;
      const auto finite_or_nan = [](double v) { return std::isfinite(v) ? v : NAN; };
      data.clear();
      data.reserve(fields * std::max<std::size_t>(line.x.size(), 1));
      for (std::size_t i = 0; i < line.x.size(); ++i) {
        data.push_back(finite_or_nan(line.x[i]));
        data.push_back(finite_or_nan(line.y[i]));
        if (band) data.push_back(finite_or_nan(line.y_low[i]));
      }
      if (line.x.empty()) data.assign(fields, NAN);  // an empty file would be an error
      const fs::path data_file = data_stem + std::to_string(block++) + ".bin";
      write_scratch(data_file, data.data(), data.size() * sizeof(double));
      plots.push_back(quoted(data_file.string()) + " binary format='%" + std::to_string(fields) +
                      "double'" + (band ? " using 1:2:3 " : " using 1:2 ") + line.style +
                      (line.title.empty() ? " notitle" : " title " + quoted(line.title)));
    }
    script << "plot ";
    for (std::size_t i = 0; i < plots.size(); ++i) script << (i ? ", \\\n     " : "") << plots[i];
    script << "\n";
    if (panel.shaded && !figure.shades.empty()) script << "unset object\n";
    if (panel.nan_is_hole) script << "set datafile missing 'NaN'\n";
  }
  script << "unset multiplot\nunset output\n";
  const std::string script_text = script.str();
  write_scratch(script_file, script_text.data(), script_text.size());

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::string program = program_.string(), script_arg = script_file.string();
  char* argv[] = {program.data(), script_arg.data(), nullptr};
  std::vector<char*> envp;
  for (const auto& e : environment_) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, program.c_str(), &actions, nullptr, argv, envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw PlotError("cannot run " + program + ": " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw PlotError("waitpid(gnuplot): " + std::string(std::strerror(errno)));
  }
  std::string err;
  try {
    err = read_file(stderr_file);
  } catch (const ReportInputError&) {
  }
  while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !fs::exists(tmp_file, ec)) {
    fs::remove(tmp_file, ec);
    std::string one_line = err;
    std::replace(one_line.begin(), one_line.end(), '\n', ' ');
    throw PlotError("gnuplot failed on figure '" + figure.name + "' (" +
                    (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                       : std::string("killed by a signal")) +
                    ")" + (one_line.empty() ? "" : ": " + one_line));
  }
  try {
    commit_file(tmp_file, final_file);
  } catch (const std::runtime_error& e) {
    fs::remove(tmp_file, ec);
    throw PlotError(e.what());
  }
  return {final_file, err};
}

}  // namespace pntfuse::runtime::report_detail

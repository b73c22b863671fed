// Truth CSV reader (format: docs/scenario.md "Truth CSV"): one pass over the file held in memory,
// cells parsed with std::from_chars.
#include <pntfuse/runtime/trajectory.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace pntfuse::runtime {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string_view unquote(std::string_view s) {
  s = trim(s);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = trim(s.substr(1, s.size() - 2));
  return s;
}

bool blank(std::string_view line) { return trim(line).empty(); }

// At most kMaxEcho characters of a bad cell go into a message (a 100k-character cell is not
// echoed whole).
constexpr std::size_t kMaxEcho = 200;

std::string echo(std::string_view cell) {
  if (cell.size() <= kMaxEcho) return std::string(cell);
  std::size_t cut = kMaxEcho;
  while (cut > 0 && (static_cast<unsigned char>(cell[cut]) & 0xC0) == 0x80) --cut;
  return std::string(cell.substr(0, cut)) + "... (" + std::to_string(cell.size()) + " characters)";
}

std::string read_file(const std::filesystem::path& file) {
  namespace fs = std::filesystem;
  const std::string what = "truth trajectory file '" + file.string() + "'";
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  // Only regular files: opening a FIFO would block until a writer comes.
  if (st.type() == fs::file_type::directory) throw ConfigError(file.string(), "", what + " is a directory");
  if (st.type() != fs::file_type::regular && st.type() != fs::file_type::not_found && !ec)
    throw ConfigError(file.string(), "", what + " is not a regular file (a FIFO, socket or device?)");
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f)
    throw ConfigError(file.string(), "", "cannot open " + what + ": " +
                                             std::error_code(errno, std::generic_category()).message());
  std::string text;
  const auto size = fs::file_size(file, ec);
  if (!ec) text.resize(size);
  text.resize(std::fread(text.data(), 1, text.size(), f));
  std::array<char, 1 << 16> buffer;  // whatever was appended since file_size
  for (std::size_t n = 0; (n = std::fread(buffer.data(), 1, buffer.size(), f)) > 0;) text.append(buffer.data(), n);
  std::fclose(f);
  return text;
}

// Splits `line` at commas into `cells` (views into line) and their 1-based start columns.
void split(std::string_view line, std::vector<std::string_view>& cells, std::vector<int>& columns) {
  cells.clear();
  columns.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    columns.push_back(static_cast<int>(start) + 1);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

}  // namespace

Trajectory Trajectory::load_csv(const std::filesystem::path& file, const ColumnMapping& columns,
                                const TruthSmoothing& smoothing) {
  const std::string name = file.string();
  const auto& spec = truth_column_names();
  for (const auto& [spec_name, file_name] : columns)
    if (std::find(spec.begin(), spec.end(), spec_name) == spec.end())
      throw ConfigError(name, "columns", "unknown truth column '" + spec_name + "' in the column mapping");
  return from_csv_text(read_file(file), name, columns, smoothing);
}

Trajectory Trajectory::from_csv_text(const std::string& text, const std::string& name,
                                     const ColumnMapping& columns, const TruthSmoothing& smoothing) {
  const auto& spec = truth_column_names();
  std::string_view rest(text);
  if (rest.size() >= 3 && rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);  // UTF-8 BOM
  int line_no = 0;
  auto next_line = [&](std::string_view& line) {
    if (rest.empty()) return false;
    const std::size_t nl = rest.find('\n');
    line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    ++line_no;
    return true;
  };

  std::string_view line;
  bool have_header = false;
  while (next_line(line))
    if (!blank(line)) {
      have_header = true;
      break;
    }
  const std::string all_spec = "t, lat_deg, lon_deg, alt_m, vn, ve, vd, roll_deg, pitch_deg, yaw_deg";
  if (!have_header)
    throw ConfigError(name + ":" + std::to_string(std::max(line_no, 1)), "",
                      "empty file: expected a header row naming the columns " + all_spec);

  std::vector<std::string_view> cells;
  std::vector<int> cell_columns;
  split(line, cells, cell_columns);
  const int header_line = line_no;
  const std::size_t n_cells = cells.size();
  std::string header_list;
  for (std::size_t i = 0; i < n_cells; ++i)
    if (header_list.size() < 1000) header_list += (i ? ", " : "") + echo(unquote(cells[i]));

  std::array<std::size_t, 10> index{};
  for (std::size_t c = 0; c < spec.size(); ++c) {
    const auto mapped = columns.find(spec[c]);
    const std::string wanted = mapped == columns.end() ? spec[c] : mapped->second;
    std::size_t found = n_cells;
    for (std::size_t i = 0; i < n_cells; ++i) {
      if (unquote(cells[i]) != wanted) continue;
      if (found != n_cells)
        throw ConfigError(name + ":" + std::to_string(header_line), spec[c],
                          "column '" + echo(wanted) + "' appears twice in the header");
      found = i;
    }
    if (found == n_cells)
      throw ConfigError(name + ":" + std::to_string(header_line), spec[c],
                        "missing column '" + echo(wanted) + "'" +
                            (wanted == spec[c] ? "" : " (mapped from " + spec[c] + ")") +
                            "; the header has: " + header_list);
    index[c] = found;
  }

  std::vector<TrajectorySample> samples;
  samples.reserve(text.size() / 80 + 1);
  std::vector<int> lines;  // file line of each sample, for the trajectory's own checks
  lines.reserve(samples.capacity());
  std::array<double, 10> value{};
  double previous_t = 0.0;
  while (next_line(line)) {
    if (blank(line)) continue;
    split(line, cells, cell_columns);
    const auto where = [&] { return name + ":" + std::to_string(line_no); };
    if (cells.size() != n_cells)
      throw ConfigError(where(), "", std::string(cells.size() < n_cells ? "short" : "long") +
                                       " row: " + std::to_string(cells.size()) +
                                       " cells, the header has " + std::to_string(n_cells));
    for (std::size_t c = 0; c < spec.size(); ++c) {
      std::string_view cell = trim(cells[index[c]]);
      const auto at_cell = [&] { return where() + ":" + std::to_string(cell_columns[index[c]]); };
      if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
      double v = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size())
        throw ConfigError(at_cell(), spec[c],
                          "expected a number, got '" + echo(trim(cells[index[c]])) + "'");
      if (!std::isfinite(v))
        throw ConfigError(at_cell(), spec[c],
                          "expected a finite number, got '" + echo(trim(cells[index[c]])) + "'");
      value[c] = v;
    }
    if (!samples.empty() && !(value[0] > previous_t))
      throw ConfigError(where(), "t",
                        std::string(value[0] == previous_t ? "duplicated time" : "time goes backwards") +
                            ": t = " + echo(trim(cells[index[0]])) + " s after " +
                            std::to_string(previous_t) + " s; time must be strictly increasing");
    if (std::abs(value[1]) >= 90.0)
      throw ConfigError(where(), "lat_deg", "expected a latitude strictly between -90 and 90 degrees");
    if (std::abs(value[2]) > 360.0)
      throw ConfigError(where(), "lon_deg", "expected a longitude between -360 and 360 degrees, got " +
                                                echo(trim(cells[index[2]])));
    previous_t = value[0];
    lines.push_back(line_no);
    samples.push_back({value[0], value[1] * kDegToRad, value[2] * kDegToRad, value[3],
                       Eigen::Vector3d(value[4], value[5], value[6]),
                       Eigen::Vector3d(value[7], value[8], value[9]) * kDegToRad});
  }
  if (samples.size() < 2)
    throw ConfigError(name + ":" + std::to_string(std::max(line_no, 1)), "",
                      "too few rows: a truth trajectory needs at least 2 data rows, found " +
                                    std::to_string(samples.size()));
  return Trajectory(std::move(samples), smoothing, name, lines);
}

}  // namespace pntfuse::runtime

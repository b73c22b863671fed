#include "internal.hpp"

#include <pntfuse/runtime/output.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace pntfuse::runtime::report_detail {

int Table::column(const std::string& name) const {
  auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

const std::vector<double>& Table::at(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw ReportInputError(file.string() + ": no column '" + name + "'");
  return values[static_cast<std::size_t>(c)];
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ReportInputError(file.string() + ": cannot open: " + std::strerror(errno));
  // One read of the whole file (the CSVs of a 3 h run are tens of MB).
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec) {  // not a regular file: read it as a stream
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw ReportInputError(file.string() + ": cannot read: " + std::strerror(errno));
  return text;
}

namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

// Calls f(line_number, line) for each non-empty line.
template <class F>
void for_each_line(const std::string& text, F&& f) {
  std::size_t pos = 0;
  std::size_t line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    std::string_view line(text.data() + pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") != std::string_view::npos) f(line_no, line);
    pos = end + 1;
  }
}

// Fields separated by ','; a field in double quotes may hold ',' and "" for '"' (study.csv
// errors and list values).
std::vector<std::string> split_fields(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t pos = 0;
  while (true) {
    if (pos < line.size() && line[pos] == '"') {
      std::string field;
      std::size_t i = pos + 1;
      for (; i < line.size(); ++i) {
        if (line[i] != '"') {
          field += line[i];
        } else if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          break;
        }
      }
      fields.push_back(field);
      const std::size_t comma = line.find(',', i);
      if (comma == std::string_view::npos) break;
      pos = comma + 1;
      continue;
    }
    const std::size_t comma = line.find(',', pos);
    fields.push_back(trim(line.substr(pos, comma == std::string_view::npos ? line.size() - pos
                                                                           : comma - pos)));
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return fields;
}

// Clinger's fast path for the decimal numbers the outputs hold (at most 15 significant digits,
// a power of ten within ±22): the exact mantissa times or over an exact power of ten is
// correctly rounded, so the value is the one std::from_chars gives. Returns the end of the
// number, or nullptr for anything else (std::from_chars decides then).
const char* parse_decimal_fast(const char* s, const char* end, double& out) {
  static const double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                  1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                  1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const auto digit = [](char c) { return static_cast<unsigned>(c - '0') < 10u; };
  const bool negative = s < end && *s == '-';
  if (negative) ++s;
  // Every digit goes into the mantissa (leading zeros add nothing); the significant ones are
  // the digits after the leading zeros, counted once at the end.
  std::uint64_t mantissa = 0;
  int digits = 0, leading_zeros = 0, exp10 = 0;
  bool nonzero_seen = false;
  for (; s < end && digit(*s); ++s, ++digits) {
    mantissa = mantissa * 10 + static_cast<unsigned>(*s - '0');
    if (!nonzero_seen) nonzero_seen = *s != '0', leading_zeros += *s == '0';
  }
  if (s < end && *s == '.') {
    for (++s; s < end && digit(*s); ++s, ++digits, --exp10) {
      mantissa = mantissa * 10 + static_cast<unsigned>(*s - '0');
      if (!nonzero_seen) nonzero_seen = *s != '0', leading_zeros += *s == '0';
    }
  }
  if (digits == 0 || digits - leading_zeros > 15) return nullptr;
  if (s < end && (*s == 'e' || *s == 'E')) {
    const char* e = s + 1;
    const bool e_negative = e < end && *e == '-';
    if (e < end && (*e == '-' || *e == '+')) ++e;
    if (e == end || !digit(*e)) return nullptr;
    int value = 0;
    for (; e < end && digit(*e); ++e) value = std::min(value * 10 + (*e - '0'), 100000);
    exp10 += e_negative ? -value : value;
    s = e;
  }
  if (exp10 < -22 || exp10 > 22) return nullptr;
  const double m = static_cast<double>(mantissa);  // exact: below 10^15
  const double v = exp10 < 0 ? m / kPow10[-exp10] : m * kPow10[exp10];
  out = negative ? -v : v;
  return s;
}

// Commas in [p, end), eight bytes at a time.
std::size_t count_commas(const char* p, const char* end) {
  constexpr std::uint64_t kOnes = 0x0101010101010101ull, kHigh = 0x8080808080808080ull;
  std::size_t n = 0;
  for (; p + 8 <= end; p += 8) {
    std::uint64_t word;
    std::memcpy(&word, p, 8);
    const std::uint64_t x = word ^ (kOnes * ',');  // a zero byte where a comma was
    // Exact zero-byte flags (no false positives from borrows): high bit of (x & 0x7f..) + 0x7f..
    const std::uint64_t low = (x & ~kHigh) + ~kHigh;
    const std::uint64_t flags = ~(low | x | ~kHigh) >> 7;  // 1 in each byte that was a comma
    n += static_cast<std::size_t>((flags * kOnes) >> 56);   // the sum of the bytes
  }
  for (; p < end; ++p) n += *p == ',';
  return n;
}

}  // namespace

Table read_numeric_csv(const fs::path& file, const std::vector<std::string>& keep) {
  const std::string text = read_file(file);
  Table table;
  table.file = file;
  bool header = true;
  std::vector<std::string> all_columns;
  std::vector<int> slot;  // per file column: index into table.values, -1 when not kept
  std::size_t last_kept = 0;
  for_each_line(text, [&](std::size_t line_no, std::string_view line) {
    if (header) {
      const std::string where = file.string() + ":" + std::to_string(line_no);
      all_columns = split_fields(line);
      for (std::size_t c = 0; c < all_columns.size(); ++c) {
        if (all_columns[c].empty())
          throw ReportInputError(where + ": empty column name in header (column " +
                                 std::to_string(c + 1) + ")");
        if (std::count(all_columns.begin(), all_columns.begin() + static_cast<long>(c),
                       all_columns[c]) != 0)
          throw ReportInputError(where + ": duplicate column '" + all_columns[c] + "'");
        const bool kept = keep.empty() || c == 0 ||
                          std::find(keep.begin(), keep.end(), all_columns[c]) != keep.end();
        slot.push_back(kept ? static_cast<int>(table.columns.size()) : -1);
        if (kept) table.columns.push_back(all_columns[c]), last_kept = c;
      }
      table.values.assign(table.columns.size(), {});
      // One row per remaining line (blank lines only make this an over-estimate).
      const std::size_t rows = static_cast<std::size_t>(
          std::count(text.begin() + (line.data() - text.data()), text.end(), '\n'));
      for (auto& v : table.values) v.reserve(rows + 1);
      header = false;
      return;
    }
    // Fields are parsed in place; the text is NUL-terminated, so strtod may look past a field
    // (it stops at the comma).
    const char* const row = line.data();
    const char* const row_end = row + line.size();
    const char* p = row;
    const std::size_t n_columns = all_columns.size();
    for (std::size_t c = 0; c < n_columns; ++c) {
      if (c > last_kept) {  // nothing more to read: only check the number of fields
        const std::size_t commas = count_commas(p, row_end);
        if (commas == n_columns - 1 - c) break;
        const std::size_t found = 1 + static_cast<std::size_t>(std::count(row, row_end, ','));
        throw ReportInputError(file.string() + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(n_columns) + " columns, found " +
                               std::to_string(found));
      }
      const char* comma =
          static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(row_end - p)));
      const char* field_end = comma ? comma : row_end;
      if ((c + 1 < n_columns) != (comma != nullptr)) {
        const std::size_t found = 1 + static_cast<std::size_t>(std::count(row, row_end, ','));
        throw ReportInputError(file.string() + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(n_columns) + " columns, found " +
                               std::to_string(found));
      }
      if (slot[c] >= 0) {
        const char* b = p;
        while (b < field_end && (*b == ' ' || *b == '\t')) ++b;
        if (b + 1 < field_end && *b == '+' && b[1] != '-') ++b;  // from_chars rejects '+'
        double v = 0.0;
        const char* end = parse_decimal_fast(b, field_end, v);
        if (end == nullptr) {
          const auto parsed = std::from_chars(b, field_end, v);
          if (parsed.ec == std::errc::result_out_of_range)
            v = std::strtod(b, nullptr);  // ±inf or 0
          end = parsed.ptr;
        }
        const char* q = end;
        while (q < field_end && (*q == ' ' || *q == '\t')) ++q;
        if (end == b || q != field_end) {
          const std::string_view field(p, static_cast<std::size_t>(field_end - p));
          throw ReportInputError(file.string() + ":" + std::to_string(line_no) + ":" +
                                 std::to_string(p - row + 1) + ": expected a number in column '" +
                                 all_columns[c] + "', found '" + trim(field) + "'");
        }
        table.values[static_cast<std::size_t>(slot[c])].push_back(v);
      }
      p = field_end + 1;
    }
  });
  if (header) throw ReportInputError(file.string() + ": empty file, expected a header row");
  return table;
}

std::vector<std::vector<std::string>> read_text_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  for_each_line(read_file(file),
                [&](std::size_t, std::string_view line) { rows.push_back(split_fields(line)); });
  return rows;
}

std::size_t envelope_columns(const PlotOptions& options, int cols) {
  const double panel_px = static_cast<double>(options.width_px) / std::max(cols, 1);
  const double area_px = panel_px - (kLeftMarginChars + kRightMarginMinChars) * kCharPx;
  return static_cast<std::size_t>(std::max(16.0, std::ceil(area_px)));
}

std::vector<std::size_t> envelope_indices(const std::vector<double>& x,
                                          const std::vector<const std::vector<double>*>& ys,
                                          double x_from, double x_to, std::size_t columns) {
  std::size_t n = x.size();
  for (const auto* y : ys) n = std::min(n, y->size());
  std::vector<std::size_t> kept;
  if (n <= columns || columns == 0 || !(x_to > x_from) || !std::isfinite(x_to - x_from)) {
    kept.resize(n);
    for (std::size_t i = 0; i < n; ++i) kept[i] = i;
    return kept;
  }
  kept.reserve(std::min(n, 2 * ys.size() * columns + 2));
  const double per_x = static_cast<double>(columns) / (x_to - x_from);
  const double last = static_cast<double>(columns - 1);
  auto column_of = [&](double xi) {
    const double c = std::floor((xi - x_from) * per_x);
    return c <= 0.0 ? 0.0 : c >= last ? last : c;  // NaN x: NaN, a column of its own
  };
  std::vector<std::size_t> in_column;
  std::size_t begin = 0;
  while (begin < n) {
    // The run of consecutive samples in the same column: [begin, end).
    const double c = column_of(x[begin]);
    std::size_t end = begin + 1;
    while (end < n && column_of(x[end]) == c) ++end;
    in_column.clear();
    for (const auto* series : ys) {
      const std::vector<double>& y = *series;
      std::size_t i_min = n, i_max = n;
      for (std::size_t i = begin; i < end; ++i) {
        if (!std::isfinite(y[i])) continue;
        if (i_min == n || y[i] < y[i_min]) i_min = i;
        if (i_max == n || y[i] > y[i_max]) i_max = i;
      }
      if (i_min == n) continue;  // nothing drawable in this column
      in_column.push_back(i_min);
      in_column.push_back(i_max);
    }
    std::sort(in_column.begin(), in_column.end());
    in_column.erase(std::unique(in_column.begin(), in_column.end()), in_column.end());
    kept.insert(kept.end(), in_column.begin(), in_column.end());
    begin = end;
  }
  return kept;
}

void envelope_min_max(const std::vector<double>& x, const std::vector<double>& y, double x_from,
                      double x_to, std::size_t columns, std::vector<double>& x_out,
                      std::vector<double>& y_out) {
  const auto kept = envelope_indices(x, {&y}, x_from, x_to, columns);
  x_out.resize(kept.size());
  y_out.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    x_out[k] = x[kept[k]];
    y_out[k] = y[kept[k]];
  }
}

void parallel_for(std::size_t n, const std::function<void(std::size_t)>& f) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        f(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const std::size_t threads =
      std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), n);
  std::vector<std::thread> pool;
  for (std::size_t j = 1; j < threads; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

void write_file_atomic(const fs::path& file, const std::string& content) {
  try {
    AtomicFile out(file);
    out.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
    out.commit();
  } catch (const std::exception& e) {
    throw PlotError(std::string("cannot write ") + file.string() + ": " + e.what());
  }
}

std::string base64(const std::string& bytes) {
  static const char* alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += alphabet[v >> 18 & 63];
    out += alphabet[v >> 12 & 63];
    out += alphabet[v >> 6 & 63];
    out += alphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += alphabet[v >> 18 & 63];
    out += alphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? alphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::pair<std::string, std::string> split_state(const std::string& column) {
  const std::size_t dot = column.rfind('.');
  if (dot == std::string::npos) return {"", column};
  return {column.substr(0, dot), column.substr(dot + 1)};
}

TimeAxis time_axis_for(double span_s) {
  if (span_s <= 1200.0) return {1.0, "time [s]"};
  if (span_s <= 36000.0) return {60.0, "time [min]"};
  return {3600.0, "time [h]"};
}

std::string state_group(const std::string& state) {
  static const char* prefixes[] = {"pos_", "vel_", "tilt_", "accel_bias_", "gyro_bias_"};
  for (const char* p : prefixes) {
    if (state.rfind(p, 0) == 0) return std::string(p, std::strlen(p) - 1);
  }
  if (state == "value" || state.rfind("value_", 0) == 0) return "value";
  // Generic: strip a trailing axis or index suffix (_n/_e/_d/_x/_y/_z/_<digits>).
  const std::size_t us = state.rfind('_');
  if (us != std::string::npos && us + 1 < state.size()) {
    const std::string suffix = state.substr(us + 1);
    const bool axis = suffix.size() == 1 && std::strchr("nedxyz", suffix[0]) != nullptr;
    const bool index = std::all_of(suffix.begin(), suffix.end(),
                                   [](char c) { return c >= '0' && c <= '9'; });
    if (axis || index) return state.substr(0, us);
  }
  return state;
}

Unit unit_for_state(const std::string& state) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kStandardGravity = 9.80665;  // m/s² per g (CGPM 1901)
  const std::string group = state_group(state);
  // Derived quantities (derived.csv) are σ of positions, velocities and the heading (tilt_d).
  if (state == "heading") return {"heading", "mrad", 1e3};
  if (state == "position_3d" || state.find("_position") != std::string::npos) return {"position error", "m", 1.0};
  if (state.find("_velocity") != std::string::npos) return {"velocity error", "m/s", 1.0};
  if (group == "pos") return {"position error", "m", 1.0};
  if (group == "vel") return {"velocity error", "m/s", 1.0};
  if (group == "tilt") return {"tilt", "mrad", 1e3};
  if (group == "accel_bias") return {"accel bias", "µg", 1e6 / kStandardGravity};
  if (group == "gyro_bias") return {"gyro bias", "°/h", 180.0 / kPi * 3600.0};
  return {group, "SI", 1.0};
}

}  // namespace pntfuse::runtime::report_detail

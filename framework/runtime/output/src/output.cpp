#include <pntfuse/runtime/output.hpp>

#include <pntfuse/runtime/decimal.hpp>

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace pntfuse::runtime {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path final_path) : final_path_(std::move(final_path)) {
  temp_path_ = final_path_;
  temp_path_ += ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  if (final_path_.has_parent_path()) fs::create_directories(final_path_.parent_path(), ec);
  if (ec)
    throw std::runtime_error("cannot create directory " + final_path_.parent_path().string() +
                             ": " + ec.message());
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + temp_path_.string());
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_path_, ec);
}

void AtomicFile::commit() {
  if (committed_) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw std::runtime_error("error writing " + temp_path_.string());
  std::error_code ec;
  fs::rename(temp_path_, final_path_, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + temp_path_.string() + " to " +
                             final_path_.string() + ": " + ec.message());
  committed_ = true;
}

OutputDirectory::OutputDirectory(fs::path dir) : dir_(std::move(dir)) {
  if (dir_.empty()) throw OutputPathError("expected an output directory, got an empty path");
  const auto fail = [&](const fs::path& at, const std::string& why) {
    throw OutputPathError("cannot use output directory " + dir_.string() +
                          (at == dir_ ? "" : " (" + at.string() + ")") + ": " + why);
  };
  // Walk up to the first existing ancestor, then create the missing ones from the top down.
  std::vector<fs::path> missing;
  fs::path p = dir_.lexically_normal();
  if (p.has_filename() == false && p.has_parent_path()) p = p.parent_path();  // trailing '/'
  std::error_code ec;
  while (!p.empty()) {
    const fs::file_status st = fs::status(p, ec);
    if (st.type() == fs::file_type::not_found) {
      missing.push_back(p);
      p = p.parent_path();
      continue;
    }
    if (ec) fail(p, ec.message());
    if (st.type() != fs::file_type::directory)
      fail(p, p == dir_.lexically_normal() ? "it exists and is not a directory" : "not a directory");
    break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) fail(*it, "cannot create it: " + ec.message());
    created_.push_back(*it);
  }
  // Permission bits say little for root or on a read-only mount: try it.
  const fs::path probe = dir_ / (".pntfuse-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) fail(dir_, "cannot create a file in it: " + std::error_code(errno, std::generic_category()).message());
  std::fclose(f);
  fs::remove(probe, ec);
}

OutputDirectory::~OutputDirectory() {
  if (keep_) return;
  std::error_code ec;
  for (auto it = created_.rbegin(); it != created_.rend(); ++it)
    if (fs::is_empty(*it, ec) && !ec) fs::remove(*it, ec);
}

namespace {

// CSV field quoting (RFC 4180) for header names.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

CsvWriter::CsvWriter(std::ostream& out, std::vector<std::string> header, int precision)
    : out_(out), header_size_(header.size()), precision_(precision) {
  if (header.empty()) throw std::invalid_argument("CsvWriter: empty header");
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) line += (i ? "," : "") + csv_field(header[i]);
  line += '\n';
  out_ << line;
}

void CsvWriter::append(double value) {
  char buf[40];
  char* end = precision_ > 0 ? format_general(value, precision_, buf) : std::to_chars(buf, buf + sizeof buf, value).ptr;
  line_.append(buf, end);
}

void CsvWriter::row(const double* values, std::size_t count) {
  if (count != header_size_)
    throw std::invalid_argument("CsvWriter: row of " + std::to_string(count) + " values for " +
                                std::to_string(header_size_) + " columns");
  line_.clear();
  for (std::size_t i = 0; i < count; ++i) {
    if (i) line_ += ',';
    append(values[i]);
  }
  line_ += '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
}

void CsvWriter::row(double first, const Eigen::Ref<const Eigen::VectorXd>& rest) {
  const std::size_t count = 1 + static_cast<std::size_t>(rest.size());
  if (count != header_size_)
    throw std::invalid_argument("CsvWriter: row of " + std::to_string(count) + " values for " +
                                std::to_string(header_size_) + " columns");
  line_.clear();
  append(first);
  for (Eigen::Index i = 0; i < rest.size(); ++i) {
    line_ += ',';
    append(rest[i]);
  }
  line_ += '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
}

JsonWriter::JsonWriter(std::ostream& out, int indent) : out_(out), indent_(indent) {}

std::string JsonWriter::quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void JsonWriter::newline() {
  out_ << '\n' << std::string(stack_.size() * static_cast<std::size_t>(indent_), ' ');
}

void JsonWriter::before_value() {
  if (stack_.empty()) {
    if (top_written_) throw std::logic_error("JsonWriter: a second top-level value");
    top_written_ = true;
    return;
  }
  Level& level = stack_.back();
  if (level.is_object) {
    if (!have_key_) throw std::logic_error("JsonWriter: value in an object without a key");
    have_key_ = false;
    return;
  }
  if (level.count++) out_ << ',';
  newline();
}

JsonWriter& JsonWriter::key(std::string_view name) {
  if (stack_.empty() || !stack_.back().is_object || have_key_)
    throw std::logic_error("JsonWriter: key outside an object or after another key");
  if (stack_.back().count++) out_ << ',';
  newline();
  out_ << quote(name) << ": ";
  have_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  before_value();
  out_ << '{';
  stack_.push_back({true});
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  before_value();
  out_ << '[';
  stack_.push_back({false});
  return *this;
}

void JsonWriter::end(bool is_object) {
  if (stack_.empty() || stack_.back().is_object != is_object || have_key_)
    throw std::logic_error(is_object ? "JsonWriter: unbalanced end_object"
                                     : "JsonWriter: unbalanced end_array");
  const bool empty = stack_.back().count == 0;
  stack_.pop_back();
  if (!empty) newline();
  out_ << (is_object ? '}' : ']');
  if (stack_.empty()) out_ << '\n';
}

JsonWriter& JsonWriter::end_object() {
  end(true);
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  end(false);
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  if (!std::isfinite(v)) return null();
  before_value();
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  out_.write(buf, r.ptr - buf);
  return *this;
}

JsonWriter& JsonWriter::value(long long v) {
  before_value();
  out_ << v;
  return *this;
}

JsonWriter& JsonWriter::value(bool v) {
  before_value();
  out_ << (v ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view v) {
  before_value();
  out_ << quote(v);
  return *this;
}

JsonWriter& JsonWriter::null() {
  before_value();
  out_ << "null";
  return *this;
}

bool JsonWriter::complete() const { return top_written_ && stack_.empty(); }

}  // namespace pntfuse::runtime

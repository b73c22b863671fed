#include <pntfuse/runtime/columns.hpp>
#include <pntfuse/runtime/output.hpp>

#include <pntfuse/runtime/decimal.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace pntfuse::runtime {

namespace fs = std::filesystem;

namespace {

std::string errno_text() { return std::strerror(errno); }

// fsync of a file or directory; false with errno set on failure.
bool sync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  return ok;
}

void sync_or_throw(const fs::path& path) {
  if (!sync_path(path)) throw std::runtime_error("cannot sync " + path.string() + ": " + errno_text());
}

}  // namespace

void commit_file(const fs::path& temp, const fs::path& final_path) {
  sync_or_throw(temp);
  if (std::rename(temp.c_str(), final_path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + temp.string() + " to " + final_path.string() + ": " + errno_text());
}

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
  const int write_errno = errno;  // of the failed write(2) when the stream failed (full disk, EFBIG)
  out_.close();
  if (!ok || out_.fail())
    throw std::runtime_error("error writing " + temp_path_.string() +
                             (write_errno != 0 ? std::string(": ") + std::strerror(write_errno) : ""));
  commit_file(temp_path_, final_path_);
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

bool is_run_entry(const fs::path& name) {
  return name == kShardFile ||
         std::find_if(std::begin(kRunEntries), std::end(kRunEntries),
                      [&](const char* entry) { return name == entry; }) != std::end(kRunEntries);
}

// Renames the entries of `from` selected by `move` into `to`, except over an existing entry.
template <class Predicate>
void move_entries(const fs::path& from, const fs::path& to, Predicate move) {
  std::vector<fs::path> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(from))
    if (move(entry.path().filename())) names.push_back(entry.path().filename());
  for (const fs::path& name : names) {
    std::error_code ec;
    if (fs::symlink_status(to / name, ec).type() != fs::file_type::not_found) continue;
    fs::rename(from / name, to / name, ec);
    if (ec) throw std::runtime_error("cannot move " + (from / name).string() + " to " + to.string() + ": " + ec.message());
  }
}

}  // namespace

OutputTransaction::OutputTransaction(fs::path target, bool force)
    : target_(std::move(target)), dir_(fs::canonical(target_.path())) {
  std::error_code ec;
  // Only pntfuse's names (an earlier pntfuse's result, from before the manifest) need no --force.
  std::string foreign;
  if (!force && !fs::exists(dir_ / kManifestFile, ec))
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec))
      if (!is_run_entry(entry.path().filename())) {
        foreign = entry.path().filename().string();
        break;
      }
  if (!foreign.empty())
    throw OutputPathError("output directory " + target_.path().string() + " is not empty and was not written by pntfuse (no " +
                          kManifestFile + ", and '" + foreign + "' is not a pntfuse output); choose another directory " +
                          "or pass --force to replace its pntfuse outputs");
  // Beside the target, on its file system; a mount point (or /) cannot be renamed, and the
  // staging directory goes inside it instead (then commit() moves entries, no exchange).
  struct stat target_stat {}, parent_stat {};
  const bool mount_point = dir_ == dir_.root_path() || ::stat(dir_.c_str(), &target_stat) != 0 ||
                           ::stat(dir_.parent_path().c_str(), &parent_stat) != 0 ||
                           target_stat.st_dev != parent_stat.st_dev;
  const fs::path staging_parent = mount_point ? dir_ : dir_.parent_path();
  std::string pattern = (staging_parent / ("." + dir_.filename().string() + ".pntfuse-staging-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr)
    throw OutputPathError("cannot create a staging directory beside " + target_.path().string() + ": " + errno_text());
  staging_ = pattern;
  // mkdtemp makes it 0700: the result gets the target's permissions when it takes its place.
  fs::permissions(staging_, fs::status(dir_).permissions(), ec);
}

OutputTransaction::~OutputTransaction() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputTransaction::commit(bool partial) {
  if (committed_) return;
  {
    std::vector<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(staging_)) names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    AtomicFile manifest(staging_ / kManifestFile);
    manifest.stream() << "pntfuse output directory, " << (partial ? "partial" : "complete")
                      << " (docs/cli.md \"Outputs\"): the next run replaces these entries\n";
    for (const std::string& name : names) manifest.stream() << name << "\n";
    manifest.commit();
  }
  // The files were synced before their renames (commit_file); now the renames themselves.
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(staging_))
    if (entry.is_directory()) sync_or_throw(entry.path());
  sync_or_throw(staging_);
  const fs::path& dir = dir_;
  std::error_code ec;
  const bool exchange = staging_.parent_path() != dir && !fs::equivalent(dir, fs::current_path(), ec);
  // From here on the staging directory may hold entries to keep: a failure leaves it in place
  // (its name is in the error) instead of removing it.
  committed_ = true;
  try {
    if (exchange && ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
      // staging_ now holds the previous contents: the user's entries move back, the rest goes.
      move_entries(staging_, dir, [](const fs::path& name) { return !is_run_entry(name); });
    } else {
      // No exchange (the working directory, a mount point, a file system without RENAME_EXCHANGE):
      // the previous run entries move into the staging directory's .previous, the new ones in,
      // manifest last.
      const fs::path previous = staging_ / ".previous";
      fs::create_directory(previous);
      move_entries(dir, previous, is_run_entry);
      move_entries(staging_, dir, [](const fs::path& name) { return name != ".previous" && name != kManifestFile; });
      move_entries(staging_, dir, [](const fs::path& name) { return name == kManifestFile; });
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; nothing was deleted: see " + dir.string() + " and " +
                             staging_.string());
  }
  fs::remove_all(staging_, ec);
  sync_or_throw(dir);
  sync_or_throw(dir.parent_path());
  target_.keep();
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

// Room for one value and its separator: format_general writes within 32 chars, the shortest
// round-trip form of a double takes at most 24.
constexpr std::size_t kCsvValueRoom = 33;

}  // namespace

CsvWriter::CsvWriter(std::ostream& out, std::vector<std::string> header, int precision)
    : out_(out), header_size_(header.size()), precision_(precision), line_(header.size() * kCsvValueRoom) {
  if (header.empty()) throw std::invalid_argument("CsvWriter: empty header");
  if (precision < 0 || precision > 17)
    throw std::invalid_argument("CsvWriter: precision " + std::to_string(precision) + ", expected 0..17");
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) line += (i ? "," : "") + csv_field(header[i]);
  line += '\n';
  out_ << line;
}

char* CsvWriter::begin_row(std::size_t count) {
  if (count != header_size_)
    throw std::invalid_argument("CsvWriter: row of " + std::to_string(count) + " values for " +
                                std::to_string(header_size_) + " columns");
  return line_.data();
}

char* CsvWriter::put(char* out, double value) const {
  out = precision_ > 0 ? format_general(value, precision_, out) : std::to_chars(out, out + 24, value).ptr;
  *out = ',';
  return out + 1;
}

void CsvWriter::end_row(char* end) {
  end[-1] = '\n';  // in place of the last separator
  out_.write(line_.data(), end - line_.data());
}

void CsvWriter::row(const double* values, std::size_t count) {
  char* out = begin_row(count);
  for (std::size_t i = 0; i < count; ++i) out = put(out, values[i]);
  end_row(out);
}

void CsvWriter::row(double first, const Eigen::Ref<const Eigen::VectorXd, 0, Eigen::InnerStride<>>& rest) {
  char* out = begin_row(1 + static_cast<std::size_t>(rest.size()));
  out = put(out, first);
  for (Eigen::Index i = 0; i < rest.size(); ++i) out = put(out, rest[i]);
  end_row(out);
}

JsonWriter::JsonWriter(std::ostream& out, int indent) : out_(out), indent_(indent) {}

namespace {
// Length of the well-formed UTF-8 sequence at the start of `s` (RFC 3629: no overlongs, no
// surrogates, at most U+10FFFF), or 0.
std::size_t utf8_sequence_length(std::string_view s) {
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // bounds of the second byte
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2;
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    if (c == 0xe0) lo = 0xa0;
    if (c == 0xed) hi = 0x9f;
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    if (c == 0xf0) lo = 0x90;
    if (c == 0xf4) hi = 0x8f;
  } else {
    return 0;
  }
  if (s.size() < n || b(1) < lo || b(1) > hi) return 0;
  for (std::size_t i = 2; i < n; ++i)
    if (b(i) < 0x80 || b(i) > 0xbf) return 0;
  return n;
}
}  // namespace

// Bytes that are not UTF-8 (a command-line argument, a path) become U+FFFD, so the file stays
// valid JSON whatever the input.
std::string JsonWriter::quote(std::string_view text) {
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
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
        } else if (const std::size_t n = utf8_sequence_length(text.substr(i))) {
          out.append(text.data() + i, n);
          i += n;
          continue;
        } else {
          out += "\xef\xbf\xbd";  // U+FFFD
        }
    }
    ++i;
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

#pragma once
// Output plumbing for the run modes: files that appear under their final name only when
// complete (docs/cli.md "Outputs": never a half-written output file), a fast CSV writer for
// columns of doubles, and a minimal streaming JSON writer.
#include <Eigen/Core>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pntfuse::runtime {

// The one way a finished temporary file takes its final name: fsync(temp), then rename(temp,
// final) in the same directory (OutputTransaction syncs the directories). Throws
// std::runtime_error naming both paths.
void commit_file(const std::filesystem::path& temp, const std::filesystem::path& final_path);

// Writes to "<name>.tmp-<pid>" beside the final path; commit() renames it into place
// (commit_file). Destroyed without commit (an exception, a failed run) it removes the temporary
// file.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);  // creates parent dirs; throws on failure
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  void commit();  // flush, close, check for write errors, rename; throws std::runtime_error
  const std::filesystem::path& final_path() const { return final_path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// An output location that cannot receive a run's outputs (a path below a regular file, a file
// where the directory should be, no permission, an empty path). Bad input: exit code 2.
class OutputPathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Checks an output directory before anything is computed: creates it (and missing parents),
// checks that it is a directory in which a file can be created (a probe file, removed at once).
// Destroyed without keep(), e.g. because the run failed before writing, it removes the
// directories it created if they are still empty, so a refused run leaves nothing behind.
// Throws OutputPathError naming the path and the reason.
class OutputDirectory {
 public:
  explicit OutputDirectory(std::filesystem::path dir);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  void keep() { keep_ = true; }
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::filesystem::path> created_;  // deepest last
  bool keep_ = false;
};

// One run's output directory as a transaction (docs/cli.md "Outputs"). The constructor checks
// the target (OutputDirectory) and refuses, unless `force`, a directory without the manifest
// (columns.hpp kManifestFile) that marks pntfuse's and with an entry whose name is not a run
// entry (kRunEntries; so an empty directory or an older pntfuse's result is accepted); then it
// creates an empty staging directory beside the target (".<name>.pntfuse-staging-XXXXXX") into
// which the run writes. commit() writes the manifest and puts the staged result in place of the
// target's run entries in one rename(2) exchange, keeping the target's other entries. Destroyed
// without commit (a failed or refused run) it removes the staging directory: the previous result
// stays whole. Throws OutputPathError from the constructor, std::runtime_error from commit().
class OutputTransaction {
 public:
  OutputTransaction(std::filesystem::path target, bool force);
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  const std::filesystem::path& staging() const { return staging_; }
  // `partial`: the run was interrupted; the manifest says so (as summary.json does).
  void commit(bool partial);

 private:
  OutputDirectory target_;
  std::filesystem::path dir_;  // the target, canonical: a symbolic link to it stays a link
  std::filesystem::path staging_;
  bool committed_ = false;  // the swap has begun: the staging directory is no longer removed
};

// SHA-256 as 64 lowercase hex digits (what `sha256sum` prints): of bytes, of a file's content.
std::string sha256_hex(std::string_view bytes);
// The compression both use: the x86 SHA extensions when this CPU has them, else portable C++.
enum class Sha256Implementation { portable, x86_sha_extensions };
Sha256Implementation sha256_implementation();
// With a given implementation (tests); std::invalid_argument when this CPU lacks it.
std::string sha256_hex(std::string_view bytes, Sha256Implementation implementation);
std::string sha256_hex_of_file(const std::filesystem::path& file);  // throws std::runtime_error

// CSV of doubles: a header row, then rows of exactly header.size() values, formatted like
// %.*g with `precision` significant digits (format_general; 0 = shortest round-trip form). Each
// row is built in a buffer allocated once and goes to the stream in one write.
class CsvWriter {
 public:
  CsvWriter(std::ostream& out, std::vector<std::string> header, int precision = 9);
  void row(const double* values, std::size_t count);
  void row(const std::vector<double>& values) { row(values.data(), values.size()); }
  // A row made of `first` (e.g. t) followed by `rest` (any stride: a matrix row is not copied).
  void row(double first, const Eigen::Ref<const Eigen::VectorXd, 0, Eigen::InnerStride<>>& rest);
  std::size_t columns() const { return header_size_; }

 private:
  char* begin_row(std::size_t count);        // checks the count; the row's start in line_
  char* put(char* out, double value) const;  // the value and a ','
  void end_row(char* end);                   // the last ',' becomes '\n'; writes the row
  std::ostream& out_;
  std::size_t header_size_;
  int precision_;
  std::vector<char> line_;
};

// Streaming JSON, pretty-printed. Misuse (a value in an object without a key, unbalanced
// end_*) throws std::logic_error. Non-finite numbers are written as null.
class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out, int indent = 2);
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);
  JsonWriter& value(double v);
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(std::size_t v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& null();
  // key(name).value(v) in one call.
  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }
  bool complete() const;  // one top-level value written and every container closed

  static std::string quote(std::string_view text);

 private:
  struct Level {
    bool is_object;
    std::size_t count = 0;
  };
  void before_value();
  void end(bool is_object);
  void newline();
  std::ostream& out_;
  int indent_;
  std::vector<Level> stack_;
  bool have_key_ = false;
  bool top_written_ = false;
};

}  // namespace pntfuse::runtime

#include "command.hpp"

#include <pntfuse/runtime/progress.hpp>

#include <algorithm>
#include <cstdio>
#include <cerrno>
#include <cstdlib>

namespace pntfuse::cli {

namespace {

std::vector<Command>& registry() {
  static std::vector<Command> table;
  return table;
}

}  // namespace

bool register_command(const Command& command) {
  registry().push_back(command);
  return true;
}

std::vector<Command> commands() {
  std::vector<Command> sorted = registry();
  std::sort(sorted.begin(), sorted.end(),
            [](const Command& a, const Command& b) { return a.order < b.order; });
  return sorted;
}

const Command* find_command(const std::string& name) {
  for (const Command& c : registry())
    if (name == c.name) return &c;
  return nullptr;
}

std::optional<std::string> ParsedArgs::last(const std::string& name) const {
  const auto it = values.find(name);
  if (it == values.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> ParsedArgs::all(const std::string& name) const {
  const auto it = values.find(name);
  return it == values.end() ? std::vector<std::string>{} : it->second;
}

ParsedArgs parse_args(const std::vector<std::string>& args, std::vector<OptionSpec> specs) {
  specs.push_back({"-v", "--verbose", false});
  specs.push_back({"-q", "--quiet", false});
  specs.push_back({"-h", "--help", false});
  ParsedArgs out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.size() < 2 || arg[0] != '-') {
      out.positional.push_back(arg);
      continue;
    }
    // --name=value and -jN forms
    std::string name = arg;
    std::optional<std::string> inline_value;
    if (const std::size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
    }
    auto spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec& s) {
      return s.name == name || (!s.alias.empty() && s.alias == name);
    });
    if (spec == specs.end() && arg.size() > 2 && arg[1] != '-') {
      spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec& s) {
        return s.takes_value && s.name == arg.substr(0, 2);
      });
      if (spec != specs.end()) inline_value = arg.substr(2);
    }
    if (spec == specs.end()) throw UsageError("unknown option '" + arg + "'");
    if (!spec->takes_value) {
      if (inline_value) throw UsageError("option " + spec->name + " takes no value");
      out.values[spec->name].push_back("");
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError("option " + arg + " needs a value");
      inline_value = args[++i];
    }
    out.values[spec->name].push_back(*inline_value);
  }
  if (out.has("-v") && out.has("-q")) throw UsageError("-v and -q exclude each other");
  return out;
}

std::string one_positional(const ParsedArgs& args, const std::string& what) {
  if (args.positional.empty()) throw UsageError("missing " + what);
  if (args.positional.size() > 1)
    throw UsageError("expected one " + what + ", got also '" + args.positional[1] + "'");
  return args.positional.front();
}

int int_in_range(const std::string& option, const std::string& text, int min, int max) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < min || v > max)
    throw UsageError("option " + option + " expects an integer from " + std::to_string(min) + " to " +
                     std::to_string(max) + ", got '" + text + "'");
  return static_cast<int>(v);
}

int non_negative_int(const std::string& option, const std::string& text) {
  return int_in_range(option, text, 0, 4096);
}

Host::Host(const ParsedArgs& args)
    : level(args.has("-v") ? LogLevel::debug : args.has("-q") ? LogLevel::error : LogLevel::info),
      logger(runtime::SpdlogLogger::make_stderr_logger(level)) {
  const char* force = std::getenv("PNTFUSE_PROGRESS");
  if (level == LogLevel::error)
    runtime::set_progress_policy(runtime::ProgressPolicy::never);
  else if (force && std::string(force) == "1")
    runtime::set_progress_policy(runtime::ProgressPolicy::always);
  else if (force && std::string(force) == "0")
    runtime::set_progress_policy(runtime::ProgressPolicy::never);
}

void print_command_help(const Command& command) {
  std::printf("usage: pntfuse %s\n\n%s\n", command.synopsis, command.summary);
  if (command.details && *command.details) std::printf("\n%s", command.details);
  std::printf("  -v, --verbose     debug logging on stderr\n"
              "  -q, --quiet       errors only, no progress indicator\n"
              "  -h, --help        this help\n");
}

std::unique_ptr<runtime::OutputDirectory> open_output_dir(const std::filesystem::path& dir, bool from_option,
                                                          const std::function<void(const std::string&)>& fail) {
  try {
    return std::make_unique<runtime::OutputDirectory>(dir);
  } catch (const runtime::OutputPathError& e) {
    if (from_option) throw UsageError(std::string("option -o: ") + e.what());
    fail(e.what());
    throw;
  }
}

}  // namespace pntfuse::cli

// pntfuse: command-line host. Dispatches to the registered subcommands and turns exceptions
// into one "error:" line and the exit codes of docs/cli.md (0 ok, 1 runtime failure, 2 bad input).
#include "command.hpp"

#include <pntfuse/config.hpp>
#include <pntfuse/registration.hpp>
#include <pntfuse/runtime/plugin_loader.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

using namespace pntfuse::cli;

constexpr int kOk = 0;

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "pntfuse %s: navigation sensor fusion, covariance analysis and Monte Carlo\n\n"
               "usage:\n",
               pntfuse::kVersionString);
  for (const Command& c : commands()) std::fprintf(out, "  pntfuse %s\n", c.synopsis);
  std::fprintf(out, "  pntfuse --version | --help | help COMMAND\n\ncommands:\n");
  for (const Command& c : commands()) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out,
               "\nexit codes: 0 success, 1 runtime failure, 2 bad input (scenario, truth file, map, plugin)\n"
               "plugin search path: scenario plugin_paths, $PNTFUSE_PLUGIN_PATH, %s\n"
               "docs: docs/cli.md, docs/scenario.md\n",
               pntfuse::runtime::PluginLoader::default_plugin_dir().string().c_str());
}

void print_version() {
  std::printf("pntfuse %s (plugin API %u, %s, Eigen %d.%d.%d)\n", pntfuse::kVersionString,
              pntfuse::kPluginApiVersion, PNTFUSE_ABI_ID, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
              EIGEN_MINOR_VERSION);
}

// The command closest to `name` by edit distance (as for scenario keys), if close enough.
std::string closest_command(const std::string& name) {
  if (name.size() > 64) return "";
  std::vector<std::string> names;
  for (const Command& c : commands()) names.push_back(c.name);
  return pntfuse::closest_word(name, names);
}

int dispatch(const std::vector<std::string>& args) {
  if (args.empty()) {
    print_usage(stderr);
    return kBadInput;
  }
  const std::string& first = args.front();
  if (first == "--help" || first == "-h") {
    print_usage(stdout);
    return kOk;
  }
  if (first == "--version") {
    print_version();
    return kOk;
  }
  if (first == "help") {
    if (args.size() == 1) {
      print_usage(stdout);
      return kOk;
    }
    const Command* c = find_command(args[1]);
    if (!c) throw UsageError("no command '" + args[1] + "'");
    print_command_help(*c);
    return kOk;
  }
  const Command* command = find_command(first);
  if (!command) {
    const std::string guess = first.rfind("-", 0) == 0 ? "" : closest_command(first);
    throw UsageError((first.rfind("-", 0) == 0 ? "unknown option '" : "unknown command '") + first + "'" +
                     (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (std::find(rest.begin(), rest.end(), "--help") != rest.end() ||
      std::find(rest.begin(), rest.end(), "-h") != rest.end()) {
    print_command_help(*command);
    return kOk;
  }
  return command->run(rest);
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const std::string command = args.empty() ? "" : args.front();
  try {
    return dispatch(args);
  } catch (const UsageError& e) {
    const bool known = find_command(command) != nullptr;
    print_error(std::string(e.what()) + " (see 'pntfuse " + (known ? "help " + command : "--help") + "')");
    return kBadInput;
  } catch (...) {
    return print_current_error();
  }
}

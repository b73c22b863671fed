// pntfuse plugins: list the plugins found in the search path, and the broken ones with why.
#include "command.hpp"

#include <pntfuse/runtime/plugin_loader.hpp>

#include <cstdio>

namespace pntfuse::cli {

namespace {

int plugins(const std::vector<std::string>& argv) {
  const ParsedArgs args = parse_args(argv, {{"--path", "", true}});
  if (!args.positional.empty()) throw UsageError("unexpected argument '" + args.positional.front() + "'");
  Host host(args);
  std::vector<std::filesystem::path> dirs;
  for (const std::string& d : args.all("--path")) {
    std::error_code ec;
    if (!std::filesystem::is_directory(d, ec))
      host.logger.warn("--path " + d + ": " + (std::filesystem::exists(d, ec) ? "not a directory" : "no such directory"));
    dirs.emplace_back(d);
  }
  runtime::PluginLoader loader(host.logger, dirs);

  std::printf("search path:\n");
  for (const auto& dir : loader.search_dirs()) std::printf("  %s\n", dir.string().c_str());
  const std::vector<runtime::DiscoveredPlugin> found = loader.discover();
  if (found.empty()) {
    std::printf("no plugins found\n");
    return 0;
  }
  std::printf("%-24s %-22s %-8s %s\n", "name", "kind", "version", "file");
  std::vector<std::string> errors;
  for (const runtime::DiscoveredPlugin& p : found) {
    const std::string note = p.shadowed ? "  (shadowed by an earlier one)" : "";
    if (p.library) {
      const runtime::LoadedPluginInfo& info = p.library->info();
      std::printf("%-24s %-22s %-8s %s%s\n", info.name.c_str(), to_string(info.kind), info.version.c_str(),
                  p.file.string().c_str(), note.c_str());
    } else {
      std::printf("%-24s %-22s %-8s %s%s\n", p.name.c_str(), "BROKEN", "-", p.file.string().c_str(),
                  note.c_str());
      errors.push_back(p.error);
    }
  }
  std::fflush(stdout);
  for (const std::string& e : errors) std::fprintf(stderr, "error: %s\n", e.c_str());
  return 0;
}

}  // namespace

PNTFUSE_COMMAND("plugins", "plugins [--path DIR ...] [-v|-q]",
                "list discovered plugins (name, kind, version, file) and broken ones with the reason",
                "  --path DIR        search DIR first (repeatable); then $PNTFUSE_PLUGIN_PATH and\n"
                "                    the plugin directory beside the binary\n",
                plugins, 30)

}  // namespace pntfuse::cli

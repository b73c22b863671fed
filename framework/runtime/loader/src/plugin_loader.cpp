#include <pntfuse/runtime/plugin_loader.hpp>

#include <pntfuse/registration.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <dlfcn.h>
#include <elf.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace pntfuse::runtime {

namespace fs = std::filesystem;

struct PluginLibrary::Impl {
  boost::dll::shared_library library;
  using Create = Plugin*(char*, std::size_t);
  using Destroy = void(Plugin*);
  Create* create = nullptr;
  Destroy* destroy = nullptr;
};

PluginLibrary::PluginLibrary(std::unique_ptr<Impl> impl, LoadedPluginInfo info)
    : impl_(std::move(impl)), info_(std::move(info)) {}
PluginLibrary::~PluginLibrary() = default;

namespace {

using HandshakeFn = const PluginHandshake*();

// What this host was built with; a plugin must match it field by field.
const PluginHandshake& host_handshake() {
  static const PluginHandshake handshake =
      PNTFUSE_DETAIL_HANDSHAKE(PluginKind::state_block, "pntfuse", kVersionString, "host");
  return handshake;
}

std::string eigen_version_text(std::uint32_t v) {
  return std::to_string(v / 10000) + "." + std::to_string(v / 100 % 100) + "." +
         std::to_string(v % 100);
}

std::string describe(const std::string& name, const fs::path& file) {
  return "plugin '" + name + "' (" + file.string() + ")";
}

#if defined(__x86_64__)
constexpr Elf64_Half kHostMachine = EM_X86_64;
constexpr const char* kHostMachineName = "x86-64";
#elif defined(__aarch64__)
constexpr Elf64_Half kHostMachine = EM_AARCH64;
constexpr const char* kHostMachineName = "AArch64";
#else
constexpr Elf64_Half kHostMachine = EM_NONE;  // not checked: dlopen says so
constexpr const char* kHostMachineName = "this machine's";
#endif

// What dlopen would trip over, checked first: dlopen maps the load segments of a file cut short
// (a half-copied plugin) and the process dies of SIGBUS on the missing pages. Empty when the
// file is a complete 64-bit little-endian shared object of this machine's architecture.
std::string elf_problem(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "cannot read it";
  std::error_code ec;
  const auto size = static_cast<std::uint64_t>(fs::file_size(file, ec));
  if (ec) return "cannot read its size: " + ec.message();
  Elf64_Ehdr header{};
  if (size < 4 || !in.read(reinterpret_cast<char*>(&header), std::min<std::uint64_t>(size, sizeof header)) ||
      std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0)
    return "not an ELF file (no ELF magic number at its start)";
  if (size < sizeof header) return "truncated: " + std::to_string(size) + " bytes, shorter than an ELF header";
  if (header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_ident[EI_DATA] != ELFDATA2LSB ||
      (kHostMachine != EM_NONE && header.e_machine != kHostMachine) || header.e_type != ET_DYN)
    return std::string("not a 64-bit ") + kHostMachineName + " shared object";
  if (header.e_phentsize != sizeof(Elf64_Phdr) || header.e_phoff > size ||
      (size - header.e_phoff) / sizeof(Elf64_Phdr) < header.e_phnum)
    return "truncated: " + std::to_string(size) + " bytes, its program headers lie beyond the end";
  std::uint64_t needed = header.e_shoff + std::uint64_t(header.e_shnum) * header.e_shentsize;
  in.seekg(static_cast<std::streamoff>(header.e_phoff));
  for (unsigned i = 0; i < header.e_phnum; ++i) {
    Elf64_Phdr segment{};
    if (!in.read(reinterpret_cast<char*>(&segment), sizeof segment)) return "cannot read its program headers";
    if (segment.p_type == PT_LOAD) needed = std::max<std::uint64_t>(needed, segment.p_offset + segment.p_filesz);
  }
  if (needed > size)
    return "truncated: " + std::to_string(size) + " bytes where its headers say " + std::to_string(needed) +
           " (a file copied only in part?)";
  return "";
}

// Checks the handshake in the order documented in plugin.hpp; returns an empty string when
// it matches, else the reason.
std::string check_handshake(const PluginHandshake& hs, const std::string& who) {
  const PluginHandshake& host = host_handshake();
  if (hs.api_version != host.api_version)
    return who + " was built against plugin API version " + std::to_string(hs.api_version) +
           ", this pntfuse has API version " + std::to_string(host.api_version) +
           ": rebuild the plugin against this SDK";
  if (hs.kind != PluginKind::state_block && hs.kind != PluginKind::measurement_processor &&
      hs.kind != PluginKind::fusion_strategy)
    return who + " declares an unknown plugin kind " +
           std::to_string(static_cast<std::uint32_t>(hs.kind));
  if (!hs.name || !hs.version || !hs.abi_id) return who + " has an incomplete handshake";
  if (std::string(hs.abi_id) != host.abi_id)
    return who + " was built with ABI " + hs.abi_id + ", this pntfuse with " + host.abi_id +
           ": rebuild the plugin with the same compiler and standard library";
  if (hs.eigen_version != host.eigen_version || hs.eigen_max_align_bytes != host.eigen_max_align_bytes)
    return who + " was built with Eigen " + eigen_version_text(hs.eigen_version) + " (max align " +
           std::to_string(hs.eigen_max_align_bytes) + "), this pntfuse with Eigen " +
           eigen_version_text(host.eigen_version) + " (max align " +
           std::to_string(host.eigen_max_align_bytes) + "): rebuild the plugin against this SDK";
  const struct {
    const char* field;
    const char* type;  // e.g. "sizeof(NavSolution)"
    std::uint32_t plugin, host;
  } layout[] = {
#define PNTFUSE_LAYOUT_ENTRY(field, op, type) {#field, #op "(" #type ")", hs.field, host.field},
      PNTFUSE_DETAIL_LAYOUT(PNTFUSE_LAYOUT_ENTRY)
#undef PNTFUSE_LAYOUT_ENTRY
  };
  for (const auto& l : layout)
    if (l.plugin != l.host)
      return who + " has " + l.type + " = " + std::to_string(l.plugin) + ", this pntfuse " +
             std::to_string(l.host) + " (handshake field " + l.field +
             "): rebuild the plugin against this SDK (same compiler flags)";
  return {};
}

// Search directories are made absolute when they enter the path, so that every plugin file the
// loader reports (`pntfuse plugins`, summary.json, messages) is absolute like the built-in ones.
fs::path absolute_dir(const fs::path& dir) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(dir, ec);
  return (ec ? dir : absolute).lexically_normal();
}

std::vector<fs::path> env_plugin_dirs() {
  std::vector<fs::path> out;
  const char* env = std::getenv("PNTFUSE_PLUGIN_PATH");
  if (!env) return out;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.emplace_back(item);
  return out;
}

std::vector<std::string> plugin_names_in(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".so") names.push_back(it->path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// "what()" of a ConfigError without its "where: key: " prefix.
std::string bare_message(const ConfigError& e) {
  std::string prefix = e.where() + ": ";
  if (!e.key().empty()) prefix += e.key() + ": ";
  const std::string what = e.what();
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

}  // namespace

PluginLoader::PluginLoader(const Logger& logger, std::vector<fs::path> front_dirs) : logger_(logger) {
  prepend_dirs(front_dirs);
  for (const fs::path& d : env_plugin_dirs()) dirs_.push_back(absolute_dir(d));
  dirs_.push_back(default_plugin_dir());
}

PluginLoader::~PluginLoader() = default;

fs::path PluginLoader::default_plugin_dir() {
  // Located from an object inside libpntfuse_sdk.so (a function's address could be a PLT stub
  // of the executable).
  std::error_code ec;
  const fs::path sdk = boost::dll::symbol_location(null_logger(), ec);
  if (ec) return fs::path(PNTFUSE_PLUGIN_LIBDIR_SUBDIR);
  return absolute_dir(sdk.parent_path() / PNTFUSE_PLUGIN_LIBDIR_SUBDIR);
}

void PluginLoader::prepend_dirs(const std::vector<fs::path>& dirs) {
  std::vector<fs::path> absolute;
  for (const fs::path& d : dirs) absolute.push_back(absolute_dir(d));
  dirs_.insert(dirs_.begin(), absolute.begin(), absolute.end());
}

std::shared_ptr<const PluginLibrary> PluginLoader::open_file(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  const std::string key = (ec ? file : canonical).string();
  if (auto it = cache_.find(key); it != cache_.end()) return it->second;

  const std::string stem = file.stem().string();
  const std::string who = describe(stem, file);
  if (const std::string problem = elf_problem(file); !problem.empty())
    throw PluginError("cannot load " + who + ": " + problem);
  auto impl = std::make_unique<PluginLibrary::Impl>();
  boost::dll::fs::error_code load_ec;
  impl->library.load(file, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local,
                     load_ec);
  if (load_ec) {
    const char* reason = dlerror();
    throw PluginError("cannot load " + who + ": " + (reason ? reason : load_ec.message()));
  }
  if (!impl->library.has("pntfuse_plugin_handshake"))
    throw PluginError(who + " is not a pntfuse plugin: it does not export pntfuse_plugin_handshake");
  const PluginHandshake* hs = impl->library.get<HandshakeFn>("pntfuse_plugin_handshake")();
  if (!hs) throw PluginError(who + " returned no handshake");
  if (const std::string problem = check_handshake(*hs, who); !problem.empty())
    throw PluginError(problem);
  if (stem != hs->name)
    throw PluginError(who + " registers itself as '" + hs->name +
                      "': a plugin's file must be named <name>.so");
  if (!impl->library.has("pntfuse_plugin_create"))
    throw PluginError(who + " does not export its factory pntfuse_plugin_create (use PNTFUSE_REGISTER_*)");
  impl->create = &impl->library.get<PluginLibrary::Impl::Create>("pntfuse_plugin_create");
  if (!impl->library.has("pntfuse_plugin_destroy"))
    throw PluginError(who + " does not export its deleter pntfuse_plugin_destroy (use PNTFUSE_REGISTER_*)");
  impl->destroy = &impl->library.get<PluginLibrary::Impl::Destroy>("pntfuse_plugin_destroy");

  // Strings are copied: the handshake's pointers die with the library.
  LoadedPluginInfo info{hs->name, hs->version, hs->summary ? hs->summary : "", hs->kind, file};
  logger_.debug("loaded " + std::string(to_string(info.kind)) + " plugin '" + info.name + "' " +
                info.version + " from " + file.string());
  auto library = std::make_shared<const PluginLibrary>(std::move(impl), std::move(info));
  cache_.emplace(key, library);
  return library;
}

std::shared_ptr<const PluginLibrary> PluginLoader::open(const std::string& name, PluginKind kind) {
  const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
  if (!plain)
    throw PluginError("'" + name + "' is not a plugin name (letters, digits, '_' or '-'; the file is <name>.so)");
  for (const fs::path& dir : dirs_) {
    const fs::path file = dir / (name + ".so");
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) continue;
    std::shared_ptr<const PluginLibrary> library = open_file(file);
    if (library->info().kind != kind)
      throw PluginError(describe(name, file) + " is a " + to_string(library->info().kind) +
                        ", not a " + to_string(kind));
    return library;
  }
  std::string message = "plugin '" + name + "' not found; searched:";
  std::vector<std::string> candidates;
  for (std::size_t i = 0; i < dirs_.size(); ++i) {
    std::error_code ec;
    const std::vector<std::string> names = plugin_names_in(dirs_[i]);
    message += (i ? "; " : " ") + dirs_[i].string();
    if (!fs::is_directory(dirs_[i], ec)) {
      message += " (no such directory)";
      continue;
    }
    message += " (";
    if (names.empty()) message += "no plugins";
    for (std::size_t j = 0; j < names.size(); ++j) {
      message += (j ? ", " : "") + names[j];
      candidates.push_back(names[j]);
    }
    message += ")";
  }
  if (const std::string closest = closest_word(name, candidates); !closest.empty())
    message += "; did you mean '" + closest + "'?";
  throw PluginError(message);
}

std::vector<DiscoveredPlugin> PluginLoader::discover() {
  std::vector<DiscoveredPlugin> out;
  std::set<std::string> seen;
  for (const fs::path& dir : dirs_) {
    for (const std::string& name : plugin_names_in(dir)) {
      DiscoveredPlugin found;
      found.file = dir / (name + ".so");
      found.name = name;
      found.shadowed = !seen.insert(name).second;
      try {
        found.library = open_file(found.file);
      } catch (const PluginError& e) {
        found.error = e.what();
      }
      out.push_back(std::move(found));
    }
  }
  return out;
}

std::shared_ptr<Plugin> PluginLibrary::create_plugin(PluginContext context,
                                                     const ConfigNode& config) const {
  const std::string label = context.label;
  const std::string who = "label '" + label + "', plugin '" + info_.name + "' (" +
                          info_.file.string() + ")";
  char error[512] = {0};
  Plugin* raw = impl_->create(error, sizeof error);
  if (!raw)
    throw PluginError(who + ": the plugin's constructor failed: " +
                      (error[0] ? std::string(error) : std::string("no reason given")));
  std::shared_ptr<Plugin> plugin = own(raw);
  plugin->attach(std::move(context));

  // Messages are copied out of the handlers before anything is thrown, so that no exception
  // object of the plugin outlives the catch block.
  std::string failure;
  std::optional<ConfigError> config_error;
  try {
    plugin->configure(config);
  } catch (const ConfigError& e) {
    config_error.emplace(e.where(), e.key(), bare_message(e) + " [" + who + "]");
  } catch (const std::exception& e) {
    failure = e.what();
  } catch (...) {
    failure = "unknown exception";
  }
  if (config_error) throw ConfigError(*config_error);
  if (!failure.empty())
    throw ConfigError(config.location(), config.key_path(),
                      "configuring " + who + " failed: " + failure);
  return plugin;
}

std::shared_ptr<Plugin> PluginLibrary::own(Plugin* plugin) const {
  return std::shared_ptr<Plugin>(plugin, [impl = impl_](Plugin* p) { impl->destroy(p); });
}

std::shared_ptr<FusionStrategy> PluginLibrary::clone(const FusionStrategy& prototype) const {
  std::unique_ptr<FusionStrategy> copy = prototype.clone();
  FusionStrategy* strategy = copy.get();
  return std::shared_ptr<FusionStrategy>(own(copy.release()), strategy);
}

}  // namespace pntfuse::runtime

// Hand-written handshake: everything describes this build except api_version, which is
// PNTFUSE_TEST_API_VERSION_OVERRIDE. The host must refuse the library before creating anything.
#include <pntfuse/registration.hpp>

#include <cstdio>

PNTFUSE_PLUGIN_EXPORT const ::pntfuse::PluginHandshake* pntfuse_plugin_handshake() {
  static const ::pntfuse::PluginHandshake handshake = [] {
    ::pntfuse::PluginHandshake h = PNTFUSE_DETAIL_HANDSHAKE(
        ::pntfuse::PluginKind::state_block, "future_fogm", "9.0.0", "built against another SDK");
    h.api_version = PNTFUSE_TEST_API_VERSION_OVERRIDE;
    return h;
  }();
  return &handshake;
}

PNTFUSE_PLUGIN_EXPORT ::pntfuse::Plugin* pntfuse_plugin_create(char* error, std::size_t error_size) {
  std::snprintf(error, error_size, "future_fogm must never be created by this host");
  return nullptr;
}

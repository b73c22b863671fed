// Exports a correct handshake but no pntfuse_plugin_create.
#include <pntfuse/registration.hpp>

PNTFUSE_PLUGIN_EXPORT const pntfuse::PluginHandshake* pntfuse_plugin_handshake() {
  static const pntfuse::PluginHandshake handshake =
      PNTFUSE_DETAIL_HANDSHAKE(pntfuse::PluginKind::state_block, "bad_no_factory", "0.1.0", "no factory");
  return &handshake;
}

// A correct handshake and factory but no pntfuse_plugin_destroy: the host could not delete what
// it creates with the library's own code, so it refuses the library.
#include "test_models.hpp"

PNTFUSE_PLUGIN_EXPORT const pntfuse::PluginHandshake* pntfuse_plugin_handshake() {
  static const pntfuse::PluginHandshake handshake =
      PNTFUSE_DETAIL_HANDSHAKE(pntfuse::PluginKind::state_block, "bad_no_destroy", "0.1.0", "no destroy");
  return &handshake;
}

PNTFUSE_PLUGIN_EXPORT pntfuse::Plugin* pntfuse_plugin_create(char*, std::size_t) {
  return new pntfuse::test::TestBlock();
}

// Claims another size of UpdateResult (as if built against an SDK whose UpdateResult differs);
// otherwise a valid state block.
#include "test_models.hpp"

PNTFUSE_PLUGIN_EXPORT const pntfuse::PluginHandshake* pntfuse_plugin_handshake() {
  static pntfuse::PluginHandshake handshake =
      PNTFUSE_DETAIL_HANDSHAKE(pntfuse::PluginKind::state_block, "bad_layout", "0.1.0", "other layout");
  handshake.sizeof_update_result += 8;
  return &handshake;
}

PNTFUSE_PLUGIN_EXPORT pntfuse::Plugin* pntfuse_plugin_create(char*, std::size_t) {
  return new pntfuse::test::TestBlock();
}

PNTFUSE_PLUGIN_EXPORT void pntfuse_plugin_destroy(pntfuse::Plugin* plugin) { delete plugin; }

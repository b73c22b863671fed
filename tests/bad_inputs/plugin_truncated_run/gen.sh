# the same through run: refused before anything is computed or written
mkdir plugs
size=$(stat -c %s "$PNTFUSE_PLUGIN_DIR/position.so")
head -c $((size - 4096)) "$PNTFUSE_PLUGIN_DIR/position.so" > plugs/position.so

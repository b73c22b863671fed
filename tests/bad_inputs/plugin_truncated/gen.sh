# a half-copied plugin: dlopen would map pages beyond the end of the file (SIGBUS)
mkdir plugs
size=$(stat -c %s "$PNTFUSE_PLUGIN_DIR/position.so")
head -c $((size / 3)) "$PNTFUSE_PLUGIN_DIR/position.so" > plugs/position.so

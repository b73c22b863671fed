# the first 64 bytes (the ELF header) and nothing else
mkdir plugs
head -c 64 "$PNTFUSE_PLUGIN_DIR/position.so" > plugs/position.so

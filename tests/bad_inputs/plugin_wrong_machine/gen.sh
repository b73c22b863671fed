# e_machine (offset 18) set to AArch64 (183)
mkdir plugs
cp "$PNTFUSE_PLUGIN_DIR/position.so" plugs/position.so
printf '\267\000' | dd of=plugs/position.so bs=1 seek=18 conv=notrunc status=none

mkdir plugs
: > plugs/position.so

mkdir plugs
printf '#!/bin/sh\necho not a library\n' > plugs/position.so

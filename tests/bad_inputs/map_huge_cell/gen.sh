# generates the pathological input at test time
{ printf 'ncols 20\nnrows 20\nxllcorner -75.1\nyllcorner 44.9\ncellsize 0.01\nNODATA_value -9999\n'; head -c 100000 /dev/zero | tr '\0' '7'; printf 'q\n'; } > map.asc

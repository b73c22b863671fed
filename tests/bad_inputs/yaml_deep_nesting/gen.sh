# generates the pathological input at test time
{ printf 'name: '; head -c 5000 /dev/zero | tr '\0' '['; head -c 5000 /dev/zero | tr '\0' ']'; echo; } > s.yaml

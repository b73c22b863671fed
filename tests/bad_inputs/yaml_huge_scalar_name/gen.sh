# generates the pathological input at test time
{ printf 'name: "'; head -c 100000 /dev/zero | tr '\0' 'x'; printf '\x01"\n'; tail -n +2 s.yaml; } > s2.yaml && mv s2.yaml s.yaml

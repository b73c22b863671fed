# generates the pathological input at test time
{ head -n 5 s.yaml; printf '  dt: 1'; head -c 100000 /dev/zero | tr '\0' 'x'; echo; tail -n +7 s.yaml; } > s2.yaml && mv s2.yaml s.yaml

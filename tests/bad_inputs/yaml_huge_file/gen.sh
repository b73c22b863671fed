# generates the pathological input at test time
{ cat s.yaml; head -c 17000000 /dev/zero | tr '\0' '#'; } > s2.yaml && mv s2.yaml s.yaml

# generates the pathological input at test time
{ printf 'name: "a\xffb"\n' | sed 's/\\xff/\xff/'; tail -n +2 s.yaml; } > s2.yaml && mv s2.yaml s.yaml

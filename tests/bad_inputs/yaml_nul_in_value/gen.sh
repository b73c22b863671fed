# generates the pathological input at test time
printf 'name: a\x00b\n' > s.yaml

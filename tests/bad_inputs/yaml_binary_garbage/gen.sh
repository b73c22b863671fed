# generates the pathological input at test time
printf '\x00\x01\x02\xff\xfe\x7f\x1b[2J' > s.yaml

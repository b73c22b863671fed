# generates the pathological input at test time
head -c 3000 /dev/urandom > truth.csv; printf '\x00\xff' >> truth.csv

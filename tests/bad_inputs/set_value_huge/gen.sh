# generates the pathological input at test time
head -c 100000 /dev/zero | tr '\0' 'x' > big.txt

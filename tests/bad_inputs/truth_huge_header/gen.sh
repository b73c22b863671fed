# generates the pathological input at test time
{ head -c 100000 /dev/zero | tr '\0' 'h'; echo; tail -n +2 truth.csv; } > t2.csv && mv t2.csv truth.csv

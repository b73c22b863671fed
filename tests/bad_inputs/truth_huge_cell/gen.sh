# generates the pathological input at test time
{ head -n 4 truth.csv; printf '3,45,-75,300,'; head -c 100000 /dev/zero | tr '\0' '9'; printf 'x,0,0,0,0,0\n'; tail -n +6 truth.csv; } > t2.csv && mv t2.csv truth.csv

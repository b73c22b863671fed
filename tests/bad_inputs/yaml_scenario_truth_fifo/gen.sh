# generates the pathological input at test time
rm truth.csv && mkfifo truth.csv

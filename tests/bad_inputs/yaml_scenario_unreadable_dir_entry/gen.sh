# generates the pathological input at test time
rm truth.csv && mkdir truth.csv

# generates the pathological input at test time
mkfifo fifo.yaml

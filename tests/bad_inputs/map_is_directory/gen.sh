# generates the pathological input at test time
mkdir mapdir

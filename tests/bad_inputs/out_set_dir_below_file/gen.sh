# generates the pathological input at test time
echo x > afile

# generates the pathological input at test time
{ cat s.yaml; echo 'x0: &x0 [1, 1, 1, 1, 1, 1, 1, 1]'; for i in 1 2 3 4 5 6 7 8; do p=$((i-1)); echo "x$i: &x$i {a: *x$p, b: *x$p, c: *x$p, d: *x$p, e: *x$p, f: *x$p, g: *x$p, h: *x$p}"; done; } > s2.yaml && mv s2.yaml s.yaml

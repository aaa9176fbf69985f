a: &x [1, 2]
b: *x
c: !!str 3
---
d: 4

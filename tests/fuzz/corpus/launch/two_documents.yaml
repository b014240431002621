a: &x [1, 2]
launch:
  parts: [{name: a, exec: [true]}]
---
b: *x

Y%YAML:1.0
---
images:
  - left01.jpg
  - right01.jpg
  - /abs/left02.jpg
  - right02.jpg

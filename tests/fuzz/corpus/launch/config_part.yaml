launch:
  parts:
    - {name: a, config: /dev/null, args: [--duration, 1s]}

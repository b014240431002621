launch:
  env: {A: "${dir}/x"}
  grace: 2s
  parts:
    - {name: a, exec: [sh, -c, "exit 0"], required: false, respawn: true, respawn_limit: 2, respawn_delay: 1s}
    - {name: b, exec: [sleep, "1"], after: [a], ready: "up"}

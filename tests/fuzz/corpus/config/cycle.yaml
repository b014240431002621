part: broken
loops:
  main: {period: 10ms}
groups:
  g:
    loop: main
    modules:
      a: {type: control.Pid}
      b: {type: control.Pid}
    edges:
      - "a.co -> b.ci"
      - "b.co -> a.ci"

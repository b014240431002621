# A moving average smoothing a signal that jumps between 0.5 and 1.5 every cycle
# (a noisy 1.0). With an even window the filter's output is exactly 1.
part: filter

loops:
  main: {period: 10ms}          # 100 Hz; the only loop, so groups need not name it

groups:
  filter:
    modules:
      # control.Waypoints (modules/control) steps through its targets, holding each for
      # `dwell`: here one cycle each, 0.5, 1.5, 0.5, 1.5, ...
      signal:  {type: control.Waypoints, params: {targets: "0.5, 1.5", dwell: 0.01}}
      average: {type: example.MovingAverage, params: {window: 10}}
    edges:
      # Waypoints writes its target on CO (a command) and the filter reads SI (a sensor
      # value): a CO -> SI edge, so each sample arrives one cycle later.
      - signal.co.target -> average.si.in

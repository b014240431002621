# A simulated range scanner and a consumer that finds the nearest obstacle, sharing the
# scan through a blackboard.
part: scan

loops:
  main: {period: 50ms}                 # 20 Hz, a typical scanner rate

blackboards:
  scan: {type: doubles, size: 360}     # std::vector<double> of 360 ranges: one beam per degree

groups:
  lidar:
    modules:
      # The writer comes first: blackboards do not order modules (edges do), and within a
      # group modules without edges run in the order written here. So the reader sees
      # the scan of the same cycle.
      scanner: {type: example.RangeScanner, params: {distance: 1.5, radius: 0.25, speed: 20}}
      nearest: {type: example.NearestObstacle}
      # Both ports are called `scan` and bind to the board of that name. To bind another
      # board: `blackboards: {scan: other_board}` on the module.

# sdk_vision_part's default config: a 320x240 image with one 40x30 rectangle at (100, 50).
part: sdk_vision
loops: {main: {period: 10ms}}
blackboards:
  image:    {type: image, width: 320, height: 240, format: gray8}
  features: {type: object_features}
groups:
  g:
    modules:
      rect:     {type: sdk.Rectangle}
      features: {type: vision.ObjectFeatures, params: {min_area_px: 100}}
      report:   {type: sdk.Report}
    edges:
      - features.so.found -> report.si.found
      - features.so.com_u -> report.si.com_u
      - features.so.com_v -> report.si.com_v
      - features.so.area -> report.si.area

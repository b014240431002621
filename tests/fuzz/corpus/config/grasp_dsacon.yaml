# The hand loop against a DSACON32 controller through the driver: here the controller
# simulator (build/tools/dsacon32_sim --port 5000), which shows one contact on both pads.
# Tactile features per finger (eqs. 2-3) and heat maps into out/grasp_dsacon.
part: grasp_dsacon

loops:
  hand: {period: 5ms, priority: 20}

groups:
  hand:
    modules:
      tactile:   {type: tactile.Dsacon32, params: {address: "tcp:127.0.0.1:5000", rate: 200, rle: true}}
      features0: {type: tactile.Features}
      features1: {type: tactile.Features}
    edges:
      - "tactile.so[0:56] -> features0.si"
      - "tactile.so[56:112] -> features1.si"
      - "tactile.so[0:112] -> heatmap.si"

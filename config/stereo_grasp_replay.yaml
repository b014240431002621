# The vision loop of stereo_grasp.yaml fed by a recording instead of the synthetic head:
# replay.Mcap plays the recorded images into the image boards, in the cycles that recorded
# them (under --sim-clock, bit for bit the same results as the recorded run). Record first:
#   mca run config/stereo_grasp.yaml --sim-clock -d 2s --record out/stereo.mcap
#   mca run config/stereo_grasp_replay.yaml --sim-clock -d 2s --set vision.head.file=out/stereo.mcap
# (a recording of the grasp part, config/grasp_part.yaml, plays just as well).
part: stereo_grasp_replay

loops:
  vision: {period: 33ms, priority: 10}

blackboards:
  left_image:     {type: image, width: 640, height: 480, format: gray8}
  right_image:    {type: image, width: 640, height: 480, format: gray8}
  left_features:  {type: object_features}
  right_features: {type: object_features}
  grasps:         {type: grasp_candidates}
  matches:        {type: stereo_matches}

groups:
  vision:
    loop: vision
    # writers are declared before their readers: a reader then sees this cycle's data
    modules:
      head:
        type: replay.Mcap
        params: {file: ../out/stereo.mcap, topic: /vision/head/so}
        blackboards: {image0: left_image, image1: right_image}
      left_features:
        type: vision.ObjectFeatures
        blackboards: {image: left_image, features: left_features}
      right_features:
        type: vision.ObjectFeatures
        blackboards: {image: right_image, features: right_features}
      planner:
        type: vision.GraspPlanner
        params: {fingers: 2, mu: 0.4}
        blackboards: {features: left_features}
      matcher:
        type: vision.StereoMatcher
        params: {calibration: calib/sim_rig.yaml, mode: contour, max_deviation_px: 2.0}
      overlay:
        type: vision.Overlay
        params: {output_dir: out/stereo_grasp_replay, every_n: 30, calibration: calib/sim_rig.yaml}

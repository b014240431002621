# The vision loop on stereo image files with a calibration file. The defaults read pairs
# rendered by `mca render-scene config/scenes/two_objects.yaml --out out/pairs --frames 4`
# run in the project folder (paths here are relative to this file's folder, config/);
# point it elsewhere with --set vision.left.source=... --set vision.right.source=...
# --set vision.matcher.calibration=... (paths given with --set: relative to where you run).
part: stereo_files

loops:
  vision: {period: 100ms}

blackboards:
  left_image:     {type: image, width: 640, height: 480, format: gray8}
  right_image:    {type: image, width: 640, height: 480, format: gray8}
  left_features:  {type: object_features}
  right_features: {type: object_features}
  grasps:         {type: grasp_candidates}
  matches:        {type: stereo_matches}

groups:
  vision:
    modules:
      left:  {type: vision.ImageSource, params: {source: "../out/pairs/left_%02d.png", end: hold}, blackboards: {image: left_image}}
      right: {type: vision.ImageSource, params: {source: "../out/pairs/right_%02d.png", end: hold}, blackboards: {image: right_image}}
      left_features:  {type: vision.ObjectFeatures, blackboards: {image: left_image, features: left_features}}
      right_features: {type: vision.ObjectFeatures, blackboards: {image: right_image, features: right_features}}
      planner: {type: vision.GraspPlanner, params: {fingers: 2, mu: 0.4}, blackboards: {features: left_features}}
      matcher: {type: vision.StereoMatcher, params: {calibration: calib/sim_rig.yaml, mode: contour}}

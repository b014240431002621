# The vision loop of the grasp system (paper sections 2.1, 3.1, 4.1, 4.3) on the synthetic
# stereo head: both images -> object features (eq. 1) -> grasp planning -> stereo matching
# of the grasp points along epipolar lines (eqs. 11-13) -> 3-D points -> the plan record (one
# blackboard version per frame, for a hand); overlays like Fig. 5.
# At the end of a run the matcher prints the paper's Table 1.
part: stereo_grasp

loops:
  vision: {period: 33ms, priority: 10}

blackboards:
  left_image:     {type: image, width: 640, height: 480, format: gray8}
  right_image:    {type: image, width: 640, height: 480, format: gray8}
  left_features:  {type: object_features}
  right_features: {type: object_features}
  grasps:         {type: grasp_candidates}
  matches:        {type: stereo_matches}
  plan:           {type: grasp_plan}      # the plan record: what a hand uses of one frame

groups:
  vision:
    loop: vision
    # a blackboard's readers run after its writer (derived, like edges): they see this cycle's data
    modules:
      head:
        type: sim.StereoScene
        params: {scene: scenes/two_objects.yaml, rig: calib/sim_rig.yaml}
        blackboards: {left: left_image, right: right_image}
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
      plan:
        type: vision.PlanRecord
      overlay:
        type: vision.Overlay
        params: {output_dir: out/stereo_grasp, every_n: 30, calibration: calib/sim_rig.yaml}

part: inc
include: [axis_part.yaml, stereo_grasp.yaml]

# One finger of a planned grasp, found in both images of the stereo head.

# Matched in both images: both epipolar deviations within the threshold (paper eq. 12).
bool accepted
# The grasp point in the left and in the right image (px).
ImagePoint left
ImagePoint right
# The triangulated grasp point in the frame of the header (the stereo head's, HCS), metres.
geometry_msgs/Point position
# The outward unit normal of the grasp region in the left image (u, v components).
ImagePoint normal
# The grasp region's edge points in the left image (px), at most 256: the contour V the hand
# matches its tactile image against (paper eq. 14).
ImagePoint[] region

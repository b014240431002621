# The stereo correspondence of one grasp point (paper section 3.1, Table 1).

uint8 STATUS_OK = 0
uint8 STATUS_OUTSIDE_IMAGE = 1
uint8 STATUS_NO_REGION = 2
uint8 STATUS_LOW_SCORE = 3
uint8 STATUS_LEFT_RIGHT_MISMATCH = 4
uint8 STATUS_DEVIATION = 5
uint8 STATUS_BEHIND = 6
uint8 STATUS_OUTSIDE_RANGE = 7
uint8 STATUS_NO_TEXTURE = 8
uint8 STATUS_AMBIGUOUS = 9

# Accepted: both deviations within the threshold (eq. 12).
bool accepted
# Why not, when not (STATUS_*).
uint8 status
# The point in the left image and its match in the right one (px, as imaged).
ImagePoint left
ImagePoint right
# The deviations of each point from the other's epipolar line (eq. 12, px) and the cost
# C = d_l^2 + d_r^2 (eq. 13, px^2).
float64 d_l
float64 d_r
float64 cost
# The match score: normalised cross-correlation (window mode) or 1 - region mismatch (contour).
float64 score
# The triangulated point in the frame of the header (the stereo head's, HCS), metres.
geometry_msgs/Point position

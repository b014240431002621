# The stereo correspondences of one frame's best grasp (mcakit's vision.StereoMatcher):
# per grasp point its left and right image points, their epipolar deviations and cost, and
# the triangulated point; and the calibration they were found with.

# stamp: the capture time of the left image, ROS time. frame_id: the frame of the 3-D
# points, the stereo head's ("hcs" unless the publication says otherwise).
std_msgs/Header header
# The left image's sequence number.
uint64 image_seq
# The threshold t the points were accepted with (px, eq. 12).
float64 max_deviation
# The left camera matrix (px) and the fundamental matrix (x_r^T F x_l = 0 in undistorted
# pixels, eq. 6), row-major.
float64[9] k
float64[9] f
# One per finger of the best grasp; empty when the frame has no grasp.
StereoMatch[] matches

# The grasp plan of one stereo frame, as mcakit's vision part makes it (vision.PlanRecord):
# the best grasp's fingers, each found in both images and triangulated, and the calibration
# the 3-D points were computed with. What the hand part grasps by.

# stamp: the capture time of the left image, ROS time (the wall clock; virtual time when
# the part runs on the simulated clock). frame_id: the frame of the 3-D points, the stereo
# head's ("hcs" unless the publication says otherwise).
std_msgs/Header header
# The left image's sequence number (0: no plan yet).
uint64 image_seq
# The left camera matrix the 3-D points were computed with, row-major (px).
float64[9] k
# The distance of the first two fingers' 3-D points (m); 0 with fewer than two.
float64 width
# The best grasp's fingers (2 or 3); empty when the frame has no grasp. The plan is good
# when there are at least two and every one is accepted.
GraspFinger[] fingers

# A point (or a direction) in image coordinates: u to the right, v down, in pixels of the
# image as captured (distorted).
float64 u
float64 v

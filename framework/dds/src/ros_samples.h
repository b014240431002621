// The ROS 2 message types as Cyclone samples (the C structs idlc generates from
// framework/dds/idl): which descriptor a remote type has, the sensor_msgs/msg/Image encoding of
// an image board's format, and filling or reading a sample without copying its arrays. Used by
// the bridge's publishing thread and its listeners; nothing here allocates except
// new_image_sample.
#pragma once
#include <dds/dds.h>

#include <cstddef>
#include <cstdint>

#include "mca/remote_config.h"
#include "mcakit_msgs.h"
#include "ros_types.h"

namespace mca {
namespace dds_detail {

const dds_topic_descriptor_t* descriptor(RemoteType t);

// sensor_msgs/msg/Image encodings of an image board's raw snapshot (OpenCV type codes:
// CV_8UC1 0, CV_16UC1 2, CV_32FC1 5, CV_8UC3 16; RGB or BGR order for 3 channels), and the
// bytes of one pixel. One table both ways: publishing names the encoding, a subscription
// accepts exactly the encoding its board would be published with. nullptr: none.
const char* image_encoding(int cv_type, bool rgb, int& bytes);

// The wall-clock time, as ROS 2 stamps a header.
void stamp_now(builtin_interfaces_msg_dds__Time_& t);
// The wall-clock time (ns) of a monotonic moment `mono_ns` (a capture), and as a stamp.
dds_time_t wall_of_monotonic(int64_t mono_ns);
void stamp_of_wall(dds_time_t wall, builtin_interfaces_msg_dds__Time_& t);

// The times of a written sample: the DDS source timestamp `source`, the wall-clock time of the
// capture (so that a subscriber ages the values from when they were taken, as ROS 2 writes
// it), and the header stamp `ros`, the capture's ROS time (the same wall clock, or the virtual
// time under the simulated clock), with the header's frame_id.
struct VectorStamp {
  dds_time_t source = 0;
  builtin_interfaces_msg_dds__Time_ ros{};
  const char* frame_id = "";
};

// Writes `n` values as a Float64MultiArray (its one dimension labelled `label`, described in
// `dim`, which must outlive the call) or a JointState (positions named by `names`).
dds_return_t write_vector(dds_entity_t writer, RemoteType type, const double* v, uint32_t n, char** names, const char* label,
                          std_msgs_msg_dds__MultiArrayDimension_& dim, const VectorStamp& stamp);

// The values of a received vector sample: a Float64MultiArray's data, a JointState's
// positions. False when a JointState has names but not one per position.
bool vector_values(RemoteType type, const void* sample, const double*& values, uint32_t& length);

// An image board's raw snapshot (vision/image_board.cpp: int32 rows, cols, OpenCV type, RGB
// flag, then the rows) as an Image sample pointing into `raw` (the pixels not copied). False,
// with `cv_type` set, when the snapshot has no encoding or its size does not add up.
bool image_from_snapshot(const unsigned char* raw, size_t n, const char* frame_id, sensor_msgs_msg_dds__Image_& m,
                         int& cv_type);

// Why a received image does not fit a board of `cols` x `rows` pixels of `pixel_size` bytes
// in `encoding` (`pixel_bytes` in all), or nullptr when it fits: the same size and encoding,
// a step of at least a row (longer: padded rows) and step x height bytes of data, either byte
// order.
const char* image_mismatch(const sensor_msgs_msg_dds__Image_& m, int cols, int rows, const char* encoding, uint32_t pixel_size,
                           size_t pixel_bytes);

// An image that image_mismatch accepted into `out` (width x pixel_size bytes a row, no padding):
// padded rows (step > width x pixel_size) copied row by row, big-endian 16- and 32-bit pixels
// (mono16, 32FC1: one channel each) turned little-endian.
void copy_image(const sensor_msgs_msg_dds__Image_& m, unsigned char* out, uint32_t pixel_size);

// An Image sample for Cyclone to deserialise into, its pixel buffer preallocated for
// `pixel_bytes`; freed with dds_sample_free(..., DDS_FREE_ALL).
sensor_msgs_msg_dds__Image_* new_image_sample(size_t pixel_bytes);

}  // namespace dds_detail
}  // namespace mca

// The ROS 2 message types as Cyclone samples (ros_samples.h).
#include "ros_samples.h"

#include <time.h>

#include <cstring>

#include "mca/time.h"

namespace mca {
namespace dds_detail {

const dds_topic_descriptor_t* descriptor(RemoteType t) {
  switch (t) {
    case RemoteType::kFloat64MultiArray: return &std_msgs_msg_dds__Float64MultiArray__desc;
    case RemoteType::kJointState: return &sensor_msgs_msg_dds__JointState__desc;
    case RemoteType::kImage: return &sensor_msgs_msg_dds__Image__desc;
    case RemoteType::kGraspPlan: return &mcakit_msgs_msg_dds__GraspPlan__desc;
    case RemoteType::kStereoMatches: return &mcakit_msgs_msg_dds__StereoMatches__desc;
  }
  return nullptr;
}

const char* image_encoding(int cv_type, bool rgb, int& bytes) {
  switch (cv_type) {
    case 0: return bytes = 1, "mono8";
    case 2: return bytes = 2, "mono16";
    case 5: return bytes = 4, "32FC1";
    case 16: return bytes = 3, rgb ? "rgb8" : "bgr8";
    default: return bytes = 0, nullptr;
  }
}

void stamp_now(builtin_interfaces_msg_dds__Time_& t) {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  t.sec = int32_t(ts.tv_sec);
  t.nanosec = uint32_t(ts.tv_nsec);
}

dds_time_t wall_of_monotonic(int64_t mono_ns) {
  const int64_t offset = realtime_minus_monotonic_ns(), mono_now = monotonic_now().count();
  return (mono_ns > 0 && mono_ns <= mono_now ? mono_ns : mono_now) + offset;
}

void stamp_of_wall(dds_time_t wall, builtin_interfaces_msg_dds__Time_& t) {
  t.sec = int32_t(wall / 1000000000);
  t.nanosec = uint32_t(wall % 1000000000);
}

dds_return_t write_vector(dds_entity_t writer, RemoteType type, const double* v, uint32_t n, char** names, const char* label,
                          std_msgs_msg_dds__MultiArrayDimension_& dim, const VectorStamp& stamp) {
  const dds_time_t source = stamp.source;
  if (type == RemoteType::kJointState) {
    sensor_msgs_msg_dds__JointState_ m{};
    m.header.stamp = stamp.ros;
    m.header.frame_id = const_cast<char*>(stamp.frame_id);
    m.name._length = m.name._maximum = n;
    m.name._buffer = names;
    m.position._length = m.position._maximum = n;
    m.position._buffer = const_cast<double*>(v);
    return dds_write_ts(writer, &m, source);
  }
  std_msgs_msg_dds__Float64MultiArray_ m{};
  dim.label = const_cast<char*>(label);
  dim.size = n;
  dim.stride = n;
  m.layout.dim._length = m.layout.dim._maximum = 1;
  m.layout.dim._buffer = &dim;
  m.layout.data_offset = 0;
  m.data._length = m.data._maximum = n;
  m.data._buffer = const_cast<double*>(v);
  return dds_write_ts(writer, &m, source);
}

bool vector_values(RemoteType type, const void* sample, const double*& values, uint32_t& length) {
  if (type == RemoteType::kJointState) {
    const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(sample);
    values = m->position._buffer, length = m->position._length;
    return m->name._length == 0 || m->name._length == length;
  }
  const auto* m = static_cast<const std_msgs_msg_dds__Float64MultiArray_*>(sample);
  values = m->data._buffer, length = m->data._length;
  return true;
}

bool image_from_snapshot(const unsigned char* raw, size_t n, const char* frame_id, sensor_msgs_msg_dds__Image_& m,
                         int& cv_type) {
  int32_t hdr[4];
  std::memcpy(hdr, raw, 16);
  const int rows = hdr[0], cols = hdr[1];
  cv_type = hdr[2];
  int bytes = 0;
  const char* enc = image_encoding(cv_type, hdr[3] != 0, bytes);
  if (!enc || rows <= 0 || cols <= 0 || size_t(rows) * size_t(cols) * size_t(bytes) + 16 != n) return false;
  stamp_now(m.header.stamp);
  m.header.frame_id = const_cast<char*>(frame_id);
  m.height = uint32_t(rows);
  m.width = uint32_t(cols);
  m.encoding = const_cast<char*>(enc);
  m.is_bigendian = 0;
  m.step = uint32_t(cols * bytes);
  m.data._length = m.data._maximum = uint32_t(n - 16);
  m.data._buffer = const_cast<unsigned char*>(raw + 16);
  return true;
}

const char* image_mismatch(const sensor_msgs_msg_dds__Image_& m, int cols, int rows, const char* encoding, uint32_t pixel_size,
                           size_t pixel_bytes) {
  const uint32_t row = uint32_t(cols) * pixel_size;
  if (m.width != uint32_t(cols) || m.height != uint32_t(rows)) return "its size is not the board's";
  if (!m.encoding || std::strcmp(m.encoding, encoding) != 0) return "its encoding is not the board's";
  if (m.is_bigendian > 1) return "its is_bigendian is neither 0 nor 1";
  if (m.step < row) return "its step is shorter than a row of the board";
  if (size_t(m.data._length) != size_t(m.step) * m.height || size_t(row) * m.height != pixel_bytes)
    return "its data length is not step x height";
  return nullptr;
}

void copy_image(const sensor_msgs_msg_dds__Image_& m, unsigned char* out, uint32_t pixel_size) {
  const size_t row = size_t(m.width) * pixel_size;
  const unsigned char* in = m.data._buffer;
  const bool swap = m.is_bigendian == 1 && (pixel_size == 2 || pixel_size == 4);
  if (!swap && m.step == row) {
    std::memcpy(out, in, row * m.height);
    return;
  }
  for (uint32_t y = 0; y < m.height; ++y, in += m.step, out += row) {
    if (!swap) {
      std::memcpy(out, in, row);
      continue;
    }
    for (size_t k = 0; k < row; k += pixel_size)  // one channel per pixel: its bytes reversed
      for (uint32_t b = 0; b < pixel_size; ++b) out[k + b] = in[k + pixel_size - 1 - b];
  }
}

sensor_msgs_msg_dds__Image_* new_image_sample(size_t pixel_bytes) {
  auto* img = static_cast<sensor_msgs_msg_dds__Image_*>(dds_alloc(sizeof(sensor_msgs_msg_dds__Image_)));
  std::memset(img, 0, sizeof *img);
  img->header.frame_id = dds_string_dup("");
  img->encoding = dds_string_dup("");
  img->data._buffer = static_cast<uint8_t*>(dds_alloc(pixel_bytes));
  img->data._maximum = uint32_t(pixel_bytes);
  img->data._length = 0;
  img->data._release = true;
  return img;
}

}  // namespace dds_detail
}  // namespace mca

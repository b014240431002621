// Reading a part from Python (access.h).
#include "access.h"

#include <opencv2/core.hpp>
#include <cstring>
#include <vector>

#include "mca/channel.h"
#include "mca/edge.h"
#include "mca/registry.h"

namespace mca::py {

pyb::tuple vector_of(const Part& part, const std::string& path) {
  Endpoint ep = parse_endpoint(path, {});
  const Module& m = part.get(join(ep.path, "."));
  const DataVector& v = m.vec(ep.kind);
  std::vector<size_t> idx;
  if (ep.has_selection) {
    for (const auto& item : ep.items) {
      auto i = v.find(item);
      if (!i) throw ConfigError(unknown_message("element", item, " of " + m.path() + "." + to_string(ep.kind), v.names()));
      idx.push_back(*i);
    }
  } else {
    for (size_t i = 0; i < v.size(); ++i) idx.push_back(i);
  }
  pyb::array_t<double> values(pyb::ssize_t(idx.size()));
  double* out = values.mutable_data();
  pyb::list names, units;
  for (size_t k = 0; k < idx.size(); ++k) {
    out[k] = v.get(idx[k]);
    names.append(v.element(idx[k]).name);
    units.append(v.element(idx[k]).unit);
  }
  return pyb::make_tuple(values, names, units);
}

namespace {

pyb::object image_of(const Blackboard<cv::Mat>& board) {
  auto r = board.read();
  if (!r || r->empty()) return pyb::none();
  const cv::Mat& m = *r;
  std::vector<pyb::ssize_t> shape = {m.rows, m.cols};
  if (m.channels() > 1) shape.push_back(m.channels());
  pyb::dtype dt;
  switch (m.depth()) {
    case CV_8U: dt = pyb::dtype::of<uint8_t>(); break;
    case CV_16U: dt = pyb::dtype::of<uint16_t>(); break;
    case CV_32F: dt = pyb::dtype::of<float>(); break;
    default: throw std::runtime_error("blackboard '" + board.name() + "': an image of OpenCV depth " + std::to_string(m.depth()));
  }
  pyb::array out(dt, shape);
  const size_t row = size_t(m.cols) * m.elemSize();
  auto* dst = static_cast<unsigned char*>(out.mutable_data());
  for (int y = 0; y < m.rows; ++y) std::memcpy(dst + row * size_t(y), m.ptr(y), row);
  return std::move(out);
}

pyb::object doubles_of(const Blackboard<std::vector<double>>& board) {
  auto r = board.read();
  if (!r) return pyb::none();
  pyb::array_t<double> out(pyb::ssize_t(r->size()));
  std::copy(r->begin(), r->end(), out.mutable_data());
  return std::move(out);
}

}  // namespace

pyb::object blackboard_of(const Part& part, const std::string& name) {
  BlackboardBase* b = part.blackboard(name);
  if (!b) {
    std::vector<std::string> names;
    for (const auto& [n, _] : part.blackboards()) names.push_back(n);
    throw pyb::key_error(unknown_message("blackboard", name, "", join(names)));
  }
  if (b->type() == std::type_index(typeid(cv::Mat))) return image_of(static_cast<const Blackboard<cv::Mat>&>(*b));
  if (b->type() == std::type_index(typeid(std::vector<double>)))
    return doubles_of(static_cast<const Blackboard<std::vector<double>>&>(*b));
  const BlackboardType* t = part.registry().find_blackboard(b->type());
  if (!t || !t->codec)
    throw std::runtime_error("blackboard '" + name + "' (" + part.registry().type_label(b->type()) +
                             ") has no channel form that Python could read");
  std::vector<unsigned char> raw(t->codec->snapshot_size(*b));
  const size_t n = t->codec->snapshot(*b, raw.data(), raw.size());
  if (n == 0) return pyb::none();
  std::string json;
  t->codec->encode(raw.data(), n, name, 0, json);
  return pyb::make_tuple(t->codec->schema_name, pyb::bytes(json));
}

std::string parameter_text(const pyb::handle& value) {
  if (pyb::isinstance<pyb::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (pyb::isinstance<pyb::int_>(value)) return pyb::str(value).cast<std::string>();
  if (pyb::isinstance<pyb::float_>(value)) return pyb::repr(value).cast<std::string>();
  if (pyb::isinstance<pyb::str>(value)) return value.cast<std::string>();
  throw pyb::type_error("a parameter value is a bool, int, float or str, not " +
                        pyb::str(value.get_type().attr("__name__")).cast<std::string>());
}

}  // namespace mca::py

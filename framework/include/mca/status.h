// Status and Result<T>: how mcakit reports a failure that is not exceptional (a refused
// parameter change, a file over its limit, a setting not permitted) without exceptions,
// empty strings that mean success, or bool plus an out-parameter.
//
//   mca::Status s = part.set_parameter("axis.pid.kp", "2");
//   if (!s) std::cerr << s.message() << "\n";           // why it was refused
//
//   mca::Result<int> r = parse_count(text);
//   if (!r) return r.status();                           // pass the error on
//   use(*r);
//
// An ok Status holds no string and allocates nothing; an error always says why.
#pragma once
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace mca {

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  // A failure with its reason ("" is allowed, but still a failure).
  static Status error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  // Why it failed; "" when ok.
  const std::string& message() const { return message_; }

 private:
  explicit Status(std::string message) : message_(std::move(message)), failed_(true) {}
  std::string message_;
  bool failed_ = false;
};

// A value, or the Status that says why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit, so `return value;` works
  // From an error Status; an ok Status here is a programming error (std::logic_error).
  Result(Status error) : status_(std::move(error)) {  // NOLINT: implicit, so `return Status::error(..)`
    if (status_.ok()) throw std::logic_error("mca::Result made from an ok Status without a value");
  }

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Status& status() const { return status_; }
  const std::string& message() const { return status_.message(); }

  // The value; std::logic_error with the message when there is none.
  T& value() & {
    check();
    return *value_;
  }
  const T& value() const& {
    check();
    return *value_;
  }
  T&& value() && {
    check();
    return std::move(*value_);
  }
  T value_or(T fallback) const& { return ok() ? *value_ : std::move(fallback); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  void check() const {
    if (!value_) throw std::logic_error("mca::Result has no value: " + status_.message());
  }
  std::optional<T> value_;
  Status status_;
};

}  // namespace mca

// A record sent between MPI ranks (processes.hpp), as bytes: the doubles'
// bits as they are (the ranks run the same binary on the same architecture),
// so the receiving rank has exactly what was computed.  The fit's starts, the
// study's rows and the posterior's values all travel in this one form.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ancfit::cli {

class RecordWriter {
 public:
  template <typename T>
  RecordWriter& put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "a record holds plain values");
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
    return *this;
  }
  // Length-prefixed, so that a record may hold several.
  RecordWriter& put_text(const std::string& text) {
    put<std::uint64_t>(text.size());
    bytes_ += text;
    return *this;
  }
  RecordWriter& put_doubles(const double* values, std::size_t count) {
    put<std::uint64_t>(count);
    if (count > 0) bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(double));
    return *this;
  }
  RecordWriter& put_doubles(const std::vector<double>& values) { return put_doubles(values.data(), values.size()); }
  const std::string& bytes() const { return bytes_; }
  std::string take_bytes() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

// Reads what a RecordWriter wrote, in the same order.  `what` names the
// record in the errors ("a start's record from rank 2"): a record cut short
// or with bytes left over throws std::runtime_error.
class RecordReader {
 public:
  RecordReader(const std::string& bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}
  template <typename T>
  T take() {
    static_assert(std::is_trivially_copyable_v<T>, "a record holds plain values");
    T value;
    need(sizeof value);
    std::memcpy(&value, bytes_.data() + at_, sizeof value);
    at_ += sizeof value;
    return value;
  }
  std::string take_text() {
    const auto length = take<std::uint64_t>();
    need(length);
    std::string text = bytes_.substr(at_, length);
    at_ += length;
    return text;
  }
  std::vector<double> take_doubles() {
    const auto count = take<std::uint64_t>();
    if (count > (bytes_.size() - at_) / sizeof(double)) throw std::runtime_error(what_ + " is cut short");
    std::vector<double> values(count);
    if (count > 0) std::memcpy(values.data(), bytes_.data() + at_, count * sizeof(double));  // data() may be null
    at_ += count * sizeof(double);
    return values;
  }
  bool done() const { return at_ == bytes_.size(); }
  // Every byte read: a record longer than its reader expects is malformed.
  void finish() const {
    if (!done())
      throw std::runtime_error(what_ + " is malformed (" + std::to_string(bytes_.size() - at_) + " bytes left over)");
  }

 private:
  void need(std::uint64_t count) const {
    if (count > bytes_.size() - at_) throw std::runtime_error(what_ + " is cut short");
  }
  const std::string& bytes_;
  std::string what_;
  std::size_t at_ = 0;
};

}  // namespace ancfit::cli

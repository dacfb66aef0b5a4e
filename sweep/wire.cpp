#include "sweep/wire.hpp"

#include <cstring>
#include <stdexcept>

namespace pipeflow::wire {

void Writer::raw(std::uint64_t v, int n) {
  for (int k = 0; k < n; ++k) buf_.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}
Writer& Writer::i64(std::int64_t v) {
  raw(static_cast<std::uint64_t>(v), 8);
  return *this;
}
Writer& Writer::f64(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  raw(u, 8);
  return *this;
}
Writer& Writer::str(const std::string& s) {
  i64(static_cast<std::int64_t>(s.size()));
  buf_.insert(buf_.end(), s.begin(), s.end());
  return *this;
}
Writer& Writer::bytes(const Bytes& b) {
  i64(static_cast<std::int64_t>(b.size()));
  buf_.insert(buf_.end(), b.begin(), b.end());
  return *this;
}
Writer& Writer::f64s(const std::vector<double>& v) {
  i64(static_cast<std::int64_t>(v.size()));
  for (double x : v) f64(x);
  return *this;
}
Writer& Writer::f32s(const std::vector<float>& v) {
  i64(static_cast<std::int64_t>(v.size()));
  for (float x : v) {
    std::uint32_t u;
    std::memcpy(&u, &x, 4);
    raw(u, 4);
  }
  return *this;
}
Writer& Writer::results(const db::RunResults& r) {
  i64(static_cast<std::int64_t>(r.scalars.size()));
  for (const auto& [name, value] : r.scalars) str(name).f64(value);
  i64(static_cast<std::int64_t>(r.series.size()));
  for (const auto& c : r.series) str(c.name).f64s(c.values);
  i64(static_cast<std::int64_t>(r.maps.size()));
  for (const auto& m : r.maps) {
    str(m.name).i64(m.rows).i64(m.cols).f64(m.t0).f64(m.dt).f64(m.z0).f64(m.dz).f32s(m.data);
  }
  return str(r.stop_reason).f64(r.wall_seconds).str(r.engine_version);
}

std::uint64_t Reader::raw(int n) {
  if (end_ - p_ < n) throw std::runtime_error(what_ + ": message truncated");
  std::uint64_t v = 0;
  for (int k = 0; k < n; ++k) v |= static_cast<std::uint64_t>(p_[k]) << (8 * k);
  p_ += n;
  return v;
}
std::size_t Reader::count(std::size_t element_bytes) {
  const std::int64_t n = i64();
  const auto left = static_cast<std::size_t>(end_ - p_);
  if (n < 0 || static_cast<std::uint64_t>(n) > left / element_bytes)
    throw std::runtime_error(what_ + ": bad length " + std::to_string(n) + " (" + std::to_string(left) + " bytes left)");
  return static_cast<std::size_t>(n);
}
std::int64_t Reader::i64() { return static_cast<std::int64_t>(raw(8)); }
double Reader::f64() {
  const std::uint64_t u = raw(8);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}
std::string Reader::str() {
  const std::size_t n = count(1);
  std::string s(reinterpret_cast<const char*>(p_), n);
  p_ += n;
  return s;
}
Bytes Reader::bytes() {
  const std::size_t n = count(1);
  Bytes b(p_, p_ + n);
  p_ += n;
  return b;
}
std::vector<double> Reader::f64s() {
  std::vector<double> v(count(8));
  for (auto& x : v) x = f64();
  return v;
}
std::vector<float> Reader::f32s() {
  std::vector<float> v(count(4));
  for (auto& x : v) {
    const auto u = static_cast<std::uint32_t>(raw(4));
    std::memcpy(&x, &u, 4);
  }
  return v;
}
db::RunResults Reader::results() {
  db::RunResults r;
  for (std::size_t k = count(16); k > 0; --k) {  // each scalar: name length + value, >= 16 bytes
    std::string name = str();
    r.scalars[name] = f64();
  }
  for (std::size_t k = count(16); k > 0; --k) {
    db::SeriesColumn c;
    c.name = str();
    c.values = f64s();
    r.series.push_back(std::move(c));
  }
  for (std::size_t k = count(64); k > 0; --k) {
    db::SpaceTimeMap m;
    m.name = str();
    m.rows = static_cast<int>(i64());
    m.cols = static_cast<int>(i64());
    m.t0 = f64();
    m.dt = f64();
    m.z0 = f64();
    m.dz = f64();
    m.data = f32s();
    if (m.rows < 0 || m.cols < 0 ||
        static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols) != m.data.size())
      throw std::runtime_error(what_ + ": map " + m.name + " has " + std::to_string(m.data.size()) +
                               " values for " + std::to_string(m.rows) + " x " + std::to_string(m.cols));
    r.maps.push_back(std::move(m));
  }
  r.stop_reason = str();
  r.wall_seconds = f64();
  r.engine_version = str();
  return r;
}
void Reader::expect_end() const {
  if (p_ != end_) throw std::runtime_error(what_ + ": " + std::to_string(end_ - p_) + " unexpected bytes at the end");
}

}  // namespace pipeflow::wire

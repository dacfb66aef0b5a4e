// Byte encoding of the messages of the MPI mode (sweep/mpi_campaign.cpp): a run handed to a
// worker, checkpoints and results sent back. Little-endian, length-prefixed, independent of MPI
// (so that it is built and unit-tested without it). Decoding checks every length and throws
// std::runtime_error on a truncated or malformed message.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "db/store.hpp"

namespace pipeflow::wire {

using Bytes = std::vector<std::uint8_t>;

class Writer {
 public:
  Writer& i64(std::int64_t v);
  Writer& f64(double v);          ///< bit pattern kept exactly (NaN payloads, -0)
  Writer& str(const std::string& s);
  Writer& bytes(const Bytes& b);
  Writer& f64s(const std::vector<double>& v);
  Writer& f32s(const std::vector<float>& v);
  Writer& results(const db::RunResults& r);
  const Bytes& data() const { return buf_; }
  Bytes take() { return std::move(buf_); }

 private:
  void raw(std::uint64_t v, int n);
  Bytes buf_;
};

class Reader {
 public:
  Reader(const Bytes& b, std::string what) : p_(b.data()), end_(b.data() + b.size()), what_(std::move(what)) {}
  std::int64_t i64();
  double f64();
  std::string str();
  Bytes bytes();
  std::vector<double> f64s();
  std::vector<float> f32s();
  db::RunResults results();
  bool at_end() const { return p_ == end_; }
  void expect_end() const;  ///< throws if bytes are left over

 private:
  std::uint64_t raw(int n);
  std::size_t count(std::size_t element_bytes);  ///< a length prefix, checked against what is left
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::string what_;
};

}  // namespace pipeflow::wire

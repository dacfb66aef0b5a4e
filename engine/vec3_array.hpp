// Vec3Array: n three-vectors stored as three component arrays (all x, then all y, then all z)
// in one buffer aligned to 64 bytes, each component padded to a multiple of kVec3Pad doubles.
// Grain loops read x[], y[] and z[] with whole SIMD registers (engine/simd.hpp); everything
// else reads element i as an Eigen 3-vector view, a[i], with the stride of the padded length.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <new>
#include <utility>
#include <vector>

#include "engine/types.hpp"

namespace pipeflow {

/// Component padding [doubles]: one AVX-512 register, one 64-byte cache line.
inline constexpr std::size_t kVec3Pad = 8;

/// std::allocator with 64-byte alignment (a cache line; the widest SIMD load).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  friend bool operator==(const CacheLineAllocator&, const CacheLineAllocator&) { return true; }
};

/// The three component pointers of a Vec3Array, taken once before a loop: held in locals, they
/// are not reloaded after every store the way the array's own members are.
template <class T>
struct Vec3Ptr {
  T* x;
  T* y;
  T* z;
  Vec3 get(std::size_t i) const { return {x[i], y[i], z[i]}; }
  void set(std::size_t i, const Vec3& b) const {
    x[i] = b.x();
    y[i] = b.y();
    z[i] = b.z();
  }
  void add(std::size_t i, const Vec3& b) const {
    x[i] += b.x();
    y[i] += b.y();
    z[i] += b.z();
  }
  void sub(std::size_t i, const Vec3& b) const {
    x[i] -= b.x();
    y[i] -= b.y();
    z[i] -= b.z();
  }
};

class Vec3Array {
 public:
  using Ref = Eigen::Map<Vec3, 0, Eigen::InnerStride<>>;
  using ConstRef = Eigen::Map<const Vec3, 0, Eigen::InnerStride<>>;

  Vec3Array() = default;
  explicit Vec3Array(std::size_t n) { resize(n); }
  Vec3Array(const Vec3Array&) = default;
  Vec3Array& operator=(const Vec3Array&) = default;
  /// A moved-from array is empty (size and stride 0), not a size without storage.
  Vec3Array(Vec3Array&& o) noexcept
      : data_(std::move(o.data_)), n_(std::exchange(o.n_, 0)), stride_(std::exchange(o.stride_, 0)) {}
  Vec3Array& operator=(Vec3Array&& o) noexcept {
    data_ = std::move(o.data_);
    n_ = std::exchange(o.n_, 0);
    stride_ = std::exchange(o.stride_, 0);
    o.data_.clear();
    return *this;
  }

  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  /// Length of each component (a multiple of kVec3Pad, >= size(); the rest is zero).
  std::size_t stride() const { return stride_; }

  Ref operator[](std::size_t i) { return Ref(data_.data() + i, Eigen::InnerStride<>(stride())); }
  ConstRef operator[](std::size_t i) const {
    return ConstRef(data_.data() + i, Eigen::InnerStride<>(stride()));
  }

  /// Element i by value, and component-wise writes (inlined plain loads and stores; Eigen leaves
  /// expression assignments into a strided view out of line).
  Vec3 get(std::size_t i) const {
    const double* d = data_.data() + i;
    return {d[0], d[stride_], d[2 * stride_]};
  }
  void set(std::size_t i, const Vec3& a) {
    double* d = data_.data() + i;
    d[0] = a.x();
    d[stride_] = a.y();
    d[2 * stride_] = a.z();
  }

  Vec3Ptr<double> ptr() { return {x(), y(), z()}; }
  Vec3Ptr<const double> ptr() const { return {x(), y(), z()}; }

  double* x() { return data_.data(); }
  double* y() { return data_.data() + stride_; }
  double* z() { return data_.data() + 2 * stride_; }
  const double* x() const { return data_.data(); }
  const double* y() const { return data_.data() + stride_; }
  const double* z() const { return data_.data() + 2 * stride_; }
  /// Component c (0: x, 1: y, 2: z).
  double* component(int c) { return data_.data() + static_cast<std::size_t>(c) * stride_; }
  const double* component(int c) const { return data_.data() + static_cast<std::size_t>(c) * stride_; }

  /// Keeps the first min(n, size()) elements; new elements and the padding are zero.
  void resize(std::size_t n) {
    if (n > stride_) {
      reserve_stride(padded(n));
    } else {
      for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t i = n; i < n_; ++i) data_[c * stride_ + i] = 0.0;
    }
    n_ = n;
  }
  /// Appends a (amortised O(1): the padded length grows by doubling).
  void push_back(const Vec3& a) {
    if (n_ == stride_) reserve_stride(stride_ ? 2 * stride_ : kVec3Pad);
    (*this)[n_++] = a;
  }

  /// The elements interleaved (x0 y0 z0 x1 ...): the layout of a std::vector<Vec3>.
  std::vector<Vec3> to_vector() const {
    std::vector<Vec3> out(n_);
    for (std::size_t i = 0; i < n_; ++i) out[i] = (*this)[i];
    return out;
  }
  static Vec3Array from_vector(const std::vector<Vec3>& v) {
    Vec3Array a(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) a[i] = v[i];
    return a;
  }

  /// Bit-for-bit equality of the first size() elements (the padding is zero in both).
  friend bool operator==(const Vec3Array& a, const Vec3Array& b) {
    if (a.n_ != b.n_) return false;
    for (int c = 0; c < 3; ++c)
      if (a.n_ && std::memcmp(a.component(c), b.component(c), a.n_ * sizeof(double)) != 0) return false;
    return true;
  }

 private:
  static std::size_t padded(std::size_t n) { return (n + kVec3Pad - 1) / kVec3Pad * kVec3Pad; }
  void reserve_stride(std::size_t s) {
    std::vector<double, CacheLineAllocator<double>> d(3 * s, 0.0);
    for (std::size_t c = 0; c < 3; ++c)
      if (n_) std::memcpy(d.data() + c * s, data_.data() + c * stride_, n_ * sizeof(double));
    data_.swap(d);
    stride_ = s;
  }

  std::vector<double, CacheLineAllocator<double>> data_;
  std::size_t n_ = 0, stride_ = 0;
};

}  // namespace pipeflow

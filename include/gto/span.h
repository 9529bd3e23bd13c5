/// @file
/// A read-only view of contiguous elements: std::span's role in a C++17 code base.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace gto {

/// Pointer and length over contiguous T; implicitly made from a vector or std::array.
template <typename T>
class Span {
 public:
  /// Empty view.
  constexpr Span() = default;
  /// View of n elements starting at p.
  constexpr Span(T* p, std::size_t n) : data_(p), size_(n) {}
  /// View of a vector's elements (the vector must outlive the view).
  template <typename U, typename A>
  Span(const std::vector<U, A>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: like std::span
  /// View of a mutable vector's elements.
  template <typename U, typename A>
  Span(std::vector<U, A>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: like std::span
  /// View of a std::array's elements.
  template <typename U, std::size_t N>
  constexpr Span(const std::array<U, N>& a) : data_(a.data()), size_(N) {}  // NOLINT

  /// Number of elements.
  constexpr std::size_t size() const { return size_; }
  /// True if there are none.
  constexpr bool empty() const { return size_ == 0; }
  /// First element's address.
  constexpr T* data() const { return data_; }
  /// Element i (unchecked).
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  /// Iterator to the first element.
  constexpr T* begin() const { return data_; }
  /// Iterator past the last element.
  constexpr T* end() const { return data_ + size_; }
  /// The elements [offset, offset + count).
  constexpr Span subspan(std::size_t offset, std::size_t count) const { return Span(data_ + offset, count); }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace gto

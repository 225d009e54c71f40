// A minimal non-owning view over contiguous memory (C++17 has no std::span).
// Engine functions take spans and write into caller-owned buffers, so the
// caller decides where memory lives and hot loops never allocate.
#ifndef CIRCUMPLEX_ENGINE_COMMON_SPAN_H_
#define CIRCUMPLEX_ENGINE_COMMON_SPAN_H_

#include <cassert>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace circumplex {

template <typename T>
class Span {
 public:
  Span() = default;
  Span(T* data, size_t size) : data_(data), size_(size) {}
  // Views a vector; a Span<const T> binds to a const vector too.
  template <typename U, typename A,
            typename = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]>>>
  Span(std::vector<U, A>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT
  template <typename U, typename A,
            typename = std::enable_if_t<std::is_convertible_v<const U (*)[], T (*)[]>>>
  Span(const std::vector<U, A>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT
  // Span<T> converts to Span<const T>.
  template <typename U, typename = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]>>>
  Span(Span<U> other) : data_(other.data()), size_(other.size()) {}  // NOLINT

  T* data() const { return data_; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](size_t i) const {
    assert(i < size_);
    return data_[i];
  }
  T* begin() const { return data_; }
  T* end() const { return data_ + size_; }
  Span subspan(size_t offset, size_t count) const {
    assert(offset + count <= size_);
    return Span(data_ + offset, count);
  }

 private:
  T* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_SPAN_H_

// A value per section of an arm, from the base: fixed capacity kMaxSections, no allocation.
#pragma once

#include <array>
#include <cassert>
#include <initializer_list>

namespace roadmap {

// An arm has 1 to kMaxSections sections.
constexpr int kMaxSections = 5;

template <class T>
class PerSection {
 public:
  PerSection() = default;
  explicit PerSection(int n, const T& value = T()) : n_(n) {
    assert(n >= 0 && n <= kMaxSections);
    for (int i = 0; i < n; ++i) v_[i] = value;
  }

  // Precondition: at most kMaxSections values.
  PerSection(std::initializer_list<T> values) {
    assert(values.size() <= kMaxSections);
    for (const T& v : values) v_[n_++] = v;
  }

  int size() const { return n_; }
  bool empty() const { return n_ == 0; }
  // Precondition: 0 <= i < size().
  T& operator[](int i) {
    assert(i >= 0 && i < n_);
    return v_[i];
  }
  const T& operator[](int i) const {
    assert(i >= 0 && i < n_);
    return v_[i];
  }
  T& back() { return v_[n_ - 1]; }
  const T& back() const { return v_[n_ - 1]; }
  T* begin() { return v_.data(); }
  T* end() { return v_.data() + n_; }
  const T* begin() const { return v_.data(); }
  const T* end() const { return v_.data() + n_; }
  // Precondition: size() < kMaxSections.
  void push_back(const T& value) {
    assert(n_ < kMaxSections);
    v_[n_++] = value;
  }

 private:
  std::array<T, kMaxSections> v_{};
  int n_ = 0;
};

template <class T>
bool operator==(const PerSection<T>& a, const PerSection<T>& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i])) return false;
  return true;
}
template <class T>
bool operator!=(const PerSection<T>& a, const PerSection<T>& b) {
  return !(a == b);
}

}  // namespace roadmap

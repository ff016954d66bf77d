// A value per section of an arm, from the base: fixed capacity kMaxSections, no allocation.
#pragma once

#include <array>
#include <cassert>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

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
  void push_back(T&& value) {
    assert(n_ < kMaxSections);
    v_[n_++] = std::move(value);
  }

 private:
  std::array<T, kMaxSections> v_{};
  int n_ = 0;
};

// Calls f(std::integral_constant<int, n>{}) for n = sections: the one switch from an arm's section count
// to the code generated per count (kernels, solvers, trajectories). `name` says in the error what was
// counted when `sections` is outside 1..kMaxSections (std::invalid_argument).
template <class F>
decltype(auto) withSectionCount(int sections, F&& f, const char* name = "sections") {
  static_assert(kMaxSections == 5, "one case per section count");
  switch (sections) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 5:
      return f(std::integral_constant<int, 5>{});
  }
  throw std::invalid_argument(std::string(name) + ": an arm has 1 to " + std::to_string(kMaxSections) +
                              " sections, not " + std::to_string(sections));
}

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

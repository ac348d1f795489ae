// A non-owning reference to a callable: what a blocking helper or a loop calls back into,
// without a heap-allocated std::function.
#pragma once

#include <type_traits>
#include <utility>

namespace marvel::hal {

template <class Signature>
class FunctionRef;

/// Refers to a callable `R(Args...)` that must outlive the reference. Empty when
/// default-constructed (operator bool is false; calling it is not allowed). Copying copies the
/// reference. Allocates nothing.
template <class R, class... Args>
class FunctionRef<R(Args...)> {
 public:
  FunctionRef() noexcept = default;
  template <class F>
  requires(!std::is_same_v<std::remove_cvref_t<F>, FunctionRef> &&
           std::is_invocable_r_v<R, F&, Args...>) FunctionRef(F& callable)
  noexcept  // NOLINT(google-explicit-constructor)
      : object_(const_cast<void*>(static_cast<const void*>(&callable))),
        call_([](void* object, Args... args) -> R {
          return (*static_cast<F*>(object))(std::forward<Args>(args)...);
        }) {}
  [[nodiscard]] explicit operator bool() const noexcept { return call_ != nullptr; }
  R operator()(Args... args) const { return call_(object_, std::forward<Args>(args)...); }

 private:
  void* object_ = nullptr;
  R (*call_)(void*, Args...) = nullptr;
};

}  // namespace marvel::hal

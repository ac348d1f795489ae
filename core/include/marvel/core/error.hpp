// Error values of the core layer: what a core stage reports instead of throwing.
#pragma once

#include <cstdint>
#include <expected>
#include <string_view>

namespace marvel::core {

/// Errors a core stage can return. Core never throws; every fallible call returns
/// `std::expected<T, core::Error>`. Overflow of a fixed capacity is *not* an error: it is
/// counted (see bounded.hpp) and the stage carries on with what fit.
enum class Error : std::uint8_t {
  invalid_argument,   ///< A parameter is outside its documented range (e.g. negative sigma).
  size_mismatch,      ///< Two inputs that must agree in size do not (left/right images).
  capacity_exceeded,  ///< An input is larger than the compiled capacity (image too big for the
                      ///< profile).
  empty_input,        ///< An input that must hold data is empty.
  not_found,          ///< A looked-up item (profile, model, stage) does not exist.
  numeric_failure,    ///< A computation produced a non-finite value or a singular system.
  not_converged,      ///< An iterative step hit its iteration limit without meeting its test.
};

/// Stable, human-readable name of an error ("capacity_exceeded", ...).
[[nodiscard]] std::string_view to_string(Error error) noexcept;

template <class T>
using Result = std::expected<T, Error>;

}  // namespace marvel::core

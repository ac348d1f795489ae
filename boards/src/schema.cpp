// Words for the board schema's value types.
#include "marvel/boards/schema.hpp"

namespace marvel::boards {

std::string_view to_string(ValueType type) noexcept {
  switch (type) {
    case ValueType::integer: return "integer";
    case ValueType::number: return "number";
    case ValueType::string: return "string";
    case ValueType::path: return "path";
    case ValueType::boolean: return "boolean";
  }
  return "unknown";
}

}  // namespace marvel::boards

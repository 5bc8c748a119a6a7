#pragma once
/// @file errors.hpp
/// The engine's input errors, structured: which item (what and index), which of its fields, and
/// why. Bindings expose them as swarmnav._core.EngineError (a ValueError) with these attributes,
/// so that Python can name the scenario key path; what() keeps the engine's one-line message.
#include <stdexcept>
#include <string>

namespace swarmnav {

class EngineError : public std::invalid_argument {
 public:
  /// @param item "world", "robot" or "obstacle"   @param index the item's index (−1 for world)
  /// @param field the setting at fault ("radius", "points", "position", ...; may be empty)
  /// @param reason why, without the item's name   @param message the full one-line message
  EngineError(std::string item, int index, std::string field, std::string reason, const std::string& message)
      : std::invalid_argument(message),
        item_(std::move(item)),
        field_(std::move(field)),
        reason_(std::move(reason)),
        index_(index) {}
  const std::string& item() const { return item_; }
  int index() const { return index_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string item_, field_, reason_;
  int index_;
};

}  // namespace swarmnav

#pragma once
/// @file errors.hpp
/// The engine's input errors, structured: which item (what and index), which of its fields, and
/// why; for a conflict between two items (a start overlap), the other one. Bindings expose them
/// as swarmnav._core.EngineError (a ValueError) with these attributes, so that Python can name the
/// scenario key path (and the other item in its own words); what() keeps the engine's one line.
#include <stdexcept>
#include <string>

namespace swarmnav {

class EngineError : public std::invalid_argument {
 public:
  /// @param item "world", "robot" or "obstacle"   @param index the item's index (−1 for world)
  /// @param field the setting at fault ("radius", "points", "position", ...; may be empty)
  /// @param reason why, without the item's name   @param message the full one-line message
  /// @param other_item, other_index the item this one conflicts with ("robot", "obstacle"; "" and −1 if none)
  EngineError(std::string item, int index, std::string field, std::string reason, const std::string& message,
              std::string other_item = {}, int other_index = -1)
      : std::invalid_argument(message),
        item_(std::move(item)),
        field_(std::move(field)),
        reason_(std::move(reason)),
        other_item_(std::move(other_item)),
        index_(index),
        other_index_(other_index) {}
  const std::string& item() const { return item_; }
  int index() const { return index_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  const std::string& otherItem() const { return other_item_; }
  int otherIndex() const { return other_index_; }

 private:
  std::string item_, field_, reason_, other_item_;
  int index_, other_index_;
};

}  // namespace swarmnav

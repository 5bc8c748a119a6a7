#pragma once
/// @file controller.hpp
/// The controller interface: one robot's perception record and its own memory in, one decision out.
/// Generic: a controller kind declares its force terms and events and owns its memory type; nothing
/// here belongs to one kind (the paper's controller is in paper_controller.hpp).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Most force terms a decision can carry (a kind declares how many it uses, in order). Four, as
/// many as every kind uses today: a decision per robot is copied every step, and 8 slots (216
/// bytes instead of 120) measured up to 5 % slower at 10,000 robots (BENCHMARKS.md). A kind with
/// more terms raises it here.
constexpr int kMaxTerms = 4;

/// One force term a controller declares: its name and the sign it enters the force with, so that
/// u = Σ_k sign_k · weight_k · term_k (the paper's damping enters with −1). For introspection
/// (recordings, plots, replay); the controller computes its force itself.
struct TermInfo {
  std::string name;
  double sign = 1.0;
};

/// Everything one controller call decided: the force and why, as a table of terms and an event.
struct Decision {
  Vec2 force{0.0, 0.0};  ///< u_i, m/s² (unit mass)
  /// The unweighted terms, in the order of Controller::terms(); unused entries stay zero
  /// (Eigen does not zero itself, so say it).
  std::array<Vec2, kMaxTerms> terms{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
  std::array<double, kMaxTerms> weights{};  ///< the weight of each term
  int event = 0;                            ///< index into Controller::eventNames()
};

/// One field of a robot's memory, as introspection shows it.
struct MemoryField {
  enum Kind { Float, Int, Bool };
  std::string name;
  double value = 0.0;
  Kind kind = Float;
};

/// The memories of every robot of one world, for one controller kind. Made by the controller
/// (Controller::makeMemory), owned by the world; only the controller knows the type inside.
class ControllerMemory {
 public:
  virtual ~ControllerMemory() = default;
  virtual int size() const = 0;
  /// Robot i's memory as named values (introspection, Python's World.memory).
  virtual std::vector<MemoryField> fields(int i) const = 0;
};

/// A navigation controller. decideRobot() is called concurrently for different robots: it must
/// read only the perception record and write only robot `robot`'s memory (the locality rule).
/// A controller holds no per-world state, so one instance can drive many worlds.
class Controller {
 public:
  virtual ~Controller() = default;
  /// The memories for a world of `robots` robots, each in its start state.
  virtual std::unique_ptr<ControllerMemory> makeMemory(int robots) const = 0;
  /// Robot `robot`'s decision; `memory` is what makeMemory made for this world.
  virtual Decision decideRobot(const Perception& perception, ControllerMemory& memory, int robot) const = 0;
  /// Names of the events that Decision::event indexes.
  virtual std::vector<std::string> eventNames() const = 0;
  /// The force terms Decision::terms holds, in order (at most kMaxTerms).
  virtual std::vector<TermInfo> terms() const = 0;
};

/// The memories of a kind whose per-robot memory is the struct M. M lists its fields for
/// introspection with `std::vector<MemoryField> fields() const`.
template <class M>
class MemoryVector final : public ControllerMemory {
 public:
  explicit MemoryVector(int robots) : slots(static_cast<std::size_t>(robots)) {}
  int size() const override { return static_cast<int>(slots.size()); }
  std::vector<MemoryField> fields(int i) const override { return slots.at(static_cast<std::size_t>(i)).fields(); }
  std::vector<M> slots;
};

/// Base of a controller kind with its own memory type M: the kind implements
///   Decision decide(const Perception&, M& memory) const;
/// and sees exactly one robot's perception and memory, never an index or another robot's slot.
/// (CRTP: the per-robot call stays one virtual call, as with a plain interface.)
template <class Derived, class M>
class ControllerWithMemory : public Controller {
 public:
  using Memory = M;
  std::unique_ptr<ControllerMemory> makeMemory(int robots) const final {
    return std::make_unique<MemoryVector<M>>(robots);
  }
  Decision decideRobot(const Perception& perception, ControllerMemory& memory, int robot) const final {
    auto& slots = static_cast<MemoryVector<M>&>(memory).slots;
    return static_cast<const Derived*>(this)->decide(perception, slots[static_cast<std::size_t>(robot)]);
  }
};

/// The memory of a kind that keeps nothing but its own clock.
struct ClockMemory {
  double time = 0.0;  ///< own clock, s
  std::vector<MemoryField> fields() const { return {{"time", time, MemoryField::Float}}; }
};

}  // namespace swarmnav

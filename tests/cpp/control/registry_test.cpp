// The controller registry: every kind with its tables, parameters checked once (names, ranges,
// whole numbers), a controller made from overrides equal to one built by hand, and a kind's own
// memory type reached only through its robot's slot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmnav/control/controller_params.hpp"
#include "swarmnav/control/paper_controller.hpp"
#include "swarmnav/control/registry.hpp"
#include "swarmnav/control/target_controller.hpp"

using namespace swarmnav;

namespace {

/// A perception with a neighbour and two ray hits, so that every paper term is non-zero.
struct Scene {
  std::vector<NeighbourReading> neighbours{{Vec2(2, 0), Vec2(0.1, 0), 2.0}};
  std::vector<ObstacleReading> obstacles{{Vec2(1, 0), 1.0, 0}, {Vec2(0.98, 0.2), 1.0, 1}};
  Perception p;
  Scene() {
    p.velocity = Vec2(0.5, 0.2);
    p.target = Vec2(50, 0);
    p.neighbours = {neighbours.data(), neighbours.size()};
    p.obstacles = {obstacles.data(), obstacles.size()};
  }
};

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

/// A kind of this file: counts its own decisions in its own memory type.
struct CountingMemory {
  int decisions = 0;
  std::vector<MemoryField> fields() const { return {{"decisions", double(decisions), MemoryField::Int}}; }
};

class CountingController final : public ControllerWithMemory<CountingController, CountingMemory> {
 public:
  Decision decide(const Perception& p, CountingMemory& memory) const {
    ++memory.decisions;
    Decision d;
    d.terms[0] = p.target - p.position;
    d.weights[0] = 3.0;
    d.force = 3.0 * d.terms[0];
    d.event = memory.decisions > 1 ? 1 : 0;
    return d;
  }
  std::vector<std::string> eventNames() const override { return {"first", "later"}; }
  std::vector<TermInfo> terms() const override { return {{"pull", 1.0}}; }
};

}  // namespace

TEST(ControllerRegistry, ListsEveryKindOnceThePaperFirst) {
  const auto& kinds = controllerKindNames();
  ASSERT_FALSE(kinds.empty());
  EXPECT_EQ(kinds.front(), "paper");
  for (const char* k : {"paper", "orca", "social_force", "bug2", "potential_field", "target_only"})
    EXPECT_TRUE(isControllerKind(k)) << k;
  EXPECT_EQ(std::set<std::string>(kinds.begin(), kinds.end()).size(), kinds.size());
  EXPECT_FALSE(isControllerKind("python"));  // a Python controller is the bindings' (batch) seam
}

TEST(ControllerRegistry, EveryKindsTableIsDocumentedAndItsDefaultsValid) {
  for (const auto& name : controllerKindNames()) {
    SCOPED_TRACE(name);
    const ControllerKind& k = controllerKind(name);
    EXPECT_FALSE(k.description.empty());
    EXPECT_FALSE(k.events.empty());
    ASSERT_LE(k.terms.size(), static_cast<std::size_t>(kMaxTerms));
    std::set<std::string> seen;
    for (const auto& p : k.parameters) {
      EXPECT_TRUE(seen.insert(p.name).second) << p.name;
      EXPECT_FALSE(p.unit.empty()) << p.name;
      EXPECT_FALSE(p.description.empty()) << p.name;
      EXPECT_EQ(parameterProblem(p, p.default_value), "") << p.name;
      if (p.type == ParameterSpec::Choice) {
        EXPECT_EQ(p.max, double(p.choices.size() - 1)) << p.name;
      }
    }
    // The controller made with the defaults declares the kind's terms and events.
    const auto c = makeController(name);
    EXPECT_EQ(c->eventNames(), k.events);
    ASSERT_EQ(c->terms().size(), k.terms.size());
    for (std::size_t t = 0; t < k.terms.size(); ++t) {
      EXPECT_EQ(c->terms()[t].name, k.terms[t].name);
      EXPECT_EQ(c->terms()[t].sign, k.terms[t].sign);
    }
  }
}

TEST(ControllerRegistry, PaperTablesComeFromThePaperController) {
  const ControllerKind& k = controllerKind("paper");
  ASSERT_EQ(k.parameters.size(), controllerParameters().size());
  const ControllerParams defaults;
  for (std::size_t i = 0; i < k.parameters.size(); ++i) {
    EXPECT_EQ(k.parameters[i].name, controllerParameters()[i].name);
    EXPECT_EQ(k.parameters[i].default_value, controllerParameters()[i].get(defaults)) << k.parameters[i].name;
  }
  ASSERT_EQ(k.terms.size(), 4u);
  const char* names[4] = {"target", "group", "obstacle", "damping"};
  const double signs[4] = {1, 1, 1, -1};  // eq. 1: u = α·target + β·group + γ·obstacle − δ·damping
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(k.terms[t].name, names[t]);
    EXPECT_EQ(k.terms[t].sign, signs[t]);
  }
  EXPECT_EQ(k.events, eventNames());
}

TEST(ControllerRegistry, MadeFromOverridesEqualsBuiltByHand) {
  ControllerParams hand;
  hand.d_formation = 3.0;
  hand.use_group = false;
  hand.cluster_order = ClusterOrder::Sequential;
  const PaperController byHand(hand);
  const auto made = makeController("paper", {{"d_formation", 3.0}, {"use_group", 0.0}, {"cluster_order", 0.0}});
  Scene s;
  auto memory = made->makeMemory(1);
  PaperMemory m;
  for (int step = 0; step < 3; ++step) {  // the memory advances the same way too
    const Decision a = made->decideRobot(s.p, *memory, 0);
    const Decision b = byHand.decide(s.p, m);
    EXPECT_EQ(a.force, b.force);
    for (int t = 0; t < kMaxTerms; ++t) {
      EXPECT_EQ(a.terms[t], b.terms[t]) << t;
      EXPECT_EQ(a.weights[t], b.weights[t]) << t;
    }
    EXPECT_EQ(a.event, b.event);
    for (int t = 4; t < kMaxTerms; ++t) EXPECT_EQ(a.terms[t], Vec2::Zero()) << "unused term " << t;
  }
}

TEST(ControllerRegistry, ChecksKindsAndParametersOnce) {
  EXPECT_EQ(messageOf([] { controllerKind("nope"); }).rfind("controller.kind: 'nope' is not one of paper, ", 0), 0u);
  EXPECT_EQ(messageOf([] { makeController("paper", {{"nope", 1.0}}); }),
            "controller.nope: unknown parameter of controller kind paper");
  EXPECT_EQ(messageOf([] { makeController("paper", {{"d_formation", NAN}}); }),
            "controller.d_formation: must be finite (got nan)");
  EXPECT_EQ(messageOf([] { makeController("paper", {{"d_formation", -1.0}}); }),
            "controller.d_formation: must be within [0, 10000] m (got -1)");
  EXPECT_EQ(messageOf([] { makeController("paper", {{"group_law", 1.5}}); }),
            "controller.group_law: must be a whole number (got 1.5)");
  EXPECT_EQ(messageOf([] { makeController("paper", {{"group_law", 3.0}}); }),
            "controller.group_law: must be within [0, 2] (got 3)");
  EXPECT_EQ(messageOf([] { makeController("orca", {{"max_neighbours", 2.5}}); }),
            "controller.max_neighbours: must be a whole number (got 2.5)");
  EXPECT_EQ(messageOf([] { makeController("target_only", {{"u_max", 1.0}}); }),
            "controller: target_only takes no parameters");
  // The paper's own setter checks exactly as the registry does.
  ControllerParams c;
  EXPECT_EQ(messageOf([&] { setParameter(c, "d_formation", -1.0); }),
            "controller.d_formation: must be within [0, 10000] m (got -1)");
}

// A kind's memory type is its own; a decision sees its robot's slot and no other.
TEST(ControllerWithMemory, EachDecisionSeesOnlyItsRobotsSlot) {
  const CountingController c;
  Scene s;
  auto memory = c.makeMemory(3);
  ASSERT_EQ(memory->size(), 3);
  EXPECT_EQ(c.decideRobot(s.p, *memory, 1).event, 0);
  const Decision d = c.decideRobot(s.p, *memory, 1);
  EXPECT_EQ(d.event, 1);
  EXPECT_EQ(d.force, Vec2(150, 0));  // 3 · (50, 0)
  EXPECT_EQ(memory->fields(0).at(0).value, 0.0);  // the other robots' memories untouched
  EXPECT_EQ(memory->fields(1).at(0).value, 2.0);
  EXPECT_EQ(memory->fields(2).at(0).value, 0.0);
}

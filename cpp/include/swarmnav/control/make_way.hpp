#pragma once
/// @file make_way.hpp
/// Rules between robots that only the robot's own perception decides: arrived robots clear the
/// way of robots still coming, and robots meeting an oncoming one keep right.
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// For an arrived robot: the sum over neighbours outside the goal disc and farther from the target
/// than itself (still coming, as far as it can tell) of a push out of the lane from that neighbour
/// to the target, when the
/// robot stands in it (closer than `lane` to the line, between the neighbour and 1 m inside the
/// goal's rim, all the way the neighbour needs to arrive); it
/// grows from 0 at the lane's edge to 1. Zero when it blocks nobody.
Vec2 laneYield(const Perception& perception, double lane);

/// True when no neighbour in sight is still coming, as far as the robot can tell: none stands
/// outside the goal disc, more than 0.5 m farther from the target than the robot itself (as the
/// robots laneYield makes way for) and moving towards the target at more than 0.1 m/s (one that
/// stands has arrived or waits: it is not coming now).
bool nobodyComing(const Perception& perception);

/// The heading `heading_unit` bent right by atan(`keep_right`) when a neighbour ahead, closer than
/// `lane` to the heading line, comes towards the robot (its own velocity has a component of more
/// than 0.2 m/s against the heading); otherwise the heading itself. Both robots of an oncoming
/// pair bend to their own right, so they pass left side to left side.
Vec2 keepRight(const Perception& perception, const Vec2& heading_unit, double keep_right, double lane);

}  // namespace swarmnav

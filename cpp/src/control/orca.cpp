// ORCA half-planes and the linear programs, after RVO2's Agent.cc (same structure, in double).
#include "swarmnav/control/orca.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swarmnav {
namespace {

constexpr double kEpsilon = 1e-9;  // RVO2 uses 1e-5 in float; double resolves far more
constexpr double kContactSlack = 1e-6;  // m kept free by the one-step contact lines (round-off)

Vec2 unit(const Vec2& v) {
  const double n = v.norm();
  return n > 0.0 ? Vec2(v / n) : Vec2(0.0, 0.0);
}

}  // namespace

OrcaLine orcaStepLine(const Vec2& towards, double max_approach_speed) {
  return {max_approach_speed * towards, leftOf(towards)};
}

OrcaLine orcaDiscLine(const Vec2& offset, const Vec2& relative_velocity, const Vec2& velocity,
                      double combined_radius, double horizon, double dt, double responsibility) {
  const double dist2 = offset.squaredNorm();
  const double r2 = combined_radius * combined_radius;
  OrcaLine line;
  Vec2 u;
  if (dist2 > r2) {
    // Apart: the velocity obstacle is the cone truncated by the disc (offset/τ, r/τ).
    const Vec2 w = relative_velocity - offset / horizon;  // from the cut-off centre to v_rel
    const double w2 = w.squaredNorm();
    const double dot = w.dot(offset);
    if (dot < 0.0 && dot * dot > r2 * w2) {
      // Closest boundary point is on the cut-off circle.
      const double wl = std::sqrt(w2);
      const Vec2 uw = w / wl;
      line.direction = Vec2(uw.y(), -uw.x());
      u = (combined_radius / horizon - wl) * uw;
    } else {
      // ... or on one of the legs.
      const double leg = std::sqrt(dist2 - r2);
      if (cross(offset, w) > 0.0) {
        line.direction = Vec2(offset.x() * leg - offset.y() * combined_radius,
                              offset.x() * combined_radius + offset.y() * leg) / dist2;
      } else {
        line.direction = -Vec2(offset.x() * leg + offset.y() * combined_radius,
                               -offset.x() * combined_radius + offset.y() * leg) / dist2;
      }
      u = relative_velocity.dot(line.direction) * line.direction - relative_velocity;
    }
  } else {
    // Overlapping (within the margin): leave it within one step (cut-off circle of time dt).
    const Vec2 w = relative_velocity - offset / dt;
    const double wl = w.norm();
    const Vec2 uw = wl > 0.0 ? Vec2(w / wl) : Vec2(-unit(offset));
    line.direction = Vec2(uw.y(), -uw.x());
    u = (combined_radius / dt - wl) * uw;
  }
  line.point = velocity + responsibility * u;
  return line;
}

bool orcaLinearProgram1(const std::vector<OrcaLine>& lines, std::size_t line_no, double radius,
                        const Vec2& optimum, bool direction_opt, Vec2& result) {
  const OrcaLine& l = lines[line_no];
  const double dot = l.point.dot(l.direction);
  const double disc = dot * dot + radius * radius - l.point.squaredNorm();
  if (disc < 0.0) return false;  // the speed circle misses the line altogether
  const double sq = std::sqrt(disc);
  double t_left = -dot - sq, t_right = -dot + sq;
  for (std::size_t i = 0; i < line_no; ++i) {
    const double den = cross(l.direction, lines[i].direction);
    const double num = cross(lines[i].direction, l.point - lines[i].point);
    if (std::fabs(den) <= kEpsilon) {
      if (num < 0.0) return false;  // parallel and on the forbidden side
      continue;
    }
    const double t = num / den;
    if (den >= 0.0) t_right = std::min(t_right, t);
    else t_left = std::max(t_left, t);
    if (t_left > t_right) return false;
  }
  if (direction_opt) {
    result = l.point + (optimum.dot(l.direction) > 0.0 ? t_right : t_left) * l.direction;
  } else {
    const double t = l.direction.dot(optimum - l.point);
    result = l.point + std::clamp(t, t_left, t_right) * l.direction;
  }
  return true;
}

std::size_t orcaLinearProgram2(const std::vector<OrcaLine>& lines, double radius, const Vec2& optimum,
                               bool direction_opt, Vec2& result) {
  if (direction_opt) result = optimum * radius;  // optimum is a unit direction then
  else if (optimum.squaredNorm() > radius * radius) result = unit(optimum) * radius;
  else result = optimum;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (cross(lines[i].direction, lines[i].point - result) > 0.0) {
      const Vec2 kept = result;
      if (!orcaLinearProgram1(lines, i, radius, optimum, direction_opt, result)) {
        result = kept;
        return i;
      }
    }
  }
  return lines.size();
}

void orcaLinearProgram3(const std::vector<OrcaLine>& lines, std::size_t hard_lines, std::size_t begin_line,
                        double radius, Vec2& result, std::vector<OrcaLine>& proj) {
  double distance = 0.0;
  for (std::size_t i = begin_line; i < lines.size(); ++i) {
    if (cross(lines[i].direction, lines[i].point - result) <= distance) continue;
    // Line i is violated by more than the current worst: minimise the violation of lines ≤ i.
    proj.assign(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(hard_lines));
    for (std::size_t j = hard_lines; j < i; ++j) {
      OrcaLine line;
      const double det = cross(lines[i].direction, lines[j].direction);
      if (std::fabs(det) <= kEpsilon) {
        if (lines[i].direction.dot(lines[j].direction) > 0.0) continue;  // same direction
        line.point = 0.5 * (lines[i].point + lines[j].point);
      } else {
        line.point = lines[i].point +
                     (cross(lines[j].direction, lines[i].point - lines[j].point) / det) * lines[i].direction;
      }
      line.direction = unit(lines[j].direction - lines[i].direction);
      proj.push_back(line);
    }
    const Vec2 kept = result;
    if (orcaLinearProgram2(proj, radius, Vec2(-lines[i].direction.y(), lines[i].direction.x()), true, result) <
        proj.size()) {
      result = kept;  // only round-off can get here (RVO2's comment): keep the last result
    }
    distance = cross(lines[i].direction, lines[i].point - result);
  }
}

Vec2 orcaPreferredVelocity(const Vec2& position, const Vec2& target, double max_speed, double dt) {
  const Vec2 to_goal = target - position;
  const double d = to_goal.norm();
  if (d <= max_speed * dt) return to_goal / dt;  // lands on the target in this step
  return to_goal * (max_speed / d);
}

OrcaOutcome orcaVelocity(const Perception& p, const Vec2& preferred, const OrcaParams& params,
                         std::vector<OrcaLine>& lines, std::vector<OrcaLine>& scratch) {
  lines.clear();
  const Vec2 v = p.velocity;
  OrcaOutcome out;

  // Ray hits as static points, nearest first (ties in ray order), within what τ_obst can reach.
  const double margin = params.safety_margin * p.radius;
  const double r_obst = p.radius + margin;
  const double reach = params.obstacle_time_horizon * p.max_speed + r_obst;
  thread_local std::vector<int> order;
  order.clear();
  for (std::size_t k = 0; k < p.obstacles.size; ++k)
    if (p.obstacles[k].distance < reach) order.push_back(static_cast<int>(k));
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return p.obstacles[a].distance < p.obstacles[b].distance; });
  const double inv_obst = 1.0 / params.obstacle_time_horizon;
  for (int k : order) {
    const Vec2 h = p.obstacles[k].offset;
    // Skip a point whose truncated cone lies wholly behind a line already made (RVO2's "already covered").
    bool covered = false;
    for (const OrcaLine& l : lines) {
      if (cross(inv_obst * h - l.point, l.direction) - inv_obst * r_obst >= -kEpsilon) {
        covered = true;
        break;
      }
    }
    if (covered) continue;
    OrcaLine line;
    if (h.squaredNorm() <= r_obst * r_obst) {
      // Within the margin of the surface: forbid any velocity towards the hit (RVO2's vertex rule).
      line.point = Vec2(0.0, 0.0);
      line.direction = unit(Vec2(-h.y(), h.x()));
    } else {
      line = orcaDiscLine(h, v, v, r_obst, params.obstacle_time_horizon, p.dt, 1.0);
    }
    lines.push_back(line);
  }
  out.obstacle_lines = static_cast<int>(lines.size());

  // One-step contact lines (hard, with the obstacle lines): never close more than half the gap to a
  // neighbour in one step (it, running the same rule, closes at most the other half), nor all of the
  // gap to a ray hit. The discs then cannot overlap even where ORCA's lines conflict or a neighbour
  // is beyond max_neighbours. Velocity 0 meets all of them, so the 3-D fallback can keep them hard.
  const double step_reach = 2.0 * p.max_speed * p.dt;
  for (const NeighbourReading& n : p.neighbours) {
    const double gap = std::max(0.0, n.distance - 2.0 * p.radius - kContactSlack);
    if (gap < step_reach && n.distance > 0.0) lines.push_back(orcaStepLine(n.offset / n.distance, gap / (2.0 * p.dt)));
  }
  for (const ObstacleReading& h : p.obstacles) {
    const double gap = std::max(0.0, h.distance - p.radius - kContactSlack);
    if (gap < step_reach && h.distance > 0.0) lines.push_back(orcaStepLine(h.offset / h.distance, gap / p.dt));
  }
  const std::size_t hard = lines.size();

  // Neighbours: the nearest max_neighbours within the neighbour distance (ties in canonical order).
  const double range = params.neighbour_distance > 0.0 ? params.neighbour_distance : p.vision_radius;
  order.clear();
  for (std::size_t k = 0; k < p.neighbours.size; ++k)
    if (p.neighbours[k].distance < range) order.push_back(static_cast<int>(k));
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return p.neighbours[a].distance < p.neighbours[b].distance; });
  if (order.size() > static_cast<std::size_t>(params.max_neighbours))
    order.resize(static_cast<std::size_t>(params.max_neighbours));
  const double r_pair = 2.0 * p.radius + margin;
  for (int k : order) {
    const NeighbourReading& n = p.neighbours[k];
    lines.push_back(orcaDiscLine(n.offset, -n.relative_velocity, v, r_pair, params.time_horizon, p.dt, 0.5));
  }
  out.robot_lines = static_cast<int>(lines.size() - hard);

  Vec2 result;
  const std::size_t fail = orcaLinearProgram2(lines, p.max_speed, preferred, false, result);
  if (fail < lines.size()) {
    out.infeasible = true;
    orcaLinearProgram3(lines, hard, fail, p.max_speed, result, scratch);
  }
  // The hard lines must hold. Where round-off (lines through the origin from all sides) defeats
  // the programs, take the permitted velocity nearest the preferred one, or stand still (0 meets
  // every one-step line and every obstacle line).
  auto violated = [&](const Vec2& v2) {
    for (std::size_t i = 0; i < hard; ++i)
      if (cross(lines[i].direction, lines[i].point - v2) > 1e-9) return true;
    return false;
  };
  if (violated(result)) {
    scratch.assign(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(hard));
    if (orcaLinearProgram2(scratch, p.max_speed, preferred, false, result) < scratch.size() || violated(result))
      result = Vec2(0.0, 0.0);
  }
  out.velocity = result;
  out.changed = (result - clampNorm(preferred, p.max_speed)).squaredNorm() > 1e-18;
  return out;
}

}  // namespace swarmnav

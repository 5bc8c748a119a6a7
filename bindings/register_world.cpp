// The World: vectorised robot creation, zero-copy read-only state views, step(n) without the GIL.
// Any Python thread may hold a world: one thread steps it at a time (a second stepper gets
// RuntimeError), and every other call waits for the current chunk of steps (<= 50 ms) with
// the GIL released, so it reads a committed state and cannot change the result.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "engine/errors.hpp"
#include "engine/shared_world.hpp"
#include "engine/world.hpp"

namespace py = pybind11;
using namespace swarmnav;

namespace {

using Points = Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>;

std::vector<Vec2> toPoints(const Points& pts) {
  std::vector<Vec2> out;
  for (Eigen::Index k = 0; k < pts.rows(); ++k) out.emplace_back(pts(k, 0), pts(k, 1));
  return out;
}

/// A read-only N×2 view of engine memory that keeps `owner` alive.
py::array_t<double> stateView(const double* data, int n, py::handle owner) {
  py::array_t<double> a({static_cast<py::ssize_t>(n), py::ssize_t(2)},
                        {py::ssize_t(2 * sizeof(double)), py::ssize_t(sizeof(double))}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
py::array_t<T> copyArray(const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

void checkLength(const char* what, py::ssize_t got, py::ssize_t want) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(want) + " rows, got " +
                                std::to_string(got));
}

/// Runs f(world) holding the world's lock; waits for it with the GIL released (a stepping
/// thread holds the lock without the GIL and must never wait for the GIL while holding it).
template <class F>
decltype(auto) guarded(SharedWorld& sw, F&& f) {
  std::unique_lock<std::recursive_mutex> lock(sw.mutex(), std::try_to_lock);
  if (!lock.owns_lock()) {
    py::gil_scoped_release release;
    lock.lock();
  }
  return std::forward<F>(f)(sw.unlocked());
}

/// A const getter of World as a locked Python method (the value is copied under the lock).
template <class R>
auto locked(R (World::*method)() const) {
  return [method](SharedWorld& sw) {
    return guarded(sw, [&](World& w) { return std::decay_t<R>((w.*method)()); });
  };
}

/// A lambda (World&, args...) as a locked Python method (SharedWorld&, args...).
template <class F, class R, class W, class... A>
auto guardImpl(F f, R (F::*)(W, A...) const) {
  return [f](SharedWorld& sw, A... a) -> R {
    return guarded(sw, [&](World& w) -> R { return f(w, std::forward<A>(a)...); });
  };
}
template <class F>
auto guard(F f) {
  return guardImpl(std::move(f), &F::operator());
}

/// Runs n steps with the GIL released, in chunks of 50 ms under the world's lock; between
/// chunks it takes the GIL back to honour Ctrl-C and lets other threads read the world.
std::int64_t stepWithSignals(SharedWorld& sw, std::int64_t n) {
  if (n < 0) throw std::invalid_argument("step: n must be >= 0");
  SharedWorld::Stepper stepper(sw);  // RuntimeError when another thread is stepping this world
  using Clock = std::chrono::steady_clock;
  std::int64_t done = 0;
  while (done < n) {
    std::int64_t ran = 0;
    {
      py::gil_scoped_release release;
      // The 50 ms start once the lock is held (the first step always runs): waiting for a
      // reader does not eat the chunk.
      bool started = false;
      Clock::time_point until;
      ran = stepper.chunk(n - done, [&] {
        if (!started) {
          started = true;
          until = Clock::now() + std::chrono::milliseconds(50);
          return true;
        }
        return Clock::now() < until;
      });
    }
    done += ran;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
  return done;
}

/// Sets one robot-model value by its scenario key (`sensing.ray_noise`, `actuation.lag`, `kinematics`
/// as 0 holonomic / 1 unicycle, `identity`, ...). Returns false for an unknown key.
bool setModelValue(RobotDef& r, const std::string& key, double v) {
  SensingDef& s = r.sensing;
  ActuationDef& a = r.actuation;
  KinematicsDef& k = r.kinematics;
  if (key == "sensing.ray_noise") s.ray_noise = v;
  else if (key == "sensing.ray_noise_relative") s.ray_noise_relative = v;
  else if (key == "sensing.ray_dropout") s.ray_dropout = v;
  else if (key == "sensing.ray_spurious") s.ray_spurious = v;
  else if (key == "sensing.neighbour_position_noise") s.neighbour_position_noise = v;
  else if (key == "sensing.neighbour_velocity_noise") s.neighbour_velocity_noise = v;
  else if (key == "sensing.neighbour_miss") s.neighbour_miss = v;
  else if (key == "sensing.latency_steps") s.latency_steps = static_cast<int>(std::clamp(v, -1.0, 1e9));
  else if (key == "sensing.field_of_view") s.field_of_view = v;
  else if (key == "sensing.self_position_noise") s.self_position_noise = v;
  else if (key == "sensing.self_velocity_noise") s.self_velocity_noise = v;
  else if (key == "sensing.odometry_drift") s.odometry_drift = v;
  else if (key == "sensing.rays_hit_robots") s.rays_hit_robots = v != 0;
  else if (key == "actuation.velocity_noise") a.velocity_noise = v;
  else if (key == "actuation.max_acceleration") a.max_acceleration = v;
  else if (key == "actuation.lag") a.lag = v;
  else if (key == "kinematics") k.kind = v == 1 ? Kinematics::Unicycle : (v == 0 ? Kinematics::Holonomic : static_cast<Kinematics>(-1));
  else if (key == "max_angular_speed") k.max_angular_speed = v;
  else if (key == "wheel_base") k.wheel_base = v;
  else if (key == "lookahead") k.lookahead = v;
  else if (key == "identity") r.identity = static_cast<std::int64_t>(v);
  else return false;
  return true;
}

}  // namespace

void register_world(py::module_& m) {
  m.def("recording_frame_bytes",
        [](int terms, bool introspection, bool headings, bool record_velocities) {
          if (terms < 0) throw std::invalid_argument("recording_frame_bytes: terms must be >= 0");
          const FrameBytes b = recordingFrameBytes(false, record_velocities, headings, introspection,
                                                   static_cast<std::size_t>(terms));
          return py::make_tuple(b.per_robot, b.per_frame);
        },
        py::arg("terms"), py::arg("introspection") = false, py::arg("headings") = false,
        py::arg("record_velocities") = true,
        "(bytes per robot, bytes besides the robots) in one recorded frame, as World.recording_bytes counts "
        "them: terms is the size of the controller's term table, headings whether some robot is a unicycle.");
  py::class_<SharedWorld>(m, "World", "The simulated world (robots, obstacles, the synchronous step).")
      .def(py::init([](double dt, int threads, int record_every, bool record_velocities, bool introspection,
                       bool line_of_sight, bool robot_bodies, std::uint64_t seed) {
             WorldDef d;
             d.dt = dt;
             d.threads = threads;
             d.record_every = record_every;
             d.record_velocities = record_velocities;
             d.introspection = introspection;
             d.line_of_sight = line_of_sight;
             d.robot_bodies = robot_bodies;
             d.seed = seed;
             return std::make_unique<SharedWorld>(d);
           }),
           py::arg("dt") = 0.03, py::arg("threads") = 0, py::arg("record_every") = 1,
           py::arg("record_velocities") = true, py::arg("introspection") = false, py::arg("line_of_sight") = true,
           py::arg("robot_bodies") = true, py::arg("seed") = 0)
      .def("add_circle",
           guard([](World& w, const Vec2& c, double r, const std::string& name) {
             return w.addObstacle(ObstacleDef::circle(c, r, name));
           }),
           py::arg("center"), py::arg("radius"), py::arg("name") = "")
      .def("add_box",
           guard([](World& w, const Vec2& c, const Vec2& size, double angle, const std::string& name) {
             const int index = w.obstacleCount();  // the box's index once added, for its errors
             ObstacleDef box;
             try {
               box = ObstacleDef::box(c, size, angle, name.empty() ? "obstacles[" + std::to_string(index) + "]" : name);
             } catch (const EngineError& e) {
               throw EngineError("obstacle", index, e.field(), e.reason(), e.what());
             }
             return w.addObstacle(box);
           }),
           py::arg("center"), py::arg("size"), py::arg("angle") = 0.0, py::arg("name") = "",
           "A box; angle in radians.")
      .def("add_polygon",
           guard([](World& w, const Points& pts, const std::string& name) {
             return w.addObstacle(ObstacleDef::polygon(toPoints(pts), name));
           }),
           py::arg("points"), py::arg("name") = "")
      .def("add_wall",
           guard([](World& w, const Points& pts, double thickness, const std::string& name) {
             return w.addObstacle(ObstacleDef::wall(toPoints(pts), thickness, name));
           }),
           py::arg("points"), py::arg("thickness"), py::arg("name") = "")
      .def("add_robots",
           guard([](World& w, const Points& position, const Eigen::Ref<const Eigen::VectorXd>& radius,
              const Eigen::Ref<const Eigen::VectorXd>& max_speed, const Eigen::Ref<const Eigen::VectorXd>& vision,
              const Eigen::Ref<const Eigen::VectorXi>& rays, const Eigen::Ref<const Eigen::VectorXi>& group,
              const Points& target, const Eigen::Ref<const Eigen::VectorXd>& goal_radius, const py::dict& models) {
             const py::ssize_t n = position.rows();
             checkLength("radius", radius.size(), n);
             checkLength("max_speed", max_speed.size(), n);
             checkLength("vision_radius", vision.size(), n);
             checkLength("rays", rays.size(), n);
             checkLength("group", group.size(), n);
             checkLength("target", target.rows(), n);
             checkLength("goal_radius", goal_radius.size(), n);
             // Robot models: scenario key -> one value per robot.
             std::vector<std::pair<std::string, Eigen::VectorXd>> columns;
             for (auto item : models) {
               const std::string key = py::str(item.first);
               Eigen::VectorXd values = item.second.cast<Eigen::VectorXd>();
               checkLength(key.c_str(), values.size(), n);
               RobotDef probe;
               if (!setModelValue(probe, key, 0.0)) throw std::invalid_argument("models: unknown key '" + key + "'");
               columns.emplace_back(key, std::move(values));
             }
             for (py::ssize_t i = 0; i < n; ++i) {
               RobotDef r;
               r.position = Vec2(position(i, 0), position(i, 1));
               r.radius = radius[i];
               r.max_speed = max_speed[i];
               r.vision_radius = vision[i];
               r.rays = rays[i];
               r.group = group[i];
               r.target = Vec2(target(i, 0), target(i, 1));
               r.goal_radius = goal_radius[i];
               for (const auto& [key, values] : columns) setModelValue(r, key, values[i]);
               w.addRobot(r);
             }
             return w.robotCount();
           }),
           py::arg("position"), py::arg("radius"), py::arg("max_speed"), py::arg("vision_radius"), py::arg("rays"),
           py::arg("group"), py::arg("target"), py::arg("goal_radius"), py::arg("models") = py::dict(),
           "Adds N robots from arrays; returns the count. models: robot-model key (sensing.ray_noise, "
           "actuation.lag, kinematics 0/1, max_angular_speed, identity, ...) -> N values.")
      .def("add_robot",
           guard([](World& w, const Vec2& position, const Vec2& target, double radius, double max_speed, double vision,
              int rays, int group, double goal_radius, const Vec2& velocity) {
             RobotDef r;
             r.position = position;
             r.velocity = velocity;
             r.target = target;
             r.radius = radius;
             r.max_speed = max_speed;
             r.vision_radius = vision;
             r.rays = rays;
             r.group = group;
             r.goal_radius = goal_radius;
             return w.addRobot(r);
           }),
           py::arg("position"), py::arg("target"), py::arg("radius") = 0.25, py::arg("max_speed") = 2.0,
           py::arg("vision_radius") = 4.0, py::arg("rays") = 32, py::arg("group") = 0, py::arg("goal_radius") = 2.0,
           py::arg("velocity") = Vec2(0.0, 0.0))
      .def("set_controller", guard([](World& w, std::shared_ptr<const Controller> c) { w.setController(std::move(c)); }), py::arg("controller"))
      .def("set_safety", guard([](World& w, bool enabled, double margin) { w.setSafety({enabled, margin}); }),
           py::arg("enabled"), py::arg("margin") = SafetySettings{}.margin,
           "The safety layer after every decision (controller.safety, controller.safety_margin in robot radii).")
      .def_property_readonly("safety", guard([](const World& w) {
        py::dict d;
        d["enabled"] = w.safety().enabled;
        d["margin"] = w.safety().margin;
        d["min_width"] = w.safety().min_width;
        return d;
      }), "The safety layer's settings: {'enabled', 'margin' (robot radii), 'min_width' (m)}.")
      .def("check_start", locked(&World::checkStart), "Raises ValueError naming the first pair that overlaps at the start.")
      .def("step", &stepWithSignals, py::arg("n") = 1,
           "Runs n steps with the GIL released; Ctrl-C stops it within 50 ms (KeyboardInterrupt).")
      .def_property_readonly("positions", [](py::object self) {
        SharedWorld& sw = self.cast<SharedWorld&>();
        // a view must not outlive its buffer: no robot can be added after this
        const auto [data, n] = guarded(sw, [](World& w) { w.freeze(); return std::make_pair(w.positions(), w.robotCount()); });
        return stateView(data, n, self);
      }, "Read-only N×2 view of the positions (no copy), m. Taking it fixes the layout (no more add_*).")
      .def_property_readonly("velocities", [](py::object self) {
        SharedWorld& sw = self.cast<SharedWorld&>();
        const auto [data, n] = guarded(sw, [](World& w) { w.freeze(); return std::make_pair(w.velocities(), w.robotCount()); });
        return stateView(data, n, self);
      }, "Read-only N×2 view of the velocities (no copy), m/s. Taking it fixes the layout.")
      .def_property_readonly("frozen", locked(&World::frozen), "True once the layout is fixed (first step or a state view).")
      .def_property_readonly("robot_count", locked(&World::robotCount))
      .def_property_readonly("obstacle_count", locked(&World::obstacleCount))
      .def_property_readonly("threads", locked(&World::threadCount))
      .def_property_readonly("dt", locked(&World::dt))
      .def_property_readonly("time", locked(&World::time))
      .def_property_readonly("step_count", locked(&World::stepCount))
      .def_property_readonly("arrival_steps", guard([](const World& w) {
        const auto& a = w.arrivalSteps();
        std::vector<std::int64_t> v = a.empty() ? std::vector<std::int64_t>(w.robotCount(), -1) : a;
        return copyArray(v, {static_cast<py::ssize_t>(v.size())});
      }))
      .def_property_readonly("collisions", guard([](const World& w) {
        const auto& c = w.collisions();
        std::vector<std::int64_t> flat;
        for (const auto& e : c) flat.insert(flat.end(), {e.step, e.with_obstacle ? 1 : 0, e.a, e.b});
        return copyArray(flat, {static_cast<py::ssize_t>(c.size()), 4});
      }), "Collision onsets as a K×4 array: step, with_obstacle (0/1), robot, other robot or obstacle.")
      .def_property_readonly("outcome", guard([](const World& w) {
        const Outcome& o = w.outcome();
        py::dict d;
        d["steps"] = o.steps;
        d["arrived"] = o.arrived;
        d["robot_robot"] = o.robot_robot_collisions;
        d["robot_obstacle"] = o.robot_obstacle_collisions;
        d["min_clearance_robot_robot"] = o.min_clearance_robot_robot < 1e299 ? py::object(py::float_(o.min_clearance_robot_robot)) : py::object(py::none());
        d["min_clearance_robot_obstacle"] = o.min_clearance_robot_obstacle < 1e299 ? py::object(py::float_(o.min_clearance_robot_obstacle)) : py::object(py::none());
        return d;
      }))
      .def_property_readonly("phase_times", guard([](const World& w) {
        const PhaseTimes& t = w.phaseTimes();
        py::dict d;
        d["sense"] = t.sense;
        d["decide"] = t.decide;
        d["commit"] = t.commit;
        d["monitor"] = t.monitor;
        return d;
      }))
      .def_property_readonly("mean_neighbours", locked(&World::meanNeighbours))
      .def_property_readonly("mean_ray_hits", locked(&World::meanRayHits))
      .def_property_readonly("event_names", locked(&World::eventNames))
      .def_property_readonly("frame_count", locked(&World::frameCount))
      .def("frame_positions", guard([](const World& w) {
        return copyArray(w.framePositions(), {w.frameCount(), w.robotCount(), 2});
      }), "Recorded positions, frames × N × 2 (a copy).")
      .def("frame_velocities", guard([](const World& w) {
        const auto& v = w.frameVelocities();
        return copyArray(v, {v.empty() ? 0 : w.frameCount(), w.robotCount(), 2});
      }))
      .def("frame_times", guard([](const World& w) { return copyArray(w.frameTimes(), {w.frameCount()}); }))
      .def("frame_headings", guard([](const World& w) {
        const auto& h = w.frameHeadings();
        return copyArray(h, {h.empty() ? 0 : w.frameCount(), w.robotCount()});
      }), "Recorded headings, frames × N, rad (recorded when some robot is a unicycle, else 0 frames).")
      .def_property_readonly("headings", guard([](const World& w) {
        const auto h = w.headings();
        return copyArray(h, {static_cast<py::ssize_t>(h.size())});
      }), "Headings now, rad (N; empty before the first step).")
      .def("frame_introspection", guard([](const World& w) {
        py::dict d;
        const py::ssize_t f = w.frameEvents().empty() ? 0 : w.frameCount();
        const py::ssize_t n = w.robotCount();
        d["event"] = copyArray(w.frameEvents(), {f, n});
        const auto table = w.terms();
        const py::ssize_t t = static_cast<py::ssize_t>(table.size());
        d["weights"] = copyArray(w.frameWeights(), {f, n, t});
        d["terms"] = copyArray(w.frameTerms(), {f, n, t, 2});
        d["force"] = copyArray(w.frameForces(), {f, n, 2});
        std::vector<std::string> names;
        std::vector<double> signs;
        for (const auto& term : table) names.push_back(term.name), signs.push_back(term.sign);
        d["term_names"] = names;
        d["term_signs"] = copyArray(signs, {t});
        return d;
      }), "Per frame and robot: event index, weights and unweighted terms (in the order of term_names, each "
          "entering the force with its sign in term_signs: u = Σ sign·weight·term), force.")
      .def_property_readonly("term_names", guard([](const World& w) {
        std::vector<std::string> names;
        for (const auto& t : w.terms()) names.push_back(t.name);
        return names;
      }), "The controller's force terms, in the order of the recorded weights and terms.")
      .def_property_readonly("term_signs", guard([](const World& w) {
        std::vector<double> signs;
        for (const auto& t : w.terms()) signs.push_back(t.sign);
        return signs;
      }), "The sign each term enters the force with: u = Σ sign·weight·term.")
      .def("recording_bytes", guard([](const World& w, std::int64_t steps) {
        if (steps < 0) throw std::invalid_argument("recording_bytes: steps must be >= 0");
        return w.recordingBytes(steps);
      }), py::arg("steps"))
      .def("sight_pairs", guard([](const World& w, const Points& positions) {
        checkLength("positions", positions.rows(), w.robotCount());
        if (!positions.allFinite()) throw std::invalid_argument("sight_pairs: positions must be finite");
        Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> copy = positions;
        const auto pairs = w.sightPairs(copy.data());
        std::vector<int> flat;
        for (const auto& p : pairs) flat.insert(flat.end(), {p.first, p.second});
        return copyArray(flat, {static_cast<py::ssize_t>(pairs.size()), 2});
      }), py::arg("positions"), "Pairs (i<j) of robots that see each other at the given positions.")
      .def("perception", guard([](World& w, int i) {
        const Perception p = w.perceptionOf(i);
        py::dict d;
        std::vector<double> nb, ob;
        std::vector<int> rays;
        for (const auto& r : p.neighbours) nb.insert(nb.end(), {r.offset.x(), r.offset.y(), r.relative_velocity.x(), r.relative_velocity.y()});
        for (const auto& r : p.obstacles) { ob.insert(ob.end(), {r.offset.x(), r.offset.y()}); rays.push_back(r.ray); }
        d["position"] = p.position;
        d["velocity"] = p.velocity;
        d["target"] = p.target;
        d["neighbours"] = copyArray(nb, {static_cast<py::ssize_t>(p.neighbours.size), 4});
        d["obstacles"] = copyArray(ob, {static_cast<py::ssize_t>(p.obstacles.size), 2});
        d["rays"] = copyArray(rays, {static_cast<py::ssize_t>(rays.size())});
        return d;
      }), py::arg("robot"), "Robot i's perception record at the current state (neighbours: offset, relative velocity).")
      .def("memory", guard([](const World& w, int i) {
        const ControllerMemory* memory = w.controllerMemory();
        if (!memory || i < 0 || i >= memory->size())
          throw std::out_of_range("robot index out of range (or not started)");
        py::dict d;
        for (const MemoryField& f : memory->fields(i)) {
          if (f.kind == MemoryField::Bool) d[f.name.c_str()] = f.value != 0.0;
          else if (f.kind == MemoryField::Int) d[f.name.c_str()] = static_cast<long long>(f.value);
          else d[f.name.c_str()] = f.value;
        }
        return d;
      }), py::arg("robot"), "Robot i's memory: the fields its controller kind shows.");
}

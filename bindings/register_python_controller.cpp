// Python controllers: every robot's perception packed into numpy arrays in C++ (no Python work
// per robot), one call of the Python decide per step with the GIL, forces back into the engine.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "engine/shared_world.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/batch_controller.hpp"

namespace py = pybind11;
using namespace swarmnav;

namespace {

/// A numpy-owned array and the read-only view of it that Python sees. C++ writes through `data`.
struct Buffer {
  py::array owner;
  py::array view;
  void* data = nullptr;

  template <class T>
  static Buffer make(std::vector<py::ssize_t> shape, bool writable = false) {
    Buffer b;
    b.owner = py::array_t<T>(shape);
    b.data = b.owner.mutable_data();
    std::memset(b.data, 0, static_cast<std::size_t>(b.owner.nbytes()));
    if (writable) {
      b.view = b.owner;
    } else {
      b.view = b.owner.attr("view")();
      b.view.attr("setflags")(py::arg("write") = false);
    }
    return b;
  }
  double* d() const { return static_cast<double*>(data); }
  std::int32_t* i32() const { return static_cast<std::int32_t*>(data); }
};

/// The arrays handed to decide(batch): row i is robot i's own perception (see python_controller.py).
struct PerceptionBatch {
  std::int64_t step = 0;
  double time = 0.0, dt = 0.0;
  Buffer position, velocity, target, goal_radius, radius, max_speed, vision_radius;
  Buffer neighbour_count, neighbour_offset, neighbour_velocity, neighbour_distance;
  Buffer ray_distance, ray_offset, rays, memory;
  py::ssize_t n = -1, k = 0, r = 0, m = 0;
};

class PythonController final : public BatchController {
 public:
  PythonController(py::object caller, int memory_size, std::string name)
      : caller_(std::move(caller)), memory_size_(memory_size), name_(std::move(name)),
        batch_(std::make_shared<PerceptionBatch>()) {
    if (memory_size < 0) throw std::invalid_argument("PythonController: memory_size must be >= 0");
  }

  void decideAll(std::int64_t step, double time, Span<Perception> ps, Vec2* forces) override {
    py::gil_scoped_acquire gil;
    pack(step, time, ps);
    py::object out = caller_(py::cast(batch_));
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(out);
    const py::ssize_t N = static_cast<py::ssize_t>(ps.size);
    if (!a || a.ndim() != 2 || a.shape(0) != N || a.shape(1) != 2)
      throw std::invalid_argument(name_ + " at step " + std::to_string(step) + ": the forces must be an array of shape (" +
                                  std::to_string(N) + ", 2)");
    const double* f = a.data();
    for (py::ssize_t i = 0; i < N; ++i) forces[i] = Vec2(f[2 * i], f[2 * i + 1]);
  }

  std::shared_ptr<PerceptionBatch> batch() const { return batch_; }

  /// Packs the records into the batch without calling decide (the GIL is held by the caller).
  std::shared_ptr<PerceptionBatch> observe(std::int64_t step, double time, Span<Perception> ps) {
    pack(step, time, ps);
    return batch_;
  }

 private:
  void allocate(py::ssize_t N, py::ssize_t K, py::ssize_t R) {
    PerceptionBatch& b = *batch_;
    if (b.n != N) {
      b.position = Buffer::make<double>({N, 2});
      b.velocity = Buffer::make<double>({N, 2});
      b.target = Buffer::make<double>({N, 2});
      b.goal_radius = Buffer::make<double>({N});
      b.radius = Buffer::make<double>({N});
      b.max_speed = Buffer::make<double>({N});
      b.vision_radius = Buffer::make<double>({N});
      b.neighbour_count = Buffer::make<std::int32_t>({N});
      b.rays = Buffer::make<std::int32_t>({N});
      b.memory = Buffer::make<double>({N, static_cast<py::ssize_t>(memory_size_)}, true);
      b.m = memory_size_;
      b.k = 0, b.r = 0;
    }
    if (b.n != N || K > b.k) {
      b.k = std::max(K, b.k);
      b.neighbour_offset = Buffer::make<double>({N, b.k, 2});
      b.neighbour_velocity = Buffer::make<double>({N, b.k, 2});
      b.neighbour_distance = Buffer::make<double>({N, b.k});
    }
    if (b.n != N || R != b.r) {
      b.r = R;
      b.ray_distance = Buffer::make<double>({N, R});
      b.ray_offset = Buffer::make<double>({N, R, 2});
    }
    b.n = N;
  }

  void pack(std::int64_t step, double time, Span<Perception> ps) {
    const py::ssize_t N = static_cast<py::ssize_t>(ps.size);
    py::ssize_t K = 1, R = 1;
    for (const Perception& p : ps) {
      K = std::max<py::ssize_t>(K, static_cast<py::ssize_t>(p.neighbours.size));
      R = std::max<py::ssize_t>(R, p.rays);
    }
    allocate(N, K, R);
    PerceptionBatch& b = *batch_;
    b.step = step, b.time = time, b.dt = N > 0 ? ps[0].dt : 0.0;
    K = b.k;
    double *pos = b.position.d(), *vel = b.velocity.d(), *tgt = b.target.d();
    double *nbo = b.neighbour_offset.d(), *nbv = b.neighbour_velocity.d(), *nbd = b.neighbour_distance.d();
    double *rd = b.ray_distance.d(), *ro = b.ray_offset.d();
    const double inf = std::numeric_limits<double>::infinity();
    std::fill(nbo, nbo + N * K * 2, 0.0);
    std::fill(nbv, nbv + N * K * 2, 0.0);
    std::fill(nbd, nbd + N * K, 0.0);
    std::fill(rd, rd + N * R, inf);
    std::fill(ro, ro + N * R * 2, 0.0);
    for (py::ssize_t i = 0; i < N; ++i) {
      const Perception& p = ps[i];
      pos[2 * i] = p.position.x(), pos[2 * i + 1] = p.position.y();
      vel[2 * i] = p.velocity.x(), vel[2 * i + 1] = p.velocity.y();
      tgt[2 * i] = p.target.x(), tgt[2 * i + 1] = p.target.y();
      b.goal_radius.d()[i] = p.goal_radius;
      b.radius.d()[i] = p.radius;
      b.max_speed.d()[i] = p.max_speed;
      b.vision_radius.d()[i] = p.vision_radius;
      b.rays.i32()[i] = p.rays;
      b.neighbour_count.i32()[i] = static_cast<std::int32_t>(p.neighbours.size);
      for (std::size_t j = 0; j < p.neighbours.size; ++j) {
        const NeighbourReading& nb = p.neighbours[j];
        const py::ssize_t at = i * K + static_cast<py::ssize_t>(j);
        nbo[2 * at] = nb.offset.x(), nbo[2 * at + 1] = nb.offset.y();
        nbv[2 * at] = nb.relative_velocity.x(), nbv[2 * at + 1] = nb.relative_velocity.y();
        nbd[at] = nb.distance;
      }
      for (const ObstacleReading& r : p.obstacles) {
        const py::ssize_t at = i * R + r.ray;
        rd[at] = r.distance;
        ro[2 * at] = r.offset.x(), ro[2 * at + 1] = r.offset.y();
      }
    }
  }

  py::object caller_;
  int memory_size_;
  std::string name_;
  std::shared_ptr<PerceptionBatch> batch_;
};

}  // namespace

void register_python_controller(py::module_& m) {
  auto field = [](Buffer PerceptionBatch::*member) {
    return [member](const PerceptionBatch& b) { return (b.*member).view; };
  };
  py::class_<PerceptionBatch, std::shared_ptr<PerceptionBatch>>(
      m, "PerceptionBatch", "Every robot's perception as numpy arrays, row i = robot i (see swarmnav.python_controller).")
      .def_readonly("step", &PerceptionBatch::step, "the step being decided (0 first)")
      .def_readonly("time", &PerceptionBatch::time, "its start time, s")
      .def_readonly("dt", &PerceptionBatch::dt, "step length, s")
      .def_property_readonly("position", field(&PerceptionBatch::position), "N×2 own position, m")
      .def_property_readonly("velocity", field(&PerceptionBatch::velocity), "N×2 own velocity, m/s")
      .def_property_readonly("target", field(&PerceptionBatch::target), "N×2 own group's target, m")
      .def_property_readonly("goal_radius", field(&PerceptionBatch::goal_radius), "N goal radius, m")
      .def_property_readonly("radius", field(&PerceptionBatch::radius), "N own body radius, m")
      .def_property_readonly("max_speed", field(&PerceptionBatch::max_speed), "N own speed limit, m/s")
      .def_property_readonly("vision_radius", field(&PerceptionBatch::vision_radius), "N sensing range, m")
      .def_property_readonly("neighbour_count", field(&PerceptionBatch::neighbour_count), "N neighbours seen (int32)")
      .def_property_readonly("neighbour_offset", field(&PerceptionBatch::neighbour_offset), "N×K×2 q_j − q_i, zero-padded")
      .def_property_readonly("neighbour_velocity", field(&PerceptionBatch::neighbour_velocity),
                             "N×K×2 p_j − p_i, zero-padded")
      .def_property_readonly("neighbour_distance", field(&PerceptionBatch::neighbour_distance),
                             "N×K ‖q_j − q_i‖, zero-padded")
      .def_property_readonly("ray_distance", field(&PerceptionBatch::ray_distance), "N×R hit distance, +inf: no hit")
      .def_property_readonly("ray_offset", field(&PerceptionBatch::ray_offset), "N×R×2 centre to hit point, zero: no hit")
      .def_property_readonly("rays", field(&PerceptionBatch::rays), "N rays in the robot's ring (int32)")
      .def_property_readonly("memory", field(&PerceptionBatch::memory), "N×M own memory, writable, kept across steps");

  py::class_<PythonController, std::shared_ptr<PythonController>>(
      m, "PythonController", "Runs a Python decide(batch) once per step for every robot (see swarmnav.python_controller).")
      .def(py::init<py::object, int, std::string>(), py::arg("caller"), py::arg("memory_size") = 0,
           py::arg("name") = "python controller")
      .def_property_readonly("batch", &PythonController::batch, "The batch of the last call.")
      .def("term_names", [](const PythonController& c) {
        py::list names;
        for (const auto& t : c.terms()) names.append(t.name);
        return names;
      }, "The force terms its decisions carry (none: it reports the force alone).");

  // World.set_python_controller and World.sense_batch live here, with the type they take (World
  // is registered first). Both take the world's lock as every World method does, waiting for it
  // without the GIL; sensing runs without the GIL too (a stepping thread holds the lock without it).
  auto world = py::reinterpret_borrow<py::class_<SharedWorld>>(m.attr("World"));
  world.def(
      "set_python_controller",
      [](SharedWorld& sw, std::shared_ptr<PythonController> c) {
        std::unique_lock<std::recursive_mutex> lock(sw.mutex(), std::try_to_lock);
        if (!lock.owns_lock()) {
          py::gil_scoped_release release;
          lock.lock();
        }
        sw.unlocked().setBatchController(std::move(c));
      },
      py::arg("controller"), "Lets a Python controller decide for every robot, once per step.");
  world.def(
      "sense_batch",
      [](SharedWorld& sw, std::shared_ptr<PythonController> c) {
        std::unique_lock<std::recursive_mutex> lock(sw.mutex(), std::try_to_lock);
        if (!lock.owns_lock()) {
          py::gil_scoped_release release;
          lock.lock();
        }
        World& w = sw.unlocked();
        const std::vector<Perception>* ps = nullptr;
        {
          py::gil_scoped_release release;
          ps = &w.senseAll();
        }
        return c->observe(w.stepCount(), w.time(), {ps->data(), ps->size()});
      },
      py::arg("controller"),
      "Senses every robot at the current state into the controller's batch (the next step reuses it) and "
      "returns the batch, without calling decide: observations between steps.");
}

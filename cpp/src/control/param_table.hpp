#pragma once
// A method's parameter table: rows that document a field of its parameter struct and set it,
// checked once here (finite, in range, whole counts) with the key path in the message.
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "swarmnav/control/method_kinds.hpp"

namespace swarmnav {

inline std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

template <class P>
struct ParamRow {
  MethodParameter info;
  std::function<void(P&, double)> set;
};

template <class P>
ParamRow<P> numberRow(std::string name, std::string unit, std::string doc, double P::*field, double min, double max) {
  ParamRow<P> r;
  r.info = {std::move(name), std::move(unit), std::move(doc), MethodParameter::Float, {}, min, max, P{}.*field};
  r.set = [field](P& p, double v) { p.*field = v; };
  return r;
}

template <class P>
ParamRow<P> countRow(std::string name, std::string doc, int P::*field, double min, double max) {
  ParamRow<P> r;
  r.info = {std::move(name), "count", std::move(doc), MethodParameter::Int, {}, min, max,
            static_cast<double>(P{}.*field)};
  r.set = [field](P& p, double v) { p.*field = static_cast<int>(v); };
  return r;
}

template <class P>
ParamRow<P> flagRow(std::string name, std::string doc, bool P::*field) {
  ParamRow<P> r;
  r.info = {std::move(name), "bool", std::move(doc), MethodParameter::Bool, {}, 0.0, 1.0, P{}.*field ? 1.0 : 0.0};
  r.set = [field](P& p, double v) { p.*field = v != 0.0; };
  return r;
}

/// A choice stored as an int field: choices[k] stores values[k].
template <class P>
ParamRow<P> choiceRow(std::string name, std::string doc, int P::*field, std::vector<std::string> choices,
                      std::vector<int> values) {
  ParamRow<P> r;
  double def = 0.0;
  for (std::size_t k = 0; k < values.size(); ++k)
    if (values[k] == P{}.*field) def = static_cast<double>(k);
  r.info = {std::move(name), "choice", std::move(doc), MethodParameter::Choice, std::move(choices), 0.0,
            static_cast<double>(values.size() - 1), def};
  r.set = [field, values](P& p, double v) { p.*field = values.at(static_cast<std::size_t>(v)); };
  return r;
}

template <class P>
std::vector<MethodParameter> tableInfo(const std::vector<ParamRow<P>>& rows) {
  std::vector<MethodParameter> out;
  for (const auto& r : rows) out.push_back(r.info);
  return out;
}

/// The defaults with `values` applied. @throws std::invalid_argument "controller.<name>: reason".
template <class P>
P applyParameters(const std::vector<ParamRow<P>>& rows, const std::string& kind,
                  const std::vector<std::pair<std::string, double>>& values) {
  P p{};
  for (const auto& [name, v] : values) {
    const ParamRow<P>* row = nullptr;
    for (const auto& r : rows)
      if (r.info.name == name) row = &r;
    const std::string key = "controller." + name;
    if (!row) throw std::invalid_argument(key + ": unknown parameter of controller kind " + kind);
    const MethodParameter& i = row->info;
    if (!std::isfinite(v)) throw std::invalid_argument(key + ": must be a finite number");
    if (v < i.min || v > i.max)
      throw std::invalid_argument(key + ": must be within [" + shortNumber(i.min) + ", " + shortNumber(i.max) + "] " +
                                  i.unit + " (got " + shortNumber(v) + ")");
    if ((i.type != MethodParameter::Float) && v != std::floor(v))
      throw std::invalid_argument(key + ": must be a whole number (got " + shortNumber(v) + ")");
    row->set(p, v);
  }
  return p;
}

}  // namespace swarmnav

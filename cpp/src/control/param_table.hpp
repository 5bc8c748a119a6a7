#pragma once
// A kind's parameter table as rows that document a field of its parameter struct and set it; the
// registry checks the values (registry.cpp), the rows only carry them into the struct.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "swarmnav/control/registry.hpp"

namespace swarmnav {

template <class P>
struct ParamRow {
  ParameterSpec info;
  std::function<void(P&, double)> set;
};

template <class P>
ParamRow<P> numberRow(std::string name, std::string unit, std::string doc, double P::*field, double min, double max) {
  ParamRow<P> r;
  r.info = {std::move(name), std::move(unit), std::move(doc), ParameterSpec::Float, {}, min, max, P{}.*field};
  r.set = [field](P& p, double v) { p.*field = v; };
  return r;
}

template <class P>
ParamRow<P> countRow(std::string name, std::string doc, int P::*field, double min, double max) {
  ParamRow<P> r;
  r.info = {std::move(name), "count", std::move(doc), ParameterSpec::Int, {}, min, max,
            static_cast<double>(P{}.*field)};
  r.set = [field](P& p, double v) { p.*field = static_cast<int>(v); };
  return r;
}

template <class P>
ParamRow<P> flagRow(std::string name, std::string doc, bool P::*field) {
  ParamRow<P> r;
  r.info = {std::move(name), "bool", std::move(doc), ParameterSpec::Bool, {}, 0.0, 1.0, P{}.*field ? 1.0 : 0.0};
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
  r.info = {std::move(name), "choice", std::move(doc), ParameterSpec::Choice, std::move(choices), 0.0,
            static_cast<double>(values.size() - 1), def};
  r.set = [field, values](P& p, double v) { p.*field = values.at(static_cast<std::size_t>(v)); };
  return r;
}

template <class P>
std::vector<ParameterSpec> tableInfo(const std::vector<ParamRow<P>>& rows) {
  std::vector<ParameterSpec> out;
  for (const auto& r : rows) out.push_back(r.info);
  return out;
}

/// The parameter struct with every row set from `values` (a complete, checked set, table order).
template <class P>
P fromValues(const std::vector<ParamRow<P>>& rows, const ParameterValues& values) {
  P p{};
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k].set(p, values.at(k));
  return p;
}

}  // namespace swarmnav


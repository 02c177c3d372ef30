#include "models/form_registry.hpp"

#include <array>
#include <string>

#include "models/forms/constant_drag.hpp"
#include "models/forms/exponential_resistance.hpp"
#include "models/forms/linear_resistance.hpp"
#include "models/forms/no_resistance.hpp"
#include "models/forms/quadratic_resistance.hpp"
#include "models/forms/two_regime_drag.hpp"

namespace gi::models {

namespace {
// To register a form: one row here (name, factory). Keep the name lower-case with dashes.
template <class Base>
struct Entry {
  std::string_view name;
  std::unique_ptr<Base> (*make)();
};

template <class Base, class Form>
std::unique_ptr<Base> make() {
  return std::make_unique<Form>();
}

const std::array<Entry<DepthResistance>, 4> depth_table = {{
    {"none", make<DepthResistance, NoResistance>},
    {"linear", make<DepthResistance, LinearResistance>},
    {"quadratic", make<DepthResistance, QuadraticResistance>},
    {"exponential", make<DepthResistance, ExponentialResistance>},
}};

const std::array<Entry<VelocityDrag>, 2> drag_table = {{
    {"constant", make<VelocityDrag, ConstantDrag>},
    {"two-regime", make<VelocityDrag, TwoRegimeDrag>},
}};

template <class Table>
auto names_of(const Table& table) {
  std::array<std::string_view, std::tuple_size_v<Table>> names{};
  for (std::size_t i = 0; i < table.size(); ++i) names[i] = table[i].name;
  return names;
}

const auto depth_names = names_of(depth_table);
const auto drag_names = names_of(drag_table);
}  // namespace

std::span<const std::string_view> depth_resistance_forms() {
  return depth_names;
}
std::span<const std::string_view> velocity_drag_forms() {
  return drag_names;
}

std::unique_ptr<DepthResistance> make_depth_resistance(std::string_view form) {
  for (const auto& e : depth_table)
    if (e.name == form) return e.make();
  return nullptr;
}

std::unique_ptr<VelocityDrag> make_velocity_drag(std::string_view form) {
  for (const auto& e : drag_table)
    if (e.name == form) return e.make();
  return nullptr;
}

std::string join_names(std::span<const std::string_view> names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) out += ", ";
    out += names[i];
  }
  return out;
}

}  // namespace gi::models

// The registry of result series: one table that says, for every time series a run can store,
// its names (HDF5 group, JSON key, URL path segment, result link), what one series belongs to
// (an element, a contact, a bearing), when it is sampled, which output request asks for it,
// and its columns with units. Everything that handles series reads this table:
//
//   core/run/recorder.cc        which series a run keeps and when it samples them
//   core/study/sweep.cc         the stored-points part of the cost estimate
//   api/result_json.cc          run_series_to_json: {json_key: {name: {column: {unit, values}}}}
//   api/result_hdf5.cc          /runs/<k>/<hdf5_group>/<name>/<column> with a units attribute
//   server/http/result_files.cc GET /v1/jobs/{id}/speeds/{k}/<path_segment> (hyperslab slices)
//                               and the per-speed links of GET /v1/jobs/{id}/result
//   server/http/router.cc       the series route and its 404 message
//   api/openapi.json            the {series} enum, SeriesSlice.kind and the result links
//                               (tests/api/series_test.cc fails until they agree)
//
// Adding a series: a struct in core/run/run.h and its vector in RunResult, an enumerator of
// SeriesKind, its columns and a row of kSeries below, its binding (SeriesBinding), its sampling
// overload record() in core/run/recorder.cc, and its request in requested_owners(); the
// compiler (switch without default, static_asserts below) lists each of those places.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "core/run/run.h"

namespace rotordem::core {

enum class SeriesKind { orbit, poincare, contacts, bearings };

// What one series of a kind belongs to (its name is that element's or pair's name).
enum class SeriesOwner { element, contact, bearing };

// When the recorder samples it: the state at the (decimated) steps or output times, the
// per-interaction evaluation of the step (Workspace::contact_eval, film_eval), or the
// once-per-revolution sections.
enum class SeriesRate { state, evaluation, section };

// A column whose integer values are codes of an enum (the names are written next to it).
enum class ColumnCodes { none, contact_phase };

struct ColumnInfo {
  std::string_view name;
  std::string_view unit;  // SI, "-" for dimensionless
  std::string_view description;
  ColumnCodes codes = ColumnCodes::none;
};

struct SeriesInfo {
  SeriesKind kind;
  std::string_view hdf5_group;    // /runs/<k>/<hdf5_group>/<name>/<column>
  std::string_view json_key;      // key in api::run_series_to_json
  std::string_view path_segment;  // GET /v1/jobs/{id}/speeds/{k}/<path_segment>
  std::string_view link;          // key of the per-speed links of the result document
  SeriesOwner owner;
  SeriesRate rate;
  std::string_view requested_by;  // the numerics.outputs field of a job that asks for it
  std::string_view description;
  const ColumnInfo* columns;
  std::size_t num_columns;
};

namespace detail {

inline constexpr std::array kOrbitColumns{
    ColumnInfo{"t", "s", "time"},
    ColumnInfo{"x", "m", "centre position, x"},
    ColumnInfo{"y", "m", "centre position, y"},
    ColumnInfo{"vx", "m/s", "centre velocity, x"},
    ColumnInfo{"vy", "m/s", "centre velocity, y"},
    ColumnInfo{"spin_angle", "rad", "spin angle (0 for a non-spinning element)"},
    ColumnInfo{"spin_rate", "rad/s", "spin rate (0 for a non-spinning element)"},
};
inline constexpr std::array kPoincareColumns{
    ColumnInfo{"t", "s", "time of the section"},
    ColumnInfo{"x", "m", "centre position, x"},
    ColumnInfo{"y", "m", "centre position, y"},
    ColumnInfo{"vx", "m/s", "centre velocity, x"},
    ColumnInfo{"vy", "m/s", "centre velocity, y"},
};
inline constexpr std::array kContactColumns{
    ColumnInfo{"t", "s", "time of the evaluation"},
    ColumnInfo{"normal_force", "N", "Hertz (or linear) normal force"},
    ColumnInfo{"tangential_force", "N", "tangential spring force, capped by the Coulomb slider"},
    ColumnInfo{"penetration", "m", "penetration (0 when separated)"},
    ColumnInfo{"phase", "-", "separated / stick / slip", ColumnCodes::contact_phase},
};
inline constexpr std::array kBearingColumns{
    ColumnInfo{"t", "s", "time of the evaluation"},
    ColumnInfo{"force_x", "N", "oil-film force on the journal, x"},
    ColumnInfo{"force_y", "N", "oil-film force on the journal, y"},
    ColumnInfo{"eccentricity", "-", "journal eccentricity e/C"},
};

}  // namespace detail

// Indexed by SeriesKind.
inline constexpr std::array kSeries{
    SeriesInfo{SeriesKind::orbit, "orbit", "orbits", "orbit", "orbit", SeriesOwner::element,
               SeriesRate::state, "orbit_elements",
               "orbit time series of an element (uniform in time)", detail::kOrbitColumns.data(),
               detail::kOrbitColumns.size()},
    SeriesInfo{SeriesKind::poincare, "poincare", "poincare", "poincare", "poincare",
               SeriesOwner::element, SeriesRate::section, "poincare_elements",
               "once-per-revolution samples of an element (Poincare section)",
               detail::kPoincareColumns.data(), detail::kPoincareColumns.size()},
    SeriesInfo{SeriesKind::contacts, "contacts", "contacts", "contact-forces", "contact_forces",
               SeriesOwner::contact, SeriesRate::evaluation, "contact_forces",
               "rub-impact force series of a contact \"inner:outer\"",
               detail::kContactColumns.data(), detail::kContactColumns.size()},
    SeriesInfo{SeriesKind::bearings, "bearings", "bearings", "bearings", "bearings",
               SeriesOwner::bearing, SeriesRate::evaluation, "bearing_forces",
               "oil-film force and eccentricity series of a bearing \"journal:housing\"",
               detail::kBearingColumns.data(), detail::kBearingColumns.size()},
};

constexpr const SeriesInfo& series_info(SeriesKind kind) {
  return kSeries[static_cast<std::size_t>(kind)];
}

// The series type of each kind: which RunResult member holds it, the member naming one series,
// and its columns in the order of the kind's ColumnInfo table.
template <class S>
struct SeriesBinding;

template <>
struct SeriesBinding<OrbitSeries> {
  static constexpr SeriesKind kind = SeriesKind::orbit;
  static constexpr auto in_result = &RunResult::orbits;
  static constexpr auto key = &OrbitSeries::element;
  static constexpr std::tuple columns{&OrbitSeries::t,  &OrbitSeries::x,
                                      &OrbitSeries::y,  &OrbitSeries::vx,
                                      &OrbitSeries::vy, &OrbitSeries::spin_angle,
                                      &OrbitSeries::spin_rate};
};
template <>
struct SeriesBinding<PoincareSeries> {
  static constexpr SeriesKind kind = SeriesKind::poincare;
  static constexpr auto in_result = &RunResult::poincare;
  static constexpr auto key = &PoincareSeries::element;
  static constexpr std::tuple columns{&PoincareSeries::t, &PoincareSeries::x, &PoincareSeries::y,
                                      &PoincareSeries::vx, &PoincareSeries::vy};
};
template <>
struct SeriesBinding<ContactSeries> {
  static constexpr SeriesKind kind = SeriesKind::contacts;
  static constexpr auto in_result = &RunResult::contacts;
  static constexpr auto key = &ContactSeries::name;
  static constexpr std::tuple columns{&ContactSeries::t, &ContactSeries::normal_force,
                                      &ContactSeries::tangential_force,
                                      &ContactSeries::penetration, &ContactSeries::phase};
};
template <>
struct SeriesBinding<BearingSeries> {
  static constexpr SeriesKind kind = SeriesKind::bearings;
  static constexpr auto in_result = &RunResult::bearings;
  static constexpr auto key = &BearingSeries::name;
  static constexpr std::tuple columns{&BearingSeries::t, &BearingSeries::force_x,
                                      &BearingSeries::force_y, &BearingSeries::eccentricity};
};

// Every series type, in SeriesKind order.
using SeriesTypes = std::tuple<OrbitSeries, PoincareSeries, ContactSeries, BearingSeries>;

namespace detail {

template <std::size_t... I>
constexpr bool series_tables_agree(std::index_sequence<I...>) {
  return ((SeriesBinding<std::tuple_element_t<I, SeriesTypes>>::kind ==
               static_cast<SeriesKind>(I) &&
           kSeries[I].kind == static_cast<SeriesKind>(I) &&
           std::tuple_size_v<std::remove_cvref_t<
                   decltype(SeriesBinding<std::tuple_element_t<I, SeriesTypes>>::columns)>> ==
               kSeries[I].num_columns) &&
          ...);
}

}  // namespace detail

static_assert(std::tuple_size_v<SeriesTypes> == kSeries.size() &&
                  detail::series_tables_agree(
                      std::make_index_sequence<std::tuple_size_v<SeriesTypes>>{}),
              "kSeries, SeriesTypes and the SeriesBindings must list the same series, in "
              "SeriesKind order, with one member per column");

namespace detail {

template <class R, class F, std::size_t... I>
void for_each_series(R& result, F& f, std::index_sequence<I...>) {
  (f(kSeries[I], result.*SeriesBinding<std::tuple_element_t<I, SeriesTypes>>::in_result), ...);
}

}  // namespace detail

// f(info, series_vector) for every kind, in SeriesKind order (R: RunResult, const or not).
template <class R, class F>
void for_each_series(R& result, F&& f) {
  detail::for_each_series(result, f, std::make_index_sequence<kSeries.size()>{});
}

// f(column_info, values) for every column of one series, in table order.
template <class S, class F>
void for_each_column(S& series, F&& f) {
  using B = SeriesBinding<std::remove_const_t<S>>;
  const SeriesInfo& info = series_info(B::kind);
  std::size_t i = 0;
  std::apply([&](auto... member) { (f(info.columns[i++], series.*member), ...); }, B::columns);
}

// The name of one series (its element's or pair's name).
template <class S>
const std::string& series_name(const S& series) {
  return series.*SeriesBinding<S>::key;
}

}  // namespace rotordem::core

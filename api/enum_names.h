// The JSON names of the core enums: each enumerator's name, spelled as in the C++ source.
//
// One table per enum, used by the scene/job parsers, the JSON Schema generator and the result
// writers, so that a name can never differ between them.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <utility>

#include "core/study/job.h"
#include "core/run/run.h"
#include "core/model/scene.h"

namespace rotordem::api {

template <class E>
struct EnumNames;  // specialised below: `static constexpr std::array kNames{pair{E, name}...}`

#define ROTORDEM_API_ENUM_NAME(E, value)  \
  std::pair {                             \
    E::value, std::string_view { #value } \
  }

template <>
struct EnumNames<core::SpinMode> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::SpinMode, none),
                                     ROTORDEM_API_ENUM_NAME(core::SpinMode, driven),
                                     ROTORDEM_API_ENUM_NAME(core::SpinMode, free)};
};
template <>
struct EnumNames<core::SupportKind> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::SupportKind, fixed),
                                     ROTORDEM_API_ENUM_NAME(core::SupportKind, free),
                                     ROTORDEM_API_ENUM_NAME(core::SupportKind, spring)};
};
template <>
struct EnumNames<core::ElementShape> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::ElementShape, disk),
                                     ROTORDEM_API_ENUM_NAME(core::ElementShape, ring)};
};
template <>
struct EnumNames<core::NormalLaw> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::NormalLaw, hertz),
                                     ROTORDEM_API_ENUM_NAME(core::NormalLaw, linear)};
};
template <>
struct EnumNames<core::ContactDamping> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::ContactDamping, tsuji),
                                     ROTORDEM_API_ENUM_NAME(core::ContactDamping, paper)};
};
template <>
struct EnumNames<core::BearingModel> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::BearingModel, capone),
                                     ROTORDEM_API_ENUM_NAME(core::BearingModel, ocvirk_pi),
                                     ROTORDEM_API_ENUM_NAME(core::BearingModel, full_film),
                                     ROTORDEM_API_ENUM_NAME(core::BearingModel, long_full_film)};
};
template <>
struct EnumNames<core::IntegratorKind> {
  static constexpr std::array kNames{
      ROTORDEM_API_ENUM_NAME(core::IntegratorKind, automatic),
      ROTORDEM_API_ENUM_NAME(core::IntegratorKind, central_difference),
      ROTORDEM_API_ENUM_NAME(core::IntegratorKind, leapfrog),
      ROTORDEM_API_ENUM_NAME(core::IntegratorKind, rk4),
      ROTORDEM_API_ENUM_NAME(core::IntegratorKind, dopri5),
      ROTORDEM_API_ENUM_NAME(core::IntegratorKind, bdf)};
};
template <>
struct EnumNames<core::RunStatus> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::RunStatus, completed),
                                     ROTORDEM_API_ENUM_NAME(core::RunStatus, diverged),
                                     ROTORDEM_API_ENUM_NAME(core::RunStatus, cancelled),
                                     ROTORDEM_API_ENUM_NAME(core::RunStatus, step_limit)};
};
template <>
struct EnumNames<core::ContactPhase> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::ContactPhase, separated),
                                     ROTORDEM_API_ENUM_NAME(core::ContactPhase, stick),
                                     ROTORDEM_API_ENUM_NAME(core::ContactPhase, slip)};
};
template <>
struct EnumNames<core::SweepStart> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::SweepStart, cold),
                                     ROTORDEM_API_ENUM_NAME(core::SweepStart, continuation)};
};
template <>
struct EnumNames<core::SweepDirection> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::SweepDirection, up),
                                     ROTORDEM_API_ENUM_NAME(core::SweepDirection, down)};
};
template <>
struct EnumNames<core::TransientMode> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::TransientMode, fixed),
                                     ROTORDEM_API_ENUM_NAME(core::TransientMode, converged)};
};
template <>
struct EnumNames<core::PoincarePlane> {
  static constexpr std::array kNames{ROTORDEM_API_ENUM_NAME(core::PoincarePlane, x_y),
                                     ROTORDEM_API_ENUM_NAME(core::PoincarePlane, x_vx),
                                     ROTORDEM_API_ENUM_NAME(core::PoincarePlane, y_vy)};
};

#undef ROTORDEM_API_ENUM_NAME

template <class E>
concept NamedEnum = requires {
  EnumNames<E>::kNames;
};

// The JSON name of `value` ("" for a value outside the table, which the core never produces).
template <NamedEnum E>
constexpr std::string_view to_string(E value) {
  for (const auto& [e, name] : EnumNames<E>::kNames) {
    if (e == value) return name;
  }
  return {};
}

// The enumerator called `name`, or nullopt (e.g. for CLI flags: `--integrator rk4`).
template <NamedEnum E>
constexpr std::optional<E> enum_from_string(std::string_view name) {
  for (const auto& [e, n] : EnumNames<E>::kNames) {
    if (n == name) return e;
  }
  return std::nullopt;
}

}  // namespace rotordem::api

#include "server/http/shard_codec.h"

#include <bit>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "api/enum_names.h"

namespace rotordem::server {

namespace {

static_assert(std::endian::native == std::endian::little, "the shard codec writes native bytes");

// A new field in one of these structs changes its size: add it to fields() below, then the size.
static_assert(sizeof(core::SpeedResult) == 936, "core::SpeedResult changed: update the codec");
static_assert(sizeof(core::RunResult) == 520, "core::RunResult changed: update the codec");
static_assert(sizeof(core::State) == 88, "core::State changed: update the codec");
static_assert(sizeof(core::analysis::Classification) == 352,
              "core::analysis::Classification changed: update the codec");
static_assert(sizeof(core::analysis::Evidence) == 264,
              "core::analysis::Evidence changed: update the codec");

constexpr char kMagic[4] = {'R', 'D', 'S', 'H'};
constexpr std::uint32_t kVersion = 1;

template <class A, class T>
void fields(A& a, T& v);

class Writer {
 public:
  std::string out;

  template <class... T>
  void operator()(const T&... values) {
    (put(values), ...);
  }

 private:
  void raw(const void* data, std::size_t n) { out.append(static_cast<const char*>(data), n); }
  template <class T>
  void put(const T& v) {
    if constexpr (std::is_enum_v<T>) {
      put(static_cast<std::int64_t>(v));
    } else if constexpr (std::is_same_v<T, bool>) {
      const std::uint8_t b = v ? 1 : 0;
      raw(&b, 1);
    } else if constexpr (std::is_arithmetic_v<T>) {
      raw(&v, sizeof v);
    } else {
      fields(*this, v);
    }
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  void put(const Eigen::VectorXd& x) {
    put(static_cast<std::uint64_t>(x.size()));
    raw(x.data(), sizeof(double) * static_cast<std::size_t>(x.size()));
  }
  template <class T>
  void put(const std::optional<T>& v) {
    put(v.has_value());
    if (v) put(*v);
  }
  template <class T>
  void put(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      raw(v.data(), sizeof(T) * v.size());
    } else {
      for (const T& x : v) put(x);
    }
  }
};

// An enum read from a worker's body must be one of its enumerators: the merge indexes tables
// by them (integrator traits, names), so an out-of-range value would read past a table.
template <class T>
concept NamedEnum = requires { api::EnumNames<T>::kNames; };

// The enums without a name table: enumerators 0..last.
template <class T>
constexpr std::int64_t kLastEnumerator = -1;
template <>
constexpr std::int64_t kLastEnumerator<ShardStatus> = static_cast<std::int64_t>(ShardStatus::failed);
template <>
constexpr std::int64_t kLastEnumerator<core::analysis::Status> =
    static_cast<std::int64_t>(core::analysis::Status::invalid_argument);

template <class T>
T checked_enum(std::int64_t x) {
  if constexpr (NamedEnum<T>) {
    for (const auto& [value, name] : api::EnumNames<T>::kNames) {
      if (static_cast<std::int64_t>(value) == x) return value;
    }
  } else {
    static_assert(kLastEnumerator<T> >= 0,
                  "an enum in the shard codec needs its api::EnumNames table or kLastEnumerator");
    if (x >= 0 && x <= kLastEnumerator<T>) return static_cast<T>(x);
  }
  throw std::runtime_error("the shard result holds " + std::to_string(x) +
                           ", not a value of one of its enums");
}

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  std::size_t left() const { return in_.size() - at_; }

  template <class... T>
  void operator()(T&... values) {
    (get(values), ...);
  }

 private:
  void raw(void* data, std::size_t n) {
    if (n > left()) throw std::runtime_error("the shard result is truncated");
    std::memcpy(data, in_.data() + at_, n);
    at_ += n;
  }
  std::size_t length(std::size_t element_size) {
    std::uint64_t n = 0;
    raw(&n, sizeof n);
    // Every element takes at least one byte: a length beyond the bytes left is a corrupt body.
    if (n > left() / std::max<std::size_t>(1, element_size)) {
      throw std::runtime_error("the shard result holds a length beyond its end");
    }
    return static_cast<std::size_t>(n);
  }
  template <class T>
  void get(T& v) {
    if constexpr (std::is_enum_v<T>) {
      std::int64_t x = 0;
      get(x);
      v = checked_enum<T>(x);
    } else if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t b = 0;
      raw(&b, 1);
      v = b != 0;
    } else if constexpr (std::is_arithmetic_v<T>) {
      raw(&v, sizeof v);
    } else {
      fields(*this, v);
    }
  }
  void get(std::string& s) {
    s.resize(length(1));
    raw(s.data(), s.size());
  }
  void get(Eigen::VectorXd& x) {
    x.resize(static_cast<Eigen::Index>(length(sizeof(double))));
    raw(x.data(), sizeof(double) * static_cast<std::size_t>(x.size()));
  }
  template <class T>
  void get(std::optional<T>& v) {
    bool has = false;
    get(has);
    if (has) {
      v.emplace();
      get(*v);
    } else {
      v.reset();
    }
  }
  template <class T>
  void get(std::vector<T>& v) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      v.resize(length(sizeof(T)));
      raw(v.data(), sizeof(T) * v.size());
    } else {
      v.resize(length(1));
      for (T& x : v) get(x);
    }
  }

  std::string_view in_;
  std::size_t at_ = 0;
};

// Each struct's fields, once, for both directions (T is const when writing).
template <class A, class T>
void fields(A& a, T& v) {
  using U = std::remove_const_t<T>;
  if constexpr (std::is_same_v<U, core::Divergence>) {
    a(v.time, v.revolution, v.element, v.reason, v.suggested_dt);
  } else if constexpr (std::is_same_v<U, core::OrbitSeries>) {
    a(v.element, v.t, v.x, v.y, v.vx, v.vy, v.spin_angle, v.spin_rate);
  } else if constexpr (std::is_same_v<U, core::ContactSeries>) {
    a(v.name, v.t, v.normal_force, v.tangential_force, v.penetration, v.phase);
  } else if constexpr (std::is_same_v<U, core::BearingSeries>) {
    a(v.name, v.t, v.force_x, v.force_y, v.eccentricity);
  } else if constexpr (std::is_same_v<U, core::PoincareSeries>) {
    a(v.element, v.t, v.x, v.y, v.vx, v.vy);
  } else if constexpr (std::is_same_v<U, core::RubStats>) {
    a(v.name, v.impacts, v.impacts_per_revolution, v.contact_time_fraction, v.sliding_fraction,
      v.peak_normal_force, v.mean_impulse_per_impact, v.peak_penetration);
  } else if constexpr (std::is_same_v<U, core::ElementExtremes>) {
    a(v.element, v.max_radius, v.min_x, v.max_x, v.min_y, v.max_y);
  } else if constexpr (std::is_same_v<U, core::ContactHistory>) {
    a(v.tangential_force, v.in_contact);
  } else if constexpr (std::is_same_v<U, core::State>) {
    a(v.t, v.step, v.q, v.v, v.v_half, v.contacts);
  } else if constexpr (std::is_same_v<U, core::RunResult>) {
    a(v.status, v.divergence, v.integrator, v.integrator_reason, v.resolution_error, v.speed_rpm,
      v.dt, v.steps_per_revolution, v.step_limited_by, v.steps, v.force_evaluations,
      v.record_start_time, v.end_time, v.wall_time_s, v.orbits, v.poincare, v.contacts,
      v.bearings, v.rub, v.extremes, v.warnings, v.final_state, v.section_states);
  } else if constexpr (std::is_same_v<U, core::analysis::Fraction>) {
    a(v.p, v.q, v.error);
  } else if constexpr (std::is_same_v<U, core::analysis::SpectralPeak>) {
    a(v.frequency, v.amplitude, v.fraction, v.nearest, v.label, v.on_fraction);
  } else if constexpr (std::is_same_v<U, core::analysis::Evidence>) {
    a(v.num_points, v.period_candidate, v.period_mismatch, v.period_tolerance, v.transient,
      v.contraction_rate, v.revolutions_to_converge, v.num_clusters, v.cluster_spread,
      v.cluster_radius, v.cluster_period, v.rotation_number, v.rotation_fraction,
      v.on_closed_curve, v.curve_roughness, v.lle, v.lle_spread, v.lle_standard_error, v.k,
      v.components, v.broadband_floor_db, v.notes);
  } else if constexpr (std::is_same_v<U, core::analysis::Classification>) {
    a(v.status, v.reason, v.regime, v.period, v.confidence, v.evidence);
  } else if constexpr (std::is_same_v<U, core::SpeedResult>) {
    a(v.speed_rpm, v.run, v.classification, v.observed_element, v.length_scale,
      v.transient_revolutions, v.transient_converged);
  } else if constexpr (std::is_same_v<U, ShardResult>) {
    a(v.job_id, v.shard, v.first, v.count, v.status, v.reason, v.worker, v.threads,
      v.wall_time_s, v.warnings, v.speeds);
  } else {
    static_assert(sizeof(U) == 0, "no codec for this type");
  }
}

}  // namespace

std::string encode_shard(const ShardResult& shard) {
  Writer w;
  w.out.append(kMagic, sizeof kMagic);
  w(kVersion, shard);
  return std::move(w.out);
}

ShardResult decode_shard(std::string_view bytes) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw std::runtime_error("the body is not a rotordem shard result (no RDSH header)");
  }
  Reader r(bytes.substr(sizeof kMagic));
  std::uint32_t version = 0;
  r(version);
  if (version != kVersion) {
    throw std::runtime_error("shard result version " + std::to_string(version) +
                             " is not this server's (" + std::to_string(kVersion) +
                             "): run workers of the API node's version");
  }
  ShardResult shard;
  r(shard);
  if (r.left() != 0) throw std::runtime_error("the shard result has bytes after its end");
  if (shard.status == ShardStatus::done &&
      shard.speeds.size() != static_cast<std::size_t>(shard.count)) {
    throw std::runtime_error("the shard result holds " + std::to_string(shard.speeds.size()) +
                             " speeds, its header says " + std::to_string(shard.count));
  }
  return shard;
}

}  // namespace rotordem::server

#include "core/run/recorder.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/forces/dynamics.h"
#include "core/run/integrators/dopri5.h"

namespace rotordem::core {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<int> element_indices(const Model& m, const std::vector<std::string>& names) {
  std::vector<int> out;
  for (const std::string& name : names) {
    const int e = m.element_index(name);
    if (e >= 0) out.push_back(e);
  }
  return out;
}

std::vector<int> all_indices(std::size_t n) {
  std::vector<int> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<int>(i);
  return out;
}

// Position and velocity of element e (its rest position when it has no DOFs).
void push_kinematics(const Model& m, int e, const SampleSource& src, std::vector<double>& x,
                     std::vector<double>& y, std::vector<double>& vx, std::vector<double>& vy) {
  const int d = m.dof[e];
  x.push_back(d >= 0 ? (*src.q)[d] : m.rest_position[e][0]);
  y.push_back(d >= 0 ? (*src.q)[d + 1] : m.rest_position[e][1]);
  vx.push_back(d >= 0 ? (*src.v)[d] : 0.0);
  vy.push_back(d >= 0 ? (*src.v)[d + 1] : 0.0);
}

// ---- one sample of each series kind (the registry's "who records it") ----

void record(OrbitSeries& o, int e, const SampleSource& src) {
  o.spin_angle.push_back(spin_angle(src.m, src.ws, e, src.t, *src.q));
  o.spin_rate.push_back(spin_rate(src.m, src.ws, e, src.t, *src.v));
  o.t.push_back(src.t);
  push_kinematics(src.m, e, src, o.x, o.y, o.vx, o.vy);
}

void record(PoincareSeries& p, int e, const SampleSource& src) {
  p.t.push_back(src.t);
  push_kinematics(src.m, e, src, p.x, p.y, p.vx, p.vy);
}

void record(ContactSeries& c, int i, const SampleSource& src) {
  const ContactEval& ev = src.ws.contact_eval[static_cast<std::size_t>(i)];
  c.t.push_back(src.t);
  c.normal_force.push_back(ev.normal_force);
  c.tangential_force.push_back(ev.tangential_force);
  c.penetration.push_back(std::max(ev.penetration, 0.0));
  c.phase.push_back(static_cast<std::int8_t>(ev.phase));
}

void record(BearingSeries& b, int i, const SampleSource& src) {
  const FilmEval& ev = src.ws.film_eval[static_cast<std::size_t>(i)];
  b.t.push_back(src.t);
  b.force_x.push_back(ev.fx);
  b.force_y.push_back(ev.fy);
  b.eccentricity.push_back(ev.eccentricity);
}

// The name of owner `i` of a series of `owner` kind.
const std::string& owner_name(const Model& m, SeriesOwner owner, int i) {
  const auto k = static_cast<std::size_t>(i);
  switch (owner) {
    case SeriesOwner::element:
      return m.element_names[k];
    case SeriesOwner::contact:
      return m.contacts[k].name;
    case SeriesOwner::bearing:
      return m.bearings[k].name;
  }
  return m.element_names[k];  // unreachable: every owner is handled above
}

}  // namespace

std::vector<int> requested_owners(const Model& m, const OutputRequest& out, SeriesKind kind) {
  switch (kind) {
    case SeriesKind::orbit:
      return element_indices(m, out.orbit_elements);
    case SeriesKind::poincare:
      return element_indices(m, out.poincare_elements);
    case SeriesKind::contacts:
      return out.contact_forces ? all_indices(m.contacts.size()) : std::vector<int>{};
    case SeriesKind::bearings:
      return out.bearing_forces ? all_indices(m.bearings.size()) : std::vector<int>{};
  }
  return {};
}

Recorder::Recorder(const Model& m, const RunConfig& cfg, int steps_per_revolution, RunResult& r)
    : m_(m), r_(r) {
  decimation_ = std::max(1, cfg.outputs.orbit_decimation);
  if (cfg.outputs.orbit_samples_per_revolution > 0 && steps_per_revolution > 0) {
    decimation_ = std::max(1, steps_per_revolution / cfg.outputs.orbit_samples_per_revolution);
  }
  for (const SeriesInfo& info : kSeries) {
    owners_[static_cast<std::size_t>(info.kind)] = requested_owners(m, cfg.outputs, info.kind);
  }
  samples_per_rev_ = cfg.outputs.orbit_samples_per_revolution;
  clear();
}

void Recorder::clear() {
  for_each_series(r_, [&](const SeriesInfo& info, auto& all) {
    using S = typename std::remove_reference_t<decltype(all)>::value_type;
    all.clear();
    for (int owner : owners_[static_cast<std::size_t>(info.kind)]) {
      S& s = all.emplace_back();
      s.*SeriesBinding<S>::key = owner_name(m_, info.owner, owner);
    }
  });
  r_.extremes.clear();
  for (int e = 0; e < m_.num_elements; ++e) {
    if (m_.dof[e] < 0) continue;
    ElementExtremes x;
    x.element = m_.element_names[e];
    x.min_x = x.min_y = kInf;
    x.max_x = x.max_y = -kInf;
    r_.extremes.push_back(x);
  }
  rub_.assign(m_.contacts.size(), {});
  steps_ = 0;
  recorded_time_ = 0.0;
}

void Recorder::retune(int steps_per_revolution) {
  if (samples_per_rev_ > 0) decimation_ = std::max(1, steps_per_revolution / samples_per_rev_);
}

void Recorder::sample(SeriesRate rate, const SampleSource& source) {
  for_each_series(r_, [&](const SeriesInfo& info, auto& all) {
    if (info.rate != rate) return;
    const std::vector<int>& owners = owners_[static_cast<std::size_t>(info.kind)];
    assert(owners.size() == all.size());
    for (std::size_t i = 0; i < all.size(); ++i) record(all[i], owners[i], source);
  });
}

bool Recorder::wants(SeriesRate rate) const {
  for (const SeriesInfo& info : kSeries) {
    if (info.rate == rate && !owners_[static_cast<std::size_t>(info.kind)].empty()) return true;
  }
  return false;
}

void Recorder::begin(const State& s, const Workspace& ws) {
  sample_states(s, ws);
  steps_ = 1;
}

void Recorder::step(const State& s, const Workspace& ws, double dt) {
  const bool take = steps_ % decimation_ == 0;
  ++steps_;
  recorded_time_ += dt;
  if (take) {
    sample_states(s, ws);
    sample_evaluations(s.t - dt, ws);
  }
  extremes(s);
  for (std::size_t i = 0; i < rub_.size(); ++i) {
    const ContactEval& ev = ws.contact_eval[i];
    const bool in = ev.penetration > 0.0;
    rub(i, in, in ? ev.normal_force : 0.0, ev.penetration, ev.phase == ContactPhase::slip,
        in ? ev.normal_force * dt : 0.0, dt);
  }
}

void Recorder::adaptive_step(const State& s, const Workspace& ws, double h) {
  recorded_time_ += h;
  extremes(s);
  for (std::size_t i = 0; i < rub_.size(); ++i) {
    const ContactStepSummary c = dopri5_contact_summary(ws, h, static_cast<int>(i));
    rub(i, c.in_contact, c.peak_force, c.peak_penetration, c.slipping, c.impulse, h);
  }
}

void Recorder::implicit_step(const State& s, const Workspace& ws, double h) {
  recorded_time_ += h;
  extremes(s);
  for (std::size_t i = 0; i < rub_.size(); ++i) {
    const ContactEval& ev = ws.contact_eval[i];
    const bool in = ev.penetration > 0.0;
    rub(i, in, in ? ev.normal_force : 0.0, ev.penetration, ev.phase == ContactPhase::slip,
        in ? ev.normal_force * h : 0.0, h);
  }
}

void Recorder::sample_states(const State& s, const Workspace& ws) {
  sample(SeriesRate::state, {m_, ws, s.t, &s.q, &s.v});
}

void Recorder::sample_evaluations(double t, const Workspace& ws) {
  sample(SeriesRate::evaluation, {m_, ws, t});
}

void Recorder::section(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double t,
                       const Workspace& ws) {
  sample(SeriesRate::section, {m_, ws, t, &q, &v});
}

void Recorder::extremes(const State& s) {
  std::size_t k = 0;
  for (int e = 0; e < m_.num_elements; ++e) {
    const int d = m_.dof[e];
    if (d < 0) continue;
    ElementExtremes& x = r_.extremes[k++];
    const double px = s.q[d], py = s.q[d + 1];
    x.min_x = std::min(x.min_x, px);
    x.max_x = std::max(x.max_x, px);
    x.min_y = std::min(x.min_y, py);
    x.max_y = std::max(x.max_y, py);
    const double rx = px - m_.rest_position[e][0], ry = py - m_.rest_position[e][1];
    x.max_radius = std::max(x.max_radius, rx * rx + ry * ry);  // squared until finish()
  }
}

void Recorder::finish(double revolutions) {
  r_.rub.clear();
  for (std::size_t i = 0; i < rub_.size(); ++i) {
    Rub& rb = rub_[i];
    if (rb.in_contact) rb.impulse_total += rb.impulse_current;
    RubStats st;
    st.name = m_.contacts[i].name;
    st.impacts = rb.impacts;
    st.impacts_per_revolution =
        revolutions > 0.0 ? static_cast<double>(rb.impacts) / revolutions : 0.0;
    st.contact_time_fraction = recorded_time_ > 0.0 ? rb.contact_time / recorded_time_ : 0.0;
    st.sliding_fraction = rb.contact_time > 0.0 ? rb.slip_time / rb.contact_time : 0.0;
    st.peak_normal_force = rb.peak_force;
    st.mean_impulse_per_impact =
        rb.impacts > 0 ? rb.impulse_total / static_cast<double>(rb.impacts) : 0.0;
    st.peak_penetration = rb.peak_penetration;
    r_.rub.push_back(st);
  }
  for (ElementExtremes& x : r_.extremes) {
    if (!std::isfinite(x.min_x)) x.min_x = x.max_x = x.min_y = x.max_y = 0.0;
    x.max_radius = std::sqrt(x.max_radius);
  }
}

// One step of contact i: in contact or not, its peak normal force and penetration, sliding,
// the normal impulse it carried [N s] and its length [s].
void Recorder::rub(std::size_t i, bool in, double peak_force, double peak_penetration, bool slip,
                   double impulse, double dt) {
  Rub& rb = rub_[i];
  if (in && !rb.in_contact) {
    ++rb.impacts;
    rb.impulse_current = 0.0;
  }
  if (!in && rb.in_contact) rb.impulse_total += rb.impulse_current;
  rb.in_contact = in;
  if (!in) return;
  rb.contact_time += dt;
  if (slip) rb.slip_time += dt;
  rb.impulse_current += impulse;
  rb.peak_force = std::max(rb.peak_force, peak_force);
  rb.peak_penetration = std::max(rb.peak_penetration, peak_penetration);
}

}  // namespace rotordem::core

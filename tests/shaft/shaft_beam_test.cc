// ShaftBeam as a hot-path operator: allocation-free apply(), consistent with its matrix, and
// the structural properties of K (symmetry, rigid-body null space, energy).
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/model/shaft_beam.h"
#include "tests/shaft/shaft_test_util.h"

// Counting global allocator (Drake's LimitMalloc in miniature): every operator new in this
// executable goes through here.
namespace {
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted_alloc(size); }
void* operator new[](std::size_t size) { return counted_alloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace rotordem::test {
namespace {

// apply() vs stiffness_matrix() * w: the matrix is apply() on unit vectors, symmetrised, so
// they differ by rounding of an O(n) recurrence only.
constexpr double kConsistency = 1e-12;
// Symmetry, null space and energy are exact in exact arithmetic; the three-moment solve
// loses ~cond(A) ~ (max L/EI / min L/EI) digits on irregular shafts.
constexpr double kStructure = 1e-10;

core::ShaftBeam random_shaft(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> z{0.0}, ei;
  for (int i = 1; i < n; ++i) {
    z.push_back(z.back() + 0.01 + 0.2 * u(rng));
    ei.push_back(1.0e2 * std::pow(100.0, u(rng)));
  }
  return core::ShaftBeam(z, ei);
}

Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = 1e-3 * u(rng);
  return v;
}

TEST(ShaftBeam, CountingAllocatorSeesAllocations) {
  // Guards the allocation test below against a counter that never counts.
  const long before = g_allocations.load();
  void* p = ::operator new(64);
  ::operator delete(p);
  EXPECT_EQ(g_allocations.load() - before, 1);
}

TEST(ShaftBeam, ApplyAllocatesNothing) {
  for (int n : {2, 3, 10, 50, 2000}) {
    const core::ShaftBeam beam = random_shaft(n, 1u);
    std::vector<double> scratch(beam.scratch_size()), f(n), m(n);
    const Eigen::VectorXd w = random_vector(n, 2u);
    const long before = g_allocations.load();
    for (int repeat = 0; repeat < 10; ++repeat) {
      beam.apply(w.data(), f.data(), scratch.data());
      beam.bending_moments(w.data(), m.data());
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << "n = " << n;
  }
}

TEST(ShaftBeam, ApplyEqualsMinusStiffnessTimesW) {
  for (int n : {2, 3, 4, 17, 50}) {
    const core::ShaftBeam beam = random_shaft(n, 3u);
    const Eigen::MatrixXd k = beam.stiffness_matrix();
    std::vector<double> scratch(beam.scratch_size());
    for (unsigned seed = 0; seed < 3; ++seed) {
      const Eigen::VectorXd w = random_vector(n, 10u + seed);
      Eigen::VectorXd f(n);
      beam.apply(w.data(), f.data(), scratch.data());
      const Eigen::VectorXd expected = -(k * w);
      const double scale = k.cwiseAbs().maxCoeff() * w.cwiseAbs().maxCoeff();
      EXPECT_LE((f - expected).cwiseAbs().maxCoeff(), kConsistency * scale) << "n = " << n;
      // f may alias w (documented): same result in place.
      Eigen::VectorXd in_place = w;
      beam.apply(in_place.data(), in_place.data(), scratch.data());
      EXPECT_EQ((in_place - f).cwiseAbs().maxCoeff(), 0.0) << "n = " << n;
    }
  }
}

TEST(ShaftBeam, OperatorIsSymmetricWithRigidBodyNullSpace) {
  for (int n : {3, 8, 50}) {
    const core::ShaftBeam beam = random_shaft(n, 4u);
    // The raw columns, before stiffness_matrix()'s symmetrisation.
    Eigen::MatrixXd raw(n, n);
    std::vector<double> scratch(beam.scratch_size());
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(n), f(n);
    for (int j = 0; j < n; ++j) {
      unit[j] = 1.0;
      beam.apply(unit.data(), f.data(), scratch.data());
      raw.col(j) = -f;
      unit[j] = 0.0;
    }
    const double scale = raw.cwiseAbs().maxCoeff();
    EXPECT_LT((raw - raw.transpose()).cwiseAbs().maxCoeff(), kStructure * scale) << n;
    // Rigid translation and rotation cost no force.
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i) z[i] = beam.positions()[i];
    const double z_max = z.cwiseAbs().maxCoeff();
    EXPECT_LT((raw * Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff(), kStructure * scale * n);
    EXPECT_LT((raw * z).cwiseAbs().maxCoeff(), kStructure * scale * n * z_max);
    // Positive semi-definite with exactly two zero eigenvalues.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(beam.stiffness_matrix());
    const double lmax = eig.eigenvalues().maxCoeff();
    EXPECT_LT(std::abs(eig.eigenvalues()[0]), kStructure * lmax) << n;
    EXPECT_LT(std::abs(eig.eigenvalues()[1]), kStructure * lmax) << n;
    EXPECT_GT(eig.eigenvalues()[2], kStructure * lmax) << n;
  }
}

TEST(ShaftBeam, EnergyIsIntegralOfMomentSquaredOverEI) {
  // w^T K w / 2 = int M^2 / (2 EI) dz with M linear between nodes.
  const int n = 30;
  const core::ShaftBeam beam = random_shaft(n, 6u);
  const Eigen::VectorXd w = random_vector(n, 7u);
  Eigen::VectorXd m(n);
  beam.bending_moments(w.data(), m.data());
  double integral = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    const double l = beam.positions()[i + 1] - beam.positions()[i];
    integral += l / (3.0 * beam.flexural_rigidity()[i]) *
                (m[i] * m[i] + m[i] * m[i + 1] + m[i + 1] * m[i + 1]);
  }
  const double energy = w.dot(beam.stiffness_matrix() * w);
  EXPECT_NEAR(energy, integral, kStructure * integral);
  EXPECT_EQ(m[0], 0.0);
  EXPECT_EQ(m[n - 1], 0.0);
}

}  // namespace
}  // namespace rotordem::test

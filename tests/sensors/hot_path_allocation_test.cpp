// The hot path allocates nothing once warm: an Ottawa-like engine (Pinson-15 + map bias, GPS,
// barometer, Doppler LiDAR, magnetometer; EKF, and UKF) run for 50 epochs in covariance mode (with and
// without the per-source Qd split of the error budget) and with simulated measurements (Monte
// Carlo) makes no heap allocation after its first epochs. Counted by replacing malloc, calloc
// and realloc for the whole process (glibc's documented replacement; Eigen allocates through
// malloc, operator new too), so the plugins, the SDK library and the engine are all covered.
#include "altitude.hpp"
#include "body_velocity.hpp"
#include "common.hpp"
#include "ekf.hpp"
#include "ukf.hpp"
#include "fogm.hpp"
#include "magnetic_anomaly.hpp"
#include "map_support.hpp"
#include "gnss_pseudorange.hpp"
#include "gnss_pseudorange_rate.hpp"
#include "pinson15_ned.hpp"
#include "position.hpp"

#include <pntfuse/runtime/engine.hpp>

#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
}

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
__attribute__((visibility("default"))) void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
__attribute__((visibility("default"))) void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
__attribute__((visibility("default"))) void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
}

namespace pntfuse {
namespace {

using namespace test;

// Allocations made by f().
template <class F>
long allocations_in(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

struct OttawaLikeEngine {
  ScratchDir dir;
  std::shared_ptr<inertial::Pinson15Ned> ins = std::make_shared<inertial::Pinson15Ned>();
  std::shared_ptr<inertial::Fogm> map_bias = std::make_shared<inertial::Fogm>();
  std::vector<std::shared_ptr<const MeasurementProcessor>> processors;
  std::unique_ptr<runtime::FusionEngine> engine;
  std::vector<Measurement> measurements;  // per processor: simulate()'s workspace
  NavSolution reference;
  Rng rng{7};
  double t_s = 0.0;

  explicit OttawaLikeEngine(std::shared_ptr<FusionStrategy> strategy) {
    PluginContext context = pinson_context();
    context.label = "ins";
    ins->attach(context);
    ins->configure(parse_config("imu: hg9900\ninitial_sigma: {position: 1.0, velocity: 3.0e-4, tilt: 2.0e-4}"));
    context.label = "map_bias";
    map_bias->attach(context);
    map_bias->configure(parse_config("sigma: 10.0\ntau: 600"));
    auto gps = std::make_shared<sensors::PositionProcessor>();
    configure(*gps, "sigma: 10.0\nlever_arm_b: [1.0, 0.2, -0.5]");
    auto baro = std::make_shared<sensors::AltitudeProcessor>();
    configure(*baro, "sigma: 1.0");
    auto lidar = std::make_shared<sensors::BodyVelocityProcessor>();
    configure(*lidar, "sigma: 0.03\nlever_arm_b: [2, 0.5, -1]");
    auto mag = std::make_shared<sensors::MagneticAnomalyProcessor>();
    configure(*mag, "sigma: 10.0\nbias_block: map_bias\nmap: " + write_smooth_map(dir).string());
    processors = {gps, baro, lidar, mag};
    measurements.resize(processors.size());
    engine = std::make_unique<runtime::FusionEngine>(
        std::vector<std::shared_ptr<const StateBlock>>{ins, map_bias}, processors, std::move(strategy));
    std::mt19937_64 ref_rng(3);
    reference = on_map_reference(ref_rng);
  }

  // One 1 s epoch: propagation and the four updates; with `simulated` the measurements are drawn
  // by simulate() about the reference (Monte Carlo), else they carry no z (covariance mode).
  void epoch(bool split_noise, bool simulated) {
    engine->propagate(reference, t_s, t_s + 1.0, split_noise);
    t_s += 1.0;
    reference.t_s = t_s;
    const Eigen::VectorXd& no_bias = zeros_;
    for (std::size_t i = 0; i < processors.size(); ++i) {
      Measurement& z = measurements[i];
      if (simulated) {
        const Eigen::VectorXd& true_touched = i == 3 ? zeros16_ : no_bias;
        ASSERT_TRUE(processors[i]->simulate(reference, true_touched, rng, z));
      } else {
        z.z.resize(0);
      }
      z.t_s = t_s;
      ASSERT_NE(engine->update(i, z, reference), nullptr) << "processor " << i;
    }
  }

  Eigen::VectorXd zeros_ = Eigen::VectorXd::Zero(15), zeros16_ = Eigen::VectorXd::Zero(16);
};

TEST(HotPath, TheCounterSeesAllocations) {
  EXPECT_GE(allocations_in([] { std::vector<double> v(100); v[3] = 1.0; }), 1);
  EXPECT_GE(allocations_in([] { Eigen::MatrixXd M = Eigen::MatrixXd::Zero(16, 16); M(1, 1) = 2.0; }), 1);
}

// Allocations over 50 epochs after 3 warm-up epochs; the run must stay finite.
long warm_allocations(bool split_noise, bool simulated,
                      std::shared_ptr<FusionStrategy> strategy = std::make_shared<fusion::Ekf>()) {
  OttawaLikeEngine e(std::move(strategy));
  for (int k = 0; k < 3; ++k) e.epoch(split_noise, simulated);
  const long n = allocations_in([&] {
    for (int k = 0; k < 50; ++k) e.epoch(split_noise, simulated);
  });
  EXPECT_GT(e.engine->strategy().covariance()(0, 0), 0.0);
  EXPECT_TRUE(e.engine->strategy().estimate().allFinite());
  return n;
}

TEST(HotPath, CovarianceEpochsAllocateNothingOnceWarm) { EXPECT_EQ(warm_allocations(false, false), 0); }
TEST(HotPath, ErrorBudgetSplitAllocatesNothingOnceWarm) { EXPECT_EQ(warm_allocations(true, false), 0); }
TEST(HotPath, MonteCarloEpochsAllocateNothingOnceWarm) { EXPECT_EQ(warm_allocations(false, true), 0); }
// The UKF pushes its 32 sigma points through every processor's measurement function.
TEST(HotPath, UkfEpochsAllocateNothingOnceWarm) {
  auto ukf = [] {
    auto f = std::make_shared<fusion::Ukf>();
    f->configure(parse_config("{}"));
    return f;
  };
  EXPECT_EQ(warm_allocations(false, false, ukf()), 0);
  EXPECT_EQ(warm_allocations(false, true, ukf()), 0);
}

// The tightly coupled GNSS processors per epoch (simulate, then generate_model with that
// measurement, as in Monte Carlo; and without one, as in covariance mode) while the visible
// satellites stay the same: a change of their number resizes H, R and z, once.
TEST(HotPath, GnssProcessorsAllocateNothingOnceWarm) {
  namespace kit = pntfuse::testing;
  const std::shared_ptr<const StateBlock> ins = kit::reference_inertial_block();
  const std::vector<BlockInfo> blocks{kit::block_info(*ins, "pinson15_ned"),
                                      {"clock", "clock", {"clock_bias", "clock_drift"}, false}};
  const std::vector<std::shared_ptr<const MeasurementProcessor>> gnss{
      kit::make_configured<gnss::PseudorangeProcessor>("sigma: 3\nclock_block: clock\nlever_arm_b: [1, 0.5, -0.2]",
                                                        "gps", blocks),
      kit::make_configured<gnss::PseudorangeRateProcessor>("sigma: 0.05\nclock_block: clock", "doppler", blocks)};
  const NavSolution reference = conformance::flight_points()[0];
  Eigen::VectorXd touched = Eigen::VectorXd::Zero(17);
  touched(15) = 100.0;
  Rng rng(5);
  std::vector<Measurement> z(gnss.size());
  std::vector<MeasurementModel> simulated(gnss.size()), covariance(gnss.size());
  const Measurement none{reference.t_s, {}};
  auto epoch = [&] {
    for (std::size_t i = 0; i < gnss.size(); ++i) {
      ASSERT_TRUE(gnss[i]->simulate(reference, touched, rng, z[i]));
      ASSERT_TRUE(gnss[i]->generate_model(z[i], reference, touched, simulated[i]));
      ASSERT_TRUE(gnss[i]->generate_model(none, reference, touched, covariance[i]));
    }
  };
  for (int k = 0; k < 3; ++k) epoch();
  EXPECT_EQ(allocations_in([&] {
              for (int k = 0; k < 50; ++k) epoch();
            }),
            0);
  EXPECT_GE(simulated[0].H.rows(), 4);
}

}  // namespace
}  // namespace pntfuse

// The conformance kit must fail on plugins that are wrong: deliberately broken toy plugins and
// a third-party-style velocity sensor with a flipped sign, with the kit's failures intercepted
// and matched.
#include <pntfuse/testing/conformance.hpp>

#include <pntfuse/sensor_helpers.hpp>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace kit = pntfuse::testing;

namespace {

// Messages of the failures `f` reports (intercepted, so they do not fail this test).
std::string failures_of(const std::function<void()>& f) {
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ALL_THREADS, &results);
    f();
  }
  std::string all;
  for (int i = 0; i < results.size(); ++i) all += results.GetTestPartResult(i).message() + std::string("\n");
  return all;
}

// Two-state oscillator-like block: x1' = x2, x2' = −ω² x1 + w.
class ToyBlock : public pntfuse::StateBlock {
 public:
  enum class Flaw { none, first_order_phi, qd_terms_missing, p0_terms_wrong, duplicate_names, caches_qd, nonlinear, nonlinear_wrong_phi };
  explicit ToyBlock(Flaw flaw = Flaw::none) : flaw_(flaw) {}
  void configure(const pntfuse::ConfigNode& config) override { sigma_ = config.positive("sigma"); }
  std::vector<std::string> state_names() const override {
    return {"x1", flaw_ == Flaw::duplicate_names ? "x1" : "x2"};
  }
  Eigen::MatrixXd initial_covariance() const override {
    return Eigen::Vector2d(sigma_ * sigma_, 0.01).asDiagonal();
  }
  std::vector<pntfuse::NoiseTerm> initial_covariance_terms() const override {
    auto P0 = initial_covariance();
    if (flaw_ == Flaw::p0_terms_wrong) P0(1, 1) *= 2.0;
    return {{"initial", P0}};
  }
  // nonlinear: x⁺ = Φ x + (0.01 x1², 0), Jacobian Φ at 0; nonlinear_wrong_phi adds 0.1 x2 to x1⁺,
  // which Φ does not have.
  bool has_nonlinear_dynamics() const override {
    return flaw_ == Flaw::nonlinear || flaw_ == Flaw::nonlinear_wrong_phi;
  }
  void propagate_state(const pntfuse::NavSolution& ref, double t0, double t1, const Eigen::VectorXd& x,
                       Eigen::VectorXd& y) const override {
    pntfuse::DiscreteDynamics d;
    StateBlock::generate_dynamics(ref, t0, t1, false, d);
    y = d.Phi * x;
    y(0) += 0.01 * x(0) * x(0) + (flaw_ == Flaw::nonlinear_wrong_phi ? 0.1 * x(1) : 0.0);
  }
  std::optional<pntfuse::ContinuousModel> continuous_model(const pntfuse::NavSolution&) const override {
    pntfuse::ContinuousModel model;
    model.F = (Eigen::Matrix2d() << 0.0, 1.0, -0.04, -0.1).finished();
    model.noise.push_back({"drive", Eigen::Vector2d(0.0, 0.2).asDiagonal()});
    model.noise.push_back({"jitter", Eigen::Vector2d(0.05, 0.0).asDiagonal()});
    return model;
  }
  void generate_dynamics(const pntfuse::NavSolution& ref, double t0, double t1, bool split,
                         pntfuse::DiscreteDynamics& dyn) const override {
    if (flaw_ == Flaw::caches_qd) {  // assumes the workspace still holds its own earlier Qd
      pntfuse::DiscreteDynamics fresh;
      StateBlock::generate_dynamics(ref, t0, t1, split, fresh);
      dyn.Phi = fresh.Phi;
      if (dyn.Qd.rows() != 2) {
        dyn.Qd = fresh.Qd;
        dyn.Qd_terms = fresh.Qd_terms;
      }
      return;
    }
    StateBlock::generate_dynamics(ref, t0, t1, split, dyn);
    if (flaw_ == Flaw::first_order_phi)
      dyn.Phi = Eigen::Matrix2d::Identity() + continuous_model(ref)->F * (t1 - t0);
    if (flaw_ == Flaw::qd_terms_missing && split) dyn.Qd_terms.pop_back();
  }

 private:
  Flaw flaw_;
  double sigma_ = 1.0;
};

// Measures x1 of a two-state block: z = x1_true + v, linearized about reference 0.
class ToyProcessor : public pntfuse::MeasurementProcessor {
 public:
  enum class Flaw { none, h_sign, noise_too_big, noise_biased, asymmetric_r, stale_h };
  explicit ToyProcessor(Flaw flaw = Flaw::none) : flaw_(flaw) {}
  void configure(const pntfuse::ConfigNode& config) override { sigma_ = config.positive("sigma"); }
  std::vector<std::string> block_labels() const override { return {"toy"}; }
  bool generate_model(const pntfuse::Measurement& meas, const pntfuse::NavSolution&, const Eigen::VectorXd& x,
                      pntfuse::MeasurementModel& model) const override {
    model.H = Eigen::RowVector2d(flaw_ == Flaw::h_sign ? -1.0 : 1.0, 0.0);
    model.R = Eigen::MatrixXd::Constant(1, 1, sigma_ * sigma_);
    if (flaw_ == Flaw::asymmetric_r) {
      model.R = Eigen::Matrix2d::Identity();
      model.R(0, 1) = 0.5;
      model.H = Eigen::MatrixXd::Zero(2, 2);
      model.H(0, 0) = model.H(1, 1) = 1.0;
    }
    model.z = meas.z;
    if (meas.z.size()) {
      model.h = x.head(model.H.rows());
    } else if (flaw_ != Flaw::stale_h) {  // stale_h: leaves an earlier h in covariance mode
      model.h.resize(0);
    }
    return true;
  }
  bool simulate(const pntfuse::NavSolution& truth, const Eigen::VectorXd& x, pntfuse::Rng& rng,
                pntfuse::Measurement& out) const override {
    std::normal_distribution<double> v(flaw_ == Flaw::noise_biased ? 0.2 * sigma_ : 0.0,
                                       flaw_ == Flaw::noise_too_big ? 1.15 * sigma_ : sigma_);
    const int m = flaw_ == Flaw::asymmetric_r ? 2 : 1;
    Eigen::VectorXd z = x.head(m);
    for (int i = 0; i < m; ++i) z(i) += v(rng);
    out = pntfuse::Measurement{truth.t_s, z};
    return true;
  }

 private:
  Flaw flaw_;
  double sigma_ = 1.0;
};

// A Kalman filter with the innovation's sign flipped, or (no_clone) without a working clone().
class WrongSignFilter : public pntfuse::FusionStrategy {
 public:
  explicit WrongSignFilter(bool no_clone = false) : no_clone_(no_clone) {}
  void configure(const pntfuse::ConfigNode&) override {}

 private:
  void do_propagate(const pntfuse::DiscreteDynamics& d, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) override {
    x_out = d.Phi * x;
    P_out = d.Phi * P * d.Phi.transpose() + d.Qd;
  }
  void do_update(const pntfuse::MeasurementModel& m, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                 Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, pntfuse::UpdateResult& r) override {
    r.S = m.H * P * m.H.transpose() + m.R;
    r.K = P * m.H.transpose() * r.S.inverse();
    if (m.z.size()) {
      r.innovation = m.z - m.h;
      x_out = x - r.K * r.innovation;
    }
    P_out = P - r.K * r.S * r.K.transpose();
  }
  std::unique_ptr<pntfuse::FusionStrategy> do_clone() const override {
    return no_clone_ ? nullptr : std::make_unique<WrongSignFilter>(*this);
  }
  bool no_clone_;
};

// A NED velocity sensor written like a third party's, with the SDK helpers: h(x) = v − δv, or
// with `flipped` v + δv (and H to match, so it is consistent with itself: only the sign/frame
// check against a real INS block can tell).
class VelocitySensor : public pntfuse::MeasurementProcessor {
 public:
  explicit VelocitySensor(bool flipped = false) : sign_(flipped ? 1.0 : -1.0) {}
  void configure(const pntfuse::ConfigNode& config) override {
    sigma_ = config.positive_vector("sigma", 3);
    ins_ = pntfuse::resolve_ins_block(config, context(), pntfuse::kVelocity);
  }
  std::vector<std::string> block_labels() const override { return {ins_.label}; }
  bool generate_model(const pntfuse::Measurement& meas, const pntfuse::NavSolution& reference,
                      const Eigen::VectorXd& x, pntfuse::MeasurementModel& model) const override {
    model.H.setZero(3, ins_.size);
    pntfuse::scatter_columns(model.H, 0, ins_.vel, sign_ * Eigen::Matrix3d::Identity());
    model.R = sigma_.array().square().matrix().asDiagonal();
    pntfuse::set_measurement(*this, meas, reference, x, model);
    return true;
  }
  bool has_measurement_function() const override { return true; }
  void measurement_function(const pntfuse::NavSolution& reference, const Eigen::VectorXd&, const Eigen::VectorXd& x,
                            Eigen::VectorXd& h) const override {
    h = reference.v_ned + sign_ * pntfuse::gather(x, ins_.vel);
  }
  bool simulate(const pntfuse::NavSolution& truth, const Eigen::VectorXd&, pntfuse::Rng& rng,
                pntfuse::Measurement& out) const override {
    out.t_s = truth.t_s;
    out.z = truth.v_ned;
    pntfuse::add_gaussian_noise(sigma_, rng, out.z);
    return true;
  }

 private:
  double sign_;
  Eigen::VectorXd sigma_;
  pntfuse::InsStates ins_;
};

class FlippedVelocitySensor : public VelocitySensor {
 public:
  FlippedVelocitySensor() : VelocitySensor(true) {}
};

std::vector<pntfuse::BlockInfo> toy_blocks() { return {{"toy", "toy", {"x1", "x2"}, false}}; }

kit::ProcessorChecks toy_checks() {
  kit::ProcessorChecks checks;
  checks.probes.push_back({pntfuse::NavSolution{}, Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(1.0, 2.0)});
  return checks;
}

}  // namespace

TEST(ConformanceKit, PassesCorrectToyPlugins) {
  kit::BlockChecks block_checks;
  block_checks.references.emplace_back();
  kit::check_state_block(*kit::make_configured<ToyBlock>("sigma: 2", "toy"), block_checks);
  kit::check_measurement_processor(*kit::make_configured<ToyProcessor>("sigma: 0.5", "p", toy_blocks()),
                                   toy_checks());
}

TEST(ConformanceKit, CatchesBrokenStateBlocks) {
  kit::BlockChecks checks;
  checks.references.emplace_back();
  checks.dt_s = 2.0;
  const auto failures = [&](ToyBlock::Flaw flaw) {
    return failures_of([&] {
      auto block = std::make_unique<ToyBlock>(flaw);
      block->configure(pntfuse::parse_config("sigma: 2"));
      kit::check_state_block(*block, checks);
    });
  };
  EXPECT_NE(failures(ToyBlock::Flaw::first_order_phi).find("RK4 integral of F"), std::string::npos);
  EXPECT_NE(failures(ToyBlock::Flaw::qd_terms_missing).find("sum of Qd_terms"), std::string::npos);
  EXPECT_NE(failures(ToyBlock::Flaw::p0_terms_wrong).find("sum of initial_covariance_terms"), std::string::npos);
  EXPECT_NE(failures(ToyBlock::Flaw::duplicate_names).find("appears twice"), std::string::npos);
  EXPECT_NE(failures(ToyBlock::Flaw::caches_qd).find("into a workspace holding an earlier model"), std::string::npos);
  EXPECT_EQ(failures(ToyBlock::Flaw::none), "");
  EXPECT_EQ(failures(ToyBlock::Flaw::nonlinear), "");
  EXPECT_NE(failures(ToyBlock::Flaw::nonlinear_wrong_phi).find("central differences of propagate_state"),
            std::string::npos);
}

TEST(ConformanceKit, CatchesBrokenProcessors) {
  const auto failures = [&](ToyProcessor::Flaw flaw) {
    return failures_of([&] {
      auto p = std::make_unique<ToyProcessor>(flaw);
      pntfuse::PluginContext context;
      context.label = "p";
      context.blocks = toy_blocks();
      p->attach(context);
      p->configure(pntfuse::parse_config("sigma: 0.5"));
      kit::check_measurement_processor(*p, toy_checks());
    });
  };
  EXPECT_NE(failures(ToyProcessor::Flaw::h_sign).find("central differences of h(x̂)"), std::string::npos);
  EXPECT_NE(failures(ToyProcessor::Flaw::noise_too_big).find("std of the simulated innovations"), std::string::npos);
  EXPECT_NE(failures(ToyProcessor::Flaw::noise_biased).find("mean of the simulated innovations"), std::string::npos);
  EXPECT_NE(failures(ToyProcessor::Flaw::asymmetric_r).find("R is not symmetric"), std::string::npos);
  EXPECT_NE(failures(ToyProcessor::Flaw::stale_h).find("left z or h from the earlier model"), std::string::npos);
  EXPECT_EQ(failures(ToyProcessor::Flaw::none), "");
}

// Without an inertial block of its own the kit checks the sign/frame convention against the
// reference one (pinson15_ned, as the host would load it).
TEST(ConformanceKit, CatchesAFlippedVelocitySignWithTheReferenceInertialBlock) {
  const auto ins = kit::reference_inertial_block();
  const std::vector<pntfuse::BlockInfo> blocks{kit::block_info(*ins, "pinson15_ned")};
  kit::ProcessorChecks checks;
  pntfuse::NavSolution reference;
  reference.lat_rad = 0.7;
  reference.lon_rad = -1.4;
  reference.alt_m = 300.0;
  reference.v_ned = Eigen::Vector3d(60.0, -20.0, 1.0);
  checks.probes.push_back({reference, kit::reference_inertial_error(), {}});
  checks.simulate_samples = 500;
  kit::check_measurement_processor(*kit::make_configured<VelocitySensor>("sigma: 0.05", "vel", blocks), checks);

  const std::string failures = failures_of([&] {
    kit::check_measurement_processor(*kit::make_configured<FlippedVelocitySensor>("sigma: 0.05", "vel", blocks),
                                     checks);
  });
  EXPECT_NE(failures.find("wrong sign, unit or frame of an INS error state?"), std::string::npos) << failures;
  EXPECT_EQ(failures.find("central differences"), std::string::npos) << failures;  // consistent otherwise
  EXPECT_EQ(failures.find("simulated innovations"), std::string::npos) << failures;

  // An inertial block the reference does not match must be passed explicitly.
  const std::vector<pntfuse::BlockInfo> other{{"ins", "my_ins", {"vel_n", "vel_e", "vel_d"}, true}};
  const std::string mismatch = failures_of([&] {
    kit::check_measurement_processor(*kit::make_configured<VelocitySensor>("sigma: 0.05", "vel", other), checks);
  });
  EXPECT_NE(mismatch.find("does not have the states of the reference inertial block"), std::string::npos)
      << mismatch;
}

TEST(ConformanceKit, CatchesConfigurationsThatAreAcceptedOrBlameTheWrongKey) {
  const std::string accepted = failures_of([] {
    kit::expect_config_rejected<ToyBlock>({{"sigma: 2", "sigma"}});
  });
  EXPECT_NE(accepted.find("accepted it"), std::string::npos);
  const std::string wrong_key = failures_of([] {
    kit::expect_config_rejected<ToyBlock>({{"sigma: -2", "tau"}});
  });
  EXPECT_NE(wrong_key.find("ConfigError names key 'sigma'"), std::string::npos);
  kit::expect_config_rejected<ToyBlock>({{"sigma: -2", "sigma"}, {"{}", "sigma"}});
}

TEST(ConformanceKit, CatchesAWrongKalmanUpdate) {
  const std::string failures = failures_of([] {
    WrongSignFilter filter;
    kit::check_fusion_strategy(filter);
  });
  EXPECT_NE(failures.find("estimate after update"), std::string::npos);
  EXPECT_EQ(failures.find("gain K"), std::string::npos);  // the gain itself is right
  const std::string no_clone = failures_of([] {
    WrongSignFilter filter(true);
    kit::check_fusion_strategy(filter);
  });
  EXPECT_NE(no_clone.find("clone() threw: fusion strategy '': clone() must return a new instance"),
            std::string::npos)
      << no_clone;
}
